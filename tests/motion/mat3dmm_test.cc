#include <gtest/gtest.h>
#include <matio.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "headmotion/motion/import.h"
#include "support/test_support.h"

namespace headmotion::motion {
namespace {

namespace fs = std::filesystem;
using headmotion::testing::HaveShared;
using headmotion::testing::ReadFile;
using headmotion::testing::SharedPath;
using headmotion::testing::TempDir;
using headmotion::testing::WriteFile;

using headmotion::testing::kDegreesPerRadian;

// Writes `rows` x `cols` float32 coefficients (row-major input) as a MAT v5 variable.
void WriteCoefficients(const fs::path& path, const std::string& name,
                       const std::vector<std::vector<float>>& rows, bool compress = false) {
  size_t cols = rows.empty() ? 0 : rows[0].size();
  std::vector<float> column_major(rows.size() * cols);
  for (size_t r = 0; r < rows.size(); ++r) {
    for (size_t c = 0; c < cols; ++c) column_major[c * rows.size() + r] = rows[r][c];
  }
  mat_t* mat = Mat_CreateVer(path.c_str(), nullptr, MAT_FT_MAT5);
  ASSERT_NE(mat, nullptr);
  size_t dims[2] = {rows.size(), cols};
  matvar_t* var = Mat_VarCreate(name.c_str(), MAT_C_SINGLE, MAT_T_SINGLE, 2, dims,
                                column_major.data(), MAT_F_DONT_COPY_DATA);
  ASSERT_NE(var, nullptr);
  EXPECT_EQ(Mat_VarWrite(mat, var, compress ? MAT_COMPRESSION_ZLIB : MAT_COMPRESSION_NONE), 0);
  Mat_VarFree(var);
  Mat_Close(mat);
}

// One frame of 257 coefficients with the given angles and translation.
std::vector<float> Frame(double x, double y, double z, double tx = 0.01, double ty = -0.02,
                         double tz = 0.1) {
  std::vector<float> f(257, 0.5f);
  f[224] = static_cast<float>(x);
  f[225] = static_cast<float>(y);
  f[226] = static_cast<float>(z);
  f[254] = static_cast<float>(tx);
  f[255] = static_cast<float>(ty);
  f[256] = static_cast<float>(tz);
  return f;
}

ImportOptions At30() {
  ImportOptions o;
  o.fps = 30;
  return o;
}

TEST(Mat3dmmTest, AnglesBuildRzRyRxInTheCanonicalFrame) {
  fs::path path = TempDir() / "clip.mat";
  WriteCoefficients(path, "coeff",
                    {Frame(0.2, 0, 0), Frame(0, 0.3, 0), Frame(0, 0, 0.1), Frame(0.1, -0.2, 0.05)});
  Result<HeadTrack> t = Import3dmmMat(path.string(), At30());
  ASSERT_TRUE(t) << t.error().ToString();
  ASSERT_EQ(t->size(), 4);
  EXPECT_EQ(t->fps, 30.0);
  EXPECT_EQ(t->info.format, "3dmm-mat");
  EXPECT_EQ(t->info.reference, "camera");
  EXPECT_FALSE(t->has_translation());
  // Rotation about x nods down, about y turns toward the subject's left (+X), about z tilts
  // the top of the head toward the subject's right (-X).
  YawPitchRoll a = ToYawPitchRoll(t->rotations[0]);
  EXPECT_NEAR(a.pitch, 0.2, 1e-6);
  EXPECT_NEAR(ToYawPitchRoll(t->rotations[1]).yaw, 0.3, 1e-6);
  EXPECT_NEAR(ToYawPitchRoll(t->rotations[2]).roll, 0.1, 1e-6);
  EXPECT_LT((t->rotations[0] * Eigen::Vector3d::UnitZ()).y(), 0.0);
  // Composition order: R = Rz * Ry * Rx.
  Eigen::Matrix3d expected = (Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitZ()) *
                              Eigen::AngleAxisd(-0.2, Eigen::Vector3d::UnitY()) *
                              Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX()))
                                 .toRotationMatrix();
  EXPECT_TRUE(t->rotations[3].toRotationMatrix().isApprox(expected, 1e-6));
  // The camera-unit translation is reported, not imported.
  ASSERT_FALSE(t->info.notes.empty());
  EXPECT_NE(t->info.notes.back().find("camera units"), std::string::npos);
}

TEST(Mat3dmmTest, OptionsChooseVariableColumnsAndCompression) {
  fs::path path = TempDir() / "custom.mat";
  std::vector<std::vector<float>> rows;
  for (int i = 0; i < 5; ++i) {
    rows.push_back({0.0f, 0.1f * static_cast<float>(i), 0.0f, 0.0f, 9.0f});
  }
  WriteCoefficients(path, "pose", rows, /*compress=*/true);
  ImportOptions o = At30();
  o.fps = 25;
  o.mat_variable = "pose";
  o.angle_columns_begin = 1;
  o.translation_columns_begin = 2;
  Result<HeadTrack> t = Import3dmmMat(path.string(), o);
  ASSERT_TRUE(t) << t.error().ToString();
  EXPECT_EQ(t->fps, 25.0);
  EXPECT_NEAR(ToYawPitchRoll(t->rotations[4]).pitch, 0.4, 1e-6);
  Result<InspectReport> r = Inspect3dmmMat(path.string(), o);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->frames, 5);
  EXPECT_EQ(r->items, std::vector<std::string>{"pose single 5x5"});
  EXPECT_NE(r->notes.back().find("257"), std::string::npos);
}

TEST(Mat3dmmTest, NonFiniteAnglesBecomeGaps) {
  fs::path path = TempDir() / "nan.mat";
  WriteCoefficients(path, "coeff", {Frame(0, 0, 0), Frame(std::nan(""), 0, 0), Frame(0, 0, 0)});
  Result<HeadTrack> t = Import3dmmMat(path.string(), At30());
  ASSERT_TRUE(t);
  ASSERT_EQ(t->valid.size(), 3u);
  EXPECT_EQ(t->valid[1], 0);
  EXPECT_TRUE(Validate(*t).ok());
}

TEST(Mat3dmmTest, InvalidInputsFailWithLocatedMessages) {
  fs::path dir = TempDir();
  fs::path good = dir / "good.mat";
  WriteCoefficients(good, "coeff", {Frame(0, 0, 0), Frame(0.1, 0, 0)});
  fs::path narrow = dir / "narrow.mat";
  WriteCoefficients(narrow, "coeff", {{0.1f, 0.2f}});
  fs::path text = dir / "text.mat";
  WriteFile(text, "frame,yaw\n" + std::string(200, '1') + "\n");
  std::string v73 = ReadFile(good);
  v73[124] = 0x00;
  v73[125] = 0x02;
  fs::path hdf = dir / "v73.mat";
  WriteFile(hdf, v73);
  std::string bytes = ReadFile(good);
  fs::path cut = dir / "cut.mat";
  WriteFile(cut, bytes.substr(0, bytes.size() - 100));
  fs::path header_only = dir / "header.mat";
  WriteFile(header_only, bytes.substr(0, 128));
  fs::path chars = dir / "chars.mat";
  {
    mat_t* mat = Mat_CreateVer(chars.c_str(), nullptr, MAT_FT_MAT5);
    size_t dims[2] = {1, 5};
    char hello[] = "hello";
    matvar_t* var = Mat_VarCreate("coeff", MAT_C_CHAR, MAT_T_UINT8, 2, dims, hello, 0);
    Mat_VarWrite(mat, var, MAT_COMPRESSION_NONE);
    Mat_VarFree(var);
    Mat_Close(mat);
  }

  ImportOptions no_fps;
  ImportOptions wrong_var = At30();
  wrong_var.mat_variable = "coef";
  ImportOptions far_columns = At30();
  far_columns.angle_columns_begin = 255;
  ImportOptions negative_fps = At30();
  negative_fps.fps = -1;
  struct Case {
    std::string name;
    fs::path path;
    ImportOptions options;
    std::string location;
    std::string message;
  };
  std::vector<Case> cases = {
      {"no fps", good, no_fps, "option fps", "give fps"},
      {"negative fps", good, negative_fps, "option fps", "positive"},
      {"missing file", dir / "none.mat", At30(), "", "no such file"},
      {"not a mat file", text, At30(), "byte 0", "not a MATLAB v5"},
      {"v7.3", hdf, At30(), "byte 124", "v7.3 (HDF5)"},
      {"truncated", cut, At30(), "byte 128", "truncated: element announces"},
      {"no variables", header_only, At30(), "byte 128", "no variables"},
      {"wrong variable", good, wrong_var, "variable coef", "the file holds: coeff single 2x257"},
      {"char variable", chars, At30(), "variable coeff", "single or double matrix"},
      {"columns outside", narrow, At30(), "variable coeff", "[224, 227) lie outside the 1x2"},
      {"columns past the end", good, far_columns, "variable coeff", "[255, 258)"},
  };
  for (const Case& c : cases) {
    Result<HeadTrack> t = Import3dmmMat(c.path.string(), c.options);
    ASSERT_FALSE(t) << c.name;
    EXPECT_EQ(t.error().file, c.path.string()) << c.name;
    EXPECT_EQ(t.error().location, c.location) << c.name << ": " << t.error().ToString();
    EXPECT_NE(t.error().message.find(c.message), std::string::npos)
        << c.name << ": " << t.error().ToString();
  }
}

// Every prefix and many corrupted variants are refused or read consistently, never crash
// (a damaged size must not make matio over-allocate or over-read).
TEST(Mat3dmmTest, TruncationAndCorruptBytesNeverCrash) {
  fs::path dir = TempDir();
  fs::path probe = dir / "probe.mat";
  for (bool compress : {false, true}) {
    fs::path good = dir / "good.mat";
    WriteCoefficients(good, "coeff", {Frame(0, 0, 0), Frame(0.1, 0.2, 0.3)}, compress);
    WriteCoefficients(dir / "other.mat", "other", {{1.0f, 2.0f}}, compress);
    std::string bytes = ReadFile(good);
    for (size_t n = 0; n < bytes.size(); n += compress ? 1 : 16) {
      WriteFile(probe, bytes.substr(0, n));
      Result<HeadTrack> t = Import3dmmMat(probe.string(), At30());
      EXPECT_FALSE(t) << "prefix " << n;
    }
    int refused = 0;
    for (size_t i = 116; i < bytes.size(); i += (i < 256 || compress) ? 1 : 64) {
      for (int flip : {0x01, 0x41, 0xff}) {
        std::string bad = bytes;
        bad[i] = static_cast<char>(bad[i] ^ flip);
        WriteFile(probe, bad);
        Result<HeadTrack> t = Import3dmmMat(probe.string(), At30());
        if (t) {
          EXPECT_TRUE(Validate(*t).ok()) << i;
        } else {
          ++refused;
          EXPECT_FALSE(t.error().ToString().empty());
        }
        (void)Inspect3dmmMat(probe.string(), At30());
      }
    }
    EXPECT_GT(refused, 50) << "compress " << compress;
  }
}

struct Clip {
  const char* name;
  int64_t frames;
};

TEST(Mat3dmmTest, ImportsTheStyleTalkClips) {
  if (!HaveShared()) GTEST_SKIP() << "no shared data";
  const Clip clips[] = {{"KristiNoem", 540},          {"Obama_clip1", 600},
                        {"Obama_clip2", 900},         {"andrew_clip_1", 750},
                        {"andrew_clip_2", 810},       {"feifeili_clip1", 300},
                        {"feifeili_clip2_short", 450}};
  for (const Clip& clip : clips) {
    const std::string path = SharedPath(std::string("corpus/styletalk/") + clip.name + ".mat");
    Result<HeadTrack> t = Import3dmmMat(path, At30());
    ASSERT_TRUE(t) << t.error().ToString();
    EXPECT_EQ(t->size(), clip.frames) << clip.name;
    EXPECT_TRUE(t->valid.empty()) << clip.name;
    EXPECT_TRUE(Validate(*t).ok());
    double sum[3] = {0, 0, 0}, sq[3] = {0, 0, 0};
    for (const Eigen::Quaterniond& q : t->rotations) {
      YawPitchRoll a = ToYawPitchRoll(q);
      double v[3] = {a.yaw * kDegreesPerRadian, a.pitch * kDegreesPerRadian,
                     a.roll * kDegreesPerRadian};
      for (int k = 0; k < 3; ++k) {
        sum[k] += v[k];
        sq[k] += v[k] * v[k];
      }
    }
    for (int k = 0; k < 3; ++k) {
      double n = static_cast<double>(t->size());
      double mean = sum[k] / n;
      double sd = std::sqrt(sq[k] / n - mean * mean);
      // A speaker facing the camera: small mean angles, natural head motion.
      EXPECT_LT(std::abs(mean), 12.0) << clip.name << " axis " << k;
      EXPECT_GT(sd, 0.5) << clip.name << " axis " << k;
      EXPECT_LT(sd, 20.0) << clip.name << " axis " << k;
    }
    Result<InspectReport> r = Inspect3dmmMat(path, ImportOptions{});
    ASSERT_TRUE(r);
    EXPECT_EQ(r->frames, clip.frames);
    ASSERT_FALSE(r->items.empty());
    EXPECT_EQ(r->items[0], "coeff single " + std::to_string(clip.frames) + "x257");
    EXPECT_EQ(r->head_items.size(), 1u);
  }
}

}  // namespace
}  // namespace headmotion::motion
