#include "headmotion/motion/formats/c3d/c3d.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "headmotion/motion/import.h"
#include "support/test_support.h"

namespace headmotion::motion {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;
using headmotion::testing::HaveShared;
using headmotion::testing::SharedPath;
using headmotion::testing::TempDir;
using headmotion::testing::WriteFile;

using headmotion::testing::kRadiansPerDegree;

// ---------------------------------------------------------------------------------------------
// Fixtures built with the writer.

C3dWriteSpec SmallSpec(C3dProcessor processor, double scale) {
  C3dWriteSpec s;
  s.processor = processor;
  s.point_scale = scale;
  s.point_rate = 120.0;
  s.first_frame = 5;
  s.frame_count = 6;
  s.labels = {"LFHD", "RFHD", "Subject:LBHD"};
  for (int64_t f = 0; f < s.frame_count; ++f) {
    for (size_t i = 0; i < s.labels.size(); ++i) {
      C3dPoint p;
      p.x = static_cast<float>(100.0 * static_cast<double>(i) + 1.5 * static_cast<double>(f));
      p.y = static_cast<float>(-250.25 + static_cast<double>(f));
      p.z = static_cast<float>(1500.0 - 3.0 * static_cast<double>(i));
      p.residual = static_cast<float>(std::fabs(scale) * static_cast<double>(f + 1));
      p.cameras = static_cast<uint8_t>(0x15 + i);
      if (f == 2 && i == 1) p.residual = -1.0f;  // missing sample
      s.points.push_back(p);
    }
  }
  s.analog_channels = 2;
  s.analog_samples_per_frame = 2;
  for (int64_t k = 0; k < s.frame_count * 4; ++k)
    s.analog.push_back(static_cast<float>(k * 7 - 11));
  return s;
}

std::string Encode(const C3dWriteSpec& spec) {
  Result<std::string> bytes = EncodeC3d(spec);
  EXPECT_TRUE(bytes) << bytes.error().ToString();
  return bytes ? *bytes : std::string();
}

C3dFile Parse(const std::string& bytes, bool analog = false) {
  C3dReadOptions options;
  options.read_analog = analog;
  Result<C3dFile> file = ParseC3d(bytes, "mem.c3d", options);
  EXPECT_TRUE(file) << file.error().ToString();
  return file ? *file : C3dFile();
}

// Byte offset of the first value of a parameter, from its parsed record offset.
int64_t ValueOffset(const C3dFile& file, const std::string& group, const std::string& name) {
  const C3dParameter* p = file.Find(group, name);
  EXPECT_NE(p, nullptr);
  if (p == nullptr) return 0;
  return p->offset + 2 + static_cast<int64_t>(p->name.size()) + 2 + 2 +
         static_cast<int64_t>(p->dimensions.size());
}

void PutByte(std::string& bytes, int64_t at, unsigned value) {
  bytes[static_cast<size_t>(at)] = static_cast<char>(static_cast<unsigned char>(value));
}
void PutU16(std::string& bytes, int64_t at, unsigned value) {  // Intel order
  PutByte(bytes, at, value & 0xffu);
  PutByte(bytes, at + 1, (value >> 8) & 0xffu);
}
void PutF32(std::string& bytes, int64_t at, float value) {  // Intel order
  unsigned char b[4];
  std::memcpy(b, &value, 4);
  for (int i = 0; i < 4; ++i) PutByte(bytes, at + i, b[i]);
}
unsigned GetByte(const std::string& bytes, int64_t at) {
  return static_cast<unsigned char>(bytes[static_cast<size_t>(at)]);
}

// ---------------------------------------------------------------------------------------------
// Writer -> reader round trips.

struct Storage {
  C3dProcessor processor;
  double scale;
};

class RoundTripTest : public ::testing::TestWithParam<Storage> {};

TEST_P(RoundTripTest, PointsResidualsLabelsAndAnalogSurvive) {
  const Storage st = GetParam();
  C3dWriteSpec spec = SmallSpec(st.processor, st.scale);
  std::string path = (TempDir() / "round.c3d").string();
  ASSERT_TRUE(WriteC3d(path, spec));
  C3dReadOptions options;
  options.read_analog = true;
  Result<C3dFile> file = ReadC3d(path, options);
  ASSERT_TRUE(file) << file.error().ToString();
  EXPECT_EQ(file->processor, st.processor);
  EXPECT_EQ(file->float_storage, st.scale < 0);
  EXPECT_NEAR(file->point_scale, st.scale, 1e-7);
  EXPECT_DOUBLE_EQ(file->point_rate, 120.0);
  EXPECT_EQ(file->first_frame, 5);
  EXPECT_EQ(file->frame_count, 6);
  EXPECT_EQ(file->header.first_frame, 5);
  EXPECT_EQ(file->header.last_frame, 10);
  EXPECT_EQ(file->header.point_count, 3);
  EXPECT_EQ(file->header.analog_per_frame, 4);
  EXPECT_EQ(file->header.analog_samples_per_frame, 2);
  EXPECT_FLOAT_EQ(file->header.frame_rate, 120.0f);
  EXPECT_EQ(file->point_units, "mm");
  EXPECT_EQ(file->labels, spec.labels);
  EXPECT_TRUE(file->notes.empty()) << file->notes.front();
  // Integer storage rounds to the nearest step; float storage is exact.
  const double tolerance = st.scale < 0 ? 1e-4 : st.scale / 2 + 1e-3;
  for (int64_t f = 0; f < spec.frame_count; ++f) {
    for (size_t i = 0; i < spec.labels.size(); ++i) {
      const C3dPoint& want = spec.points[static_cast<size_t>(f) * 3 + i];
      const C3dPoint& got = file->point(f, static_cast<int64_t>(i));
      ASSERT_EQ(got.valid(), want.valid()) << "frame " << f << " point " << i;
      if (!want.valid()) continue;
      EXPECT_NEAR(got.x, want.x, tolerance);
      EXPECT_NEAR(got.y, want.y, tolerance);
      EXPECT_NEAR(got.z, want.z, tolerance);
      EXPECT_NEAR(got.residual, want.residual, 1e-5);
      EXPECT_EQ(got.cameras, want.cameras);
    }
  }
  ASSERT_EQ(file->analog.size(), spec.analog.size());
  for (size_t k = 0; k < spec.analog.size(); ++k) EXPECT_FLOAT_EQ(file->analog[k], spec.analog[k]);
}

INSTANTIATE_TEST_SUITE_P(
    AllProcessorsAndStorage, RoundTripTest,
    ::testing::Values(Storage{C3dProcessor::kIntel, -0.1}, Storage{C3dProcessor::kIntel, 0.1},
                      Storage{C3dProcessor::kDec, -0.1}, Storage{C3dProcessor::kDec, 0.05},
                      Storage{C3dProcessor::kMips, -0.01}, Storage{C3dProcessor::kMips, 0.1}));

TEST(C3dEncodingTest, FloatsFollowEachProcessorsByteLayout) {
  // 100.0 = 0x42c80000 in IEEE; VAX F keeps the words swapped and the exponent 2 higher.
  const unsigned intel[4] = {0x00, 0x00, 0xc8, 0x42};
  const unsigned mips[4] = {0x42, 0xc8, 0x00, 0x00};
  const unsigned dec[4] = {0xc8, 0x43, 0x00, 0x00};
  struct Case {
    C3dProcessor processor;
    const unsigned* bytes;
  };
  for (Case c : {Case{C3dProcessor::kIntel, intel}, Case{C3dProcessor::kMips, mips},
                 Case{C3dProcessor::kDec, dec}}) {
    C3dWriteSpec spec = SmallSpec(c.processor, -0.1);
    spec.point_rate = 100.0;
    std::string bytes = Encode(spec);
    for (int i = 0; i < 4; ++i) {
      EXPECT_EQ(GetByte(bytes, 20 + i), c.bytes[i]) << C3dProcessorName(c.processor) << " " << i;
    }
    EXPECT_EQ(GetByte(bytes, 512 + 3), static_cast<unsigned>(c.processor));
    // Header word 2 (point count 3) in the processor's integer order.
    bool big = c.processor == C3dProcessor::kMips;
    EXPECT_EQ(GetByte(bytes, big ? 3 : 2), 3u);
    EXPECT_EQ(GetByte(bytes, big ? 2 : 3), 0u);
  }
}

TEST(C3dEncodingTest, DecFloatsCoverSmallLargeAndNegativeValues) {
  C3dWriteSpec spec = SmallSpec(C3dProcessor::kDec, -1.0);
  const float values[] = {1e-30f, -3.25e-5f, 0.0f, 1.0f, -123456.75f, 1.5e37f};
  spec.frame_count = 2;
  spec.labels = {"A", "B", "C"};
  spec.points.clear();
  for (int k = 0; k < 6; ++k) {
    C3dPoint p;
    p.x = values[k];
    p.y = -values[k];
    p.z = values[(k + 1) % 6];
    p.residual = 0.0f;
    spec.points.push_back(p);
  }
  spec.analog_channels = 0;
  spec.analog.clear();
  C3dFile file = Parse(Encode(spec));
  for (int k = 0; k < 6; ++k) {
    const C3dPoint& p = file.points[static_cast<size_t>(k)];
    EXPECT_EQ(p.x, values[k]);
    EXPECT_EQ(p.y, -values[k]);
    EXPECT_EQ(p.z, values[(k + 1) % 6]);
  }
  // 3e38 is a float but beyond the VAX F range (about 1.7e38 at most).
  spec.points[0].x = 3e38f;
  Result<std::string> too_big = EncodeC3d(spec);
  ASSERT_FALSE(too_big);
  EXPECT_NE(too_big.error().location.find("frame 0, point A"), std::string::npos);
}

TEST(C3dEncodingTest, IntegerStorageRejectsCoordinatesOutsideInt16) {
  C3dWriteSpec spec = SmallSpec(C3dProcessor::kIntel, 0.1);
  spec.points[4].y = 5000.0f;  // 50000 steps of 0.1
  Result<std::string> bytes = EncodeC3d(spec);
  ASSERT_FALSE(bytes);
  EXPECT_EQ(bytes.error().location, "frame 1, point RFHD");
}

TEST(C3dEncodingTest, ResidualWordBelowZeroMeansMissingInBothStorages) {
  for (double scale : {-0.5, 0.5}) {
    C3dWriteSpec spec = SmallSpec(C3dProcessor::kIntel, scale);
    for (C3dPoint& p : spec.points) p.residual = -1.0f;
    spec.points[0].residual = 0.0f;  // a zero residual word is still a valid sample
    C3dFile file = Parse(Encode(spec));
    int valid = 0;
    for (const C3dPoint& p : file.points) valid += p.valid() ? 1 : 0;
    EXPECT_EQ(valid, 1);
    EXPECT_TRUE(file.points[0].valid());
    EXPECT_EQ(file.points[0].residual, 0.0f);
  }
}

TEST(C3dLabelsTest, MoreThan255LabelsUseLabels2AndKeepTheirOrder) {
  C3dWriteSpec spec;
  spec.frame_count = 2;
  for (int i = 0; i < 300; ++i) spec.labels.push_back("M" + std::to_string(i));
  for (int64_t k = 0; k < 600; ++k) {
    C3dPoint p;
    p.x = static_cast<float>(k);
    p.residual = 0.5f;
    spec.points.push_back(p);
  }
  C3dFile file = Parse(Encode(spec));
  ASSERT_NE(file.Find("POINT", "LABELS2"), nullptr);
  EXPECT_EQ(file.Find("POINT", "LABELS")->Strings().size(), 255u);
  EXPECT_EQ(file.Find("POINT", "LABELS2")->Strings().size(), 45u);
  EXPECT_EQ(file.labels, spec.labels);
  EXPECT_EQ(file.point(1, 299).x, 599.0f);
  EXPECT_EQ(*FindC3dLabel(file.labels, "M256"), 256);

  spec.labels_per_parameter = 100;
  C3dFile three = Parse(Encode(spec));
  ASSERT_NE(three.Find("POINT", "LABELS3"), nullptr);
  EXPECT_EQ(three.Find("POINT", "LABELS4"), nullptr);
  EXPECT_EQ(three.labels, spec.labels);
}

TEST(C3dLabelsTest, SubjectPrefixesCaseAndAmbiguity) {
  std::vector<std::string> labels = {"Anna:LFHD", "Anna:RFHD", "Bob:LFHD", "rbhd", "LBHD"};
  EXPECT_EQ(*FindC3dLabel(labels, "RFHD"), 1);
  EXPECT_EQ(*FindC3dLabel(labels, "RBHD"), 3);  // case-insensitive
  EXPECT_EQ(*FindC3dLabel(labels, " Bob:LFHD "), 2);
  EXPECT_EQ(*FindC3dLabel(labels, "Anna:LFHD"), 0);
  Result<int64_t> ambiguous = FindC3dLabel(labels, "LFHD");
  ASSERT_FALSE(ambiguous);
  EXPECT_EQ(ambiguous.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(ambiguous.error().message.find("Anna:LFHD, Bob:LFHD"), std::string::npos);
  EXPECT_EQ(FindC3dLabel(labels, "C7").error().code, ErrorCode::kNotFound);
  EXPECT_EQ(StripC3dSubject("Subject:LFHD"), "LFHD");
  EXPECT_EQ(StripC3dSubject("LFHD"), "LFHD");
}

TEST(C3dParametersTest, ExtraParametersRoundTripWithTypesAndDimensions) {
  for (C3dProcessor processor : {C3dProcessor::kIntel, C3dProcessor::kDec, C3dProcessor::kMips}) {
    C3dWriteSpec spec = SmallSpec(processor, -0.1);
    spec.extra_parameters.push_back(
        C3dParameter::Float("SUBJECTS", "HEIGHTS", {1.5, -2.25, 3.0, 4.125, 5, 6}, {3, 2}));
    spec.extra_parameters.push_back(C3dParameter::Int16("SUBJECTS", "COUNT", {40000}));
    spec.extra_parameters.push_back(
        C3dParameter::Text("SUBJECTS", "NAMES", {"Anna", "Bo", "Christina"}));
    C3dParameter flags;
    flags.group = "TRIAL";
    flags.name = "FLAGS";
    flags.type = C3dType::kByte;
    flags.numbers = {-5, 7, 100};
    flags.dimensions = {3};
    flags.description = "three bytes";
    flags.locked = true;
    spec.extra_parameters.push_back(flags);
    C3dFile file = Parse(Encode(spec));
    const C3dParameter* heights = file.Find("subjects", "heights");
    ASSERT_NE(heights, nullptr);
    EXPECT_EQ(heights->type, C3dType::kFloat);
    EXPECT_EQ(heights->dimensions, (std::vector<int>{3, 2}));
    EXPECT_EQ(heights->numbers, (std::vector<double>{1.5, -2.25, 3.0, 4.125, 5, 6}));
    const C3dParameter* count = file.Find("SUBJECTS", "COUNT");
    ASSERT_NE(count, nullptr);
    EXPECT_EQ(*count->Number(), 40000.0 - 65536.0);
    EXPECT_EQ(*count->Unsigned(), 40000.0);
    EXPECT_EQ(file.Find("SUBJECTS", "NAMES")->Strings(),
              (std::vector<std::string>{"Anna", "Bo", "Christina"}));
    const C3dParameter* read_flags = file.Find("TRIAL", "FLAGS");
    ASSERT_NE(read_flags, nullptr);
    EXPECT_EQ(read_flags->numbers, (std::vector<double>{-5, 7, 100}));
    EXPECT_EQ(*read_flags->Unsigned(0), 251.0);
    EXPECT_TRUE(read_flags->locked);
    EXPECT_EQ(read_flags->description, "three bytes");
    EXPECT_EQ(file.groups.size(), 4u);
  }
}

TEST(C3dFramesTest, MoreThan65535FramesUsePointFrames) {
  C3dWriteSpec spec;
  spec.labels = {"A"};
  spec.frame_count = 70000;
  spec.points.assign(70000, C3dPoint{1.0f, 2.0f, 3.0f, 0.0f, 0});
  spec.points.back().x = 9.0f;
  C3dFile file = Parse(Encode(spec));
  EXPECT_EQ(file.frame_count, 70000);
  EXPECT_EQ(file.header.last_frame, 65535);
  EXPECT_EQ(file.point(69999, 0).x, 9.0f);
}

// ---------------------------------------------------------------------------------------------
// Invalid input: one case each, with the location the error must name.

struct C3dBadCase {
  std::string name;
  std::string location;  // exact, or a prefix when it ends with '*'
  std::string message;   // substring
};

TEST(C3dInvalidTest, EveryMalformedInputHasALocatedError) {
  C3dWriteSpec spec = SmallSpec(C3dProcessor::kIntel, -0.1);
  const std::string good = Encode(spec);
  const C3dFile parsed = Parse(good);
  const int64_t rate_at = ValueOffset(parsed, "POINT", "RATE");
  const int64_t scale_at = ValueOffset(parsed, "POINT", "SCALE");
  const C3dParameter* labels = parsed.Find("POINT", "LABELS");
  const int64_t labels_offset_field = labels->offset + 2 + 6;
  const int64_t labels_type = labels_offset_field + 2;
  const int64_t data_end = parsed.data_offset + 6 * (3 * 16 + 4 * 4);

  struct Mutation {
    C3dBadCase expect;
    std::string bytes;
  };
  std::vector<Mutation> cases;
  auto add = [&](C3dBadCase expect, auto mutate) {
    std::string b = good;
    mutate(b);
    cases.push_back({std::move(expect), std::move(b)});
  };
  add({"empty file", "byte 0", "truncated header"}, [](std::string& b) { b.clear(); });
  add({"short header", "byte 300", "truncated header"}, [](std::string& b) { b.resize(300); });
  add({"wrong magic", "byte 1", "not a C3D file"}, [](std::string& b) { PutByte(b, 1, 0x51); });
  add({"parameter block 0", "byte 0", "block number is 0"},
      [](std::string& b) { PutByte(b, 0, 0); });
  add({"parameter block past the end", "byte 0", "past the end of the file"},
      [](std::string& b) { PutByte(b, 0, 200); });
  add({"unknown processor", "byte 515", "unknown processor type 83"},
      [](std::string& b) { PutByte(b, 515, 83); });
  add({"zero parameter blocks", "byte 514", "0 blocks"},
      [](std::string& b) { PutByte(b, 514, 0); });
  add({"parameter section past the end", "byte 514", "past the end of the file"},
      [](std::string& b) { PutByte(b, 514, 250); });
  add({"data start block 0", "byte 16", "data section block number is 0"},
      [](std::string& b) { PutU16(b, 16, 0); });
  add({"data inside the parameters", "byte 16", "starts inside the parameter section"},
      [](std::string& b) { PutU16(b, 16, 2); });
  add({"data start past the end", "byte 16", "past the end of the file"},
      [](std::string& b) { PutU16(b, 16, 60000); });
  add({"data section truncated", "byte " + std::to_string(parsed.data_offset), "needs"},
      [&](std::string& b) { b.resize(static_cast<size_t>(data_end - 1)); });
  add({"absurd last frame", "byte " + std::to_string(parsed.data_offset), "needs"},
      [&](std::string& b) {
        PutU16(b, 8, 65000);
        PutU16(b, ValueOffset(parsed, "POINT", "FRAMES"), 65000 - 4);
      });
  add({"absurd point count", "byte " + std::to_string(parsed.data_offset), "needs"},
      [&](std::string& b) { PutU16(b, ValueOffset(parsed, "POINT", "USED"), 65535); });
  add({"zero rate", "parameter POINT:RATE*", "must be positive"},
      [&](std::string& b) { PutF32(b, rate_at, 0.0f); });
  add({"negative rate", "parameter POINT:RATE*", "must be positive"},
      [&](std::string& b) { PutF32(b, rate_at, -100.0f); });
  add({"NaN rate", "parameter POINT:RATE*", "must be positive"},
      [&](std::string& b) { PutF32(b, rate_at, std::nanf("")); });
  add({"absurd rate", "parameter POINT:RATE*", "at most 1e6"},
      [&](std::string& b) { PutF32(b, rate_at, 1e9f); });
  add({"zero scale", "parameter POINT:SCALE*", "non-zero"},
      [&](std::string& b) { PutF32(b, scale_at, 0.0f); });
  add({"negative record offset", "byte " + std::to_string(labels_offset_field), "negative offset"},
      [&](std::string& b) { PutU16(b, labels_offset_field, 0xfff0); });
  add({"record offset past the section", "byte " + std::to_string(labels_offset_field),
       "past the end of the parameter section"},
      [&](std::string& b) { PutU16(b, labels_offset_field, 30000); });
  add({"record offset inside the record", "byte " + std::to_string(labels_offset_field),
       "points inside the record"},
      [&](std::string& b) { PutU16(b, labels_offset_field, 1); });
  add({"unknown parameter type", "byte " + std::to_string(labels_type), "unknown type 3"},
      [&](std::string& b) { PutByte(b, labels_type, 3); });
  add({"too many dimensions", "byte " + std::to_string(labels_type + 1), "at most 7"},
      [&](std::string& b) { PutByte(b, labels_type + 1, 9); });
  add({"values past the section", "byte " + std::to_string(labels_type + 4),
       "the values of LABELS would pass the end"},
      [&](std::string& b) {
        PutByte(b, labels_type + 2, 255);
        PutByte(b, labels_type + 3, 255);
      });
  add({"labels not characters", "parameter POINT:LABELS*", "must be characters"},
      [&](std::string& b) { PutByte(b, labels_type, 1); });
  add({"group number 0", "byte " + std::to_string(labels->offset + 1), "group number 0"},
      [&](std::string& b) { PutByte(b, labels->offset + 1, 0); });
  add({"name past the section", "", "runs past the end"}, [&](std::string& b) {
    // The record at the very end of the section with a long name.
    PutByte(b, 512 + 512 * GetByte(good, 514) - 3, 100);
    PutByte(b, 512 + 512 * GetByte(good, 514) - 2, 1);
    // Make LABELS point at that record.
    PutU16(b, labels_offset_field,
           static_cast<unsigned>(512 + 512 * GetByte(good, 514) - 3 - labels_offset_field));
  });
  cases.back().expect.location = "byte " + std::to_string(512 + 512 * GetByte(good, 514) - 3);

  for (const Mutation& c : cases) {
    SCOPED_TRACE(c.expect.name);
    Result<C3dFile> file = ParseC3d(c.bytes, "bad.c3d");
    ASSERT_FALSE(file);
    const Error& e = file.error();
    EXPECT_EQ(e.code, ErrorCode::kFormat);
    EXPECT_EQ(e.file, "bad.c3d");
    if (c.expect.location.back() == '*') {
      std::string prefix = c.expect.location.substr(0, c.expect.location.size() - 1);
      EXPECT_EQ(e.location.rfind(prefix, 0), 0u) << e.ToString();
      EXPECT_NE(e.location.find("(byte "), std::string::npos) << e.ToString();
    } else {
      EXPECT_EQ(e.location, c.expect.location) << e.ToString();
    }
    EXPECT_NE(e.message.find(c.expect.message), std::string::npos) << e.ToString();
  }
}

TEST(C3dInvalidTest, MissingFileIsNotFound) {
  Result<C3dFile> file = ReadC3d((TempDir() / "absent.c3d").string());
  ASSERT_FALSE(file);
  EXPECT_EQ(file.error().code, ErrorCode::kNotFound);
  EXPECT_EQ(file.error().message, "no such file");
}

TEST(C3dInvalidTest, EveryTruncationIsAnErrorOrComplete) {
  C3dWriteSpec spec = SmallSpec(C3dProcessor::kIntel, 0.1);
  const std::string good = Encode(spec);
  const C3dFile parsed = Parse(good);
  const auto data_end = static_cast<size_t>(parsed.data_offset + 6 * (3 * 8 + 4 * 2));
  for (size_t n = 0; n < good.size(); ++n) {
    Result<C3dFile> file = ParseC3d(std::string_view(good).substr(0, n), "cut.c3d");
    if (n < data_end) {
      ASSERT_FALSE(file) << "prefix " << n;
      EXPECT_FALSE(file.error().location.empty()) << "prefix " << n;
    } else {
      ASSERT_TRUE(file) << "prefix " << n << ": " << file.error().ToString();
      EXPECT_EQ(file->frame_count, 6);
    }
  }
}

TEST(C3dInvalidTest, CorruptingAnyByteNeverCrashes) {
  for (C3dProcessor processor : {C3dProcessor::kIntel, C3dProcessor::kDec, C3dProcessor::kMips}) {
    for (double scale : {-0.1, 0.1}) {
      C3dWriteSpec spec = SmallSpec(processor, scale);
      const std::string good = Encode(spec);
      int64_t failures = 0;
      for (size_t at = 0; at < good.size(); ++at) {
        for (unsigned value : {0x00u, 0xffu, 0x80u, 0x7fu, GetByte(good, at) ^ 0x55u}) {
          std::string b = good;
          PutByte(b, static_cast<int64_t>(at), value);
          C3dReadOptions options;
          options.read_analog = true;
          Result<C3dFile> file = ParseC3d(b, "corrupt.c3d", options);
          if (!file) {
            ++failures;
            EXPECT_FALSE(file.error().message.empty());
            continue;
          }
          // Whatever was accepted is self-consistent.
          EXPECT_EQ(file->points.size(),
                    static_cast<size_t>(file->frame_count * file->point_count));
          EXPECT_EQ(file->labels.size(), static_cast<size_t>(file->point_count));
        }
      }
      EXPECT_GT(failures, 0);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Head pose import on synthetic captures with a known answer.

// Head-fixed marker positions (mm) in the canonical head frame (+X left, +Y up, +Z face):
// the front pair minus the back pair is exactly +Z and left minus right exactly +X, so the
// Plug-in Gait frame equals the head frame.
const std::vector<std::pair<std::string, Vector3d>>& HeadBand() {
  static const std::vector<std::pair<std::string, Vector3d>> band = {{"LFHD", {45, 30, 80}},
                                                                     {"RFHD", {-45, 30, 80}},
                                                                     {"LBHD", {60, 30, -90}},
                                                                     {"RBHD", {-60, 30, -90}}};
  return band;
}

// Lab Z up: canonical (x, y, z) = lab (y, z, x), so lab = (z, x, y) of canonical.
Vector3d CanonicalToZUpLab(const Vector3d& c) { return {c.z(), c.x(), c.y()}; }

struct Synthetic {
  std::vector<Eigen::Quaterniond> truth;
  std::vector<Vector3d> position_m;
  C3dWriteSpec spec;
};

Synthetic MakeHeadCapture(int frames, const std::string& prefix, double noise_mm, bool y_up,
                          const std::vector<std::string>& names = {}) {
  Synthetic s;
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, noise_mm);
  s.spec.point_rate = 120.0;
  s.spec.frame_count = frames;
  for (size_t i = 0; i < HeadBand().size(); ++i) {
    s.spec.labels.push_back(prefix + (names.empty() ? HeadBand()[i].first : names[i]));
  }
  s.spec.labels.push_back(prefix + "C7");
  for (int k = 0; k < frames; ++k) {
    double t = k / 120.0;
    YawPitchRoll a{0.6 * std::sin(2.0 * t) + 0.3, 0.25 * std::sin(3.1 * t + 1),
                   0.15 * std::cos(1.7 * t)};
    Eigen::Quaterniond q = FromYawPitchRoll(a);
    Vector3d pos(0.2 * t, 1.6 + 0.01 * std::sin(t), -0.5 + 0.3 * t);  // metres, canonical
    s.truth.push_back(q);
    s.position_m.push_back(pos);
    for (const auto& [name, local] : HeadBand()) {
      Vector3d c = q * local + pos * 1000.0;
      Vector3d lab = y_up ? c : CanonicalToZUpLab(c);
      C3dPoint p;
      p.x = static_cast<float>(lab.x() + noise(rng));
      p.y = static_cast<float>(lab.y() + noise(rng));
      p.z = static_cast<float>(lab.z() + noise(rng));
      p.residual = 0.5f;
      s.spec.points.push_back(p);
    }
    C3dPoint c7{0.0f, 0.0f, 1400.0f, 1.0f, 0};
    s.spec.points.push_back(c7);
  }
  if (!y_up) {
    s.spec.extra_parameters.push_back(C3dParameter::Text("POINT", "Y_SCREEN", {"+Z"}));
  }
  return s;
}

std::string WriteFixture(const C3dWriteSpec& spec, const std::string& name) {
  std::string path = (TempDir() / name).string();
  Status status = WriteC3d(path, spec);
  EXPECT_TRUE(status) << (status ? "" : status.error().ToString());
  return path;
}

double Angle(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return a.angularDistance(b);
}

TEST(C3dImportTest, RecoversKnownHeadPoseInTheCanonicalFrame) {
  for (C3dProcessor processor : {C3dProcessor::kIntel, C3dProcessor::kDec, C3dProcessor::kMips}) {
    for (double scale : {-0.1, 0.1}) {
      Synthetic s = MakeHeadCapture(240, "Actor:", 0.0, /*y_up=*/false);
      s.spec.processor = processor;
      s.spec.point_scale = scale;
      std::string path = WriteFixture(s.spec, "head.c3d");
      Result<HeadTrack> track = ImportC3d(path, {});
      ASSERT_TRUE(track) << track.error().ToString();
      SCOPED_TRACE(std::string(C3dProcessorName(processor)) + " scale " + std::to_string(scale));
      EXPECT_EQ(track->size(), 240);
      EXPECT_DOUBLE_EQ(track->fps, 120.0);
      EXPECT_EQ(track->info.format, "c3d");
      EXPECT_EQ(track->info.head, "Actor:LFHD Actor:RFHD Actor:LBHD Actor:RBHD");
      EXPECT_TRUE(Validate(*track));
      // Integer storage at 0.1 mm steps: +-0.05 mm on a band ~100 mm across, ~0.03 degrees.
      double tolerance = scale > 0 ? 0.1 * kRadiansPerDegree : 0.002 * kRadiansPerDegree;
      for (int64_t k = 0; k < track->size(); ++k) {
        ASSERT_TRUE(track->is_valid(k));
        ASSERT_LT(Angle(track->rotations[k], s.truth[k]), tolerance) << "frame " << k;
        Vector3d centroid = Vector3d::Zero();
        for (const auto& item : HeadBand()) centroid += s.truth[k] * item.second;
        centroid /= 4.0;
        Vector3d expected = s.position_m[k] + centroid * 1e-3;
        ASSERT_LT((track->translations_m[k] - expected).norm(), 1e-4) << "frame " << k;
        ASSERT_LT(track->residual_mm[k], scale > 0 ? 0.1f : 0.001f);
      }
    }
  }
}

TEST(C3dImportTest, DetectsAYUpLabFromTheHeadMarkers) {
  Synthetic s = MakeHeadCapture(60, "", 0.0, /*y_up=*/true);
  Result<HeadTrack> track = ImportC3d(WriteFixture(s.spec, "yup.c3d"), {});
  ASSERT_TRUE(track) << track.error().ToString();
  for (int64_t k = 0; k < track->size(); ++k) {
    ASSERT_LT(Angle(track->rotations[k], s.truth[k]), 0.002 * kRadiansPerDegree);
  }
  bool noted = false;
  for (const std::string& n : track->info.notes) noted = noted || n.find("lab up axis +Y") == 0;
  EXPECT_TRUE(noted);
}

TEST(C3dImportTest, MissingMarkersLeaveGapsOnlyBelowThreePresent) {
  Synthetic s = MakeHeadCapture(100, "", 0.2, false);
  const size_t stride = s.spec.labels.size();
  for (int k = 10; k < 20; ++k) s.spec.points[k * stride + 0].residual = -1.0f;  // LFHD
  for (int k = 40; k < 45; ++k) {
    s.spec.points[k * stride + 1].residual = -1.0f;  // RFHD and LBHD
    s.spec.points[k * stride + 2].residual = -1.0f;
  }
  Result<HeadTrack> track = ImportC3d(WriteFixture(s.spec, "gaps.c3d"), {});
  ASSERT_TRUE(track) << track.error().ToString();
  std::vector<Gap> gaps = track->Gaps();
  ASSERT_EQ(gaps.size(), 1u);
  EXPECT_EQ(gaps[0].first_frame, 40);
  EXPECT_EQ(gaps[0].frame_count, 5);
  for (int k = 10; k < 20; ++k) {
    ASSERT_TRUE(track->is_valid(k));
    EXPECT_LT(Angle(track->rotations[k], s.truth[k]), 0.5 * kRadiansPerDegree);
  }
  std::string notes;
  for (const std::string& n : track->info.notes) notes += n + "\n";
  EXPECT_NE(notes.find("marker LFHD is missing in 10 of 100 frames"), std::string::npos) << notes;
  EXPECT_NE(notes.find("5 frames with fewer than 3 head markers are gaps (1 runs)"),
            std::string::npos)
      << notes;
}

TEST(C3dImportTest, SwappedMarkersDoNotDistortTheReferenceShape) {
  Synthetic s = MakeHeadCapture(200, "", 0.0, false);
  const size_t stride = s.spec.labels.size();
  for (int k = 50; k < 60; ++k)
    std::swap(s.spec.points[k * stride + 0], s.spec.points[k * stride + 3]);
  Result<HeadTrack> track = ImportC3d(WriteFixture(s.spec, "swap.c3d"), {});
  ASSERT_TRUE(track) << track.error().ToString();
  for (int64_t k = 0; k < track->size(); ++k) {
    if (k >= 50 && k < 60) {
      EXPECT_GT(track->residual_mm[k], 20.0f);
      continue;
    }
    ASSERT_LT(track->residual_mm[k], 0.01f) << k;
    ASSERT_LT(Angle(track->rotations[k], s.truth[k]), 0.01 * kRadiansPerDegree) << k;
  }
  bool noted = false;
  for (const std::string& n : track->info.notes)
    noted = noted || n.find("10 outliers left out") != std::string::npos;
  EXPECT_TRUE(noted);
}

TEST(C3dImportTest, NamedMarkersWithoutRolesAreRelativeToTheFirstFrame) {
  Synthetic s = MakeHeadCapture(80, "", 0.0, false, {"HB1", "HB2", "HB3", "HB4"});
  ImportOptions options;
  options.markers = {"HB1", "HB2", "HB4"};
  Result<HeadTrack> track = ImportC3d(WriteFixture(s.spec, "named.c3d"), options);
  ASSERT_TRUE(track) << track.error().ToString();
  EXPECT_EQ(track->info.head, "HB1 HB2 HB4");
  EXPECT_LT(track->rotations[0].angularDistance(Eigen::Quaterniond::Identity()), 1e-6);
  for (int64_t k = 0; k < track->size(); ++k) {
    // Relative to frame 0 in world axes: truth_k * truth_0^-1.
    Eigen::Quaterniond expected = s.truth[k] * s.truth[0].conjugate();
    ASSERT_LT(Angle(track->rotations[k], expected), 0.002 * kRadiansPerDegree) << k;
  }
}

TEST(C3dImportTest, UnitsInMetresAreConverted) {
  Synthetic s = MakeHeadCapture(20, "", 0.0, false);
  for (C3dPoint& p : s.spec.points) {
    p.x /= 1000.0f;
    p.y /= 1000.0f;
    p.z /= 1000.0f;
  }
  s.spec.point_units = "m";
  s.spec.point_scale = -0.00001;
  Result<HeadTrack> track = ImportC3d(WriteFixture(s.spec, "metres.c3d"), {});
  ASSERT_TRUE(track) << track.error().ToString();
  Vector3d centroid = s.truth[0] * Vector3d(0, 30, -5);  // mean of the band markers, mm
  EXPECT_LT((track->translations_m[0] - (s.position_m[0] + centroid * 1e-3)).norm(), 1e-5);
  EXPECT_LT(track->residual_mm[0], 0.01f);
}

TEST(C3dImportTest, HeadMarkerErrorsAreLocated) {
  Synthetic s = MakeHeadCapture(10, "", 0.0, false, {"A", "B", "C", "D"});
  std::string path = WriteFixture(s.spec, "nohead.c3d");
  Result<HeadTrack> none = ImportC3d(path, {});
  ASSERT_FALSE(none);
  EXPECT_EQ(none.error().code, ErrorCode::kNotFound);
  EXPECT_EQ(none.error().file, path);
  EXPECT_NE(none.error().message.find("LFHD RFHD LBHD RBHD"), std::string::npos);

  ImportOptions two;
  two.markers = {"A", "B"};
  EXPECT_EQ(ImportC3d(path, two).error().code, ErrorCode::kInvalidArgument);
  ImportOptions unknown;
  unknown.markers = {"A", "B", "Z"};
  Result<HeadTrack> missing = ImportC3d(path, unknown);
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().location, "marker Z");
  ImportOptions empty;
  empty.markers = {"A", "B", " "};
  EXPECT_EQ(ImportC3d(path, empty).error().location, "markers");
  ImportOptions twice;
  twice.markers = {"A", "B", "a"};
  EXPECT_EQ(ImportC3d(path, twice).error().code, ErrorCode::kInvalidArgument);

  // Two subjects carrying the same head markers.
  Synthetic both = MakeHeadCapture(10, "Anna:", 0.0, false);
  for (std::string label : std::vector<std::string>(both.spec.labels)) {
    both.spec.labels.push_back("Bob:" + label.substr(5));
  }
  std::vector<C3dPoint> doubled;
  for (int k = 0; k < 10; ++k) {
    for (int copy = 0; copy < 2; ++copy) {
      for (int i = 0; i < 5; ++i)
        doubled.push_back(both.spec.points[static_cast<size_t>(k * 5 + i)]);
    }
  }
  both.spec.points = doubled;
  Result<HeadTrack> ambiguous = ImportC3d(WriteFixture(both.spec, "two.c3d"), {});
  ASSERT_FALSE(ambiguous);
  EXPECT_EQ(ambiguous.error().location, "marker LFHD");
  ImportOptions bob;
  bob.markers = {"Bob:LFHD", "Bob:RFHD", "Bob:LBHD", "Bob:RBHD"};
  EXPECT_TRUE(ImportC3d(WriteFixture(both.spec, "two.c3d"), bob));

  // No frame with every marker: no reference shape.
  Synthetic holes = MakeHeadCapture(10, "", 0.0, false);
  for (int k = 0; k < 10; ++k)
    holes.spec.points[static_cast<size_t>(k * 5 + k % 4)].residual = -1.0f;
  Result<HeadTrack> incomplete = ImportC3d(WriteFixture(holes.spec, "holes.c3d"), {});
  ASSERT_FALSE(incomplete);
  EXPECT_EQ(incomplete.error().code, ErrorCode::kData);
  EXPECT_NE(incomplete.error().message.find("no frame has all 4 head markers"), std::string::npos);
}

TEST(C3dImportTest, FpsOverrideIsNoted) {
  Synthetic s = MakeHeadCapture(10, "", 0.0, false);
  ImportOptions options;
  options.fps = 60.0;
  Result<HeadTrack> track = ImportC3d(WriteFixture(s.spec, "fps.c3d"), options);
  ASSERT_TRUE(track);
  EXPECT_DOUBLE_EQ(track->fps, 60.0);
  options.fps = 0.0;
  EXPECT_EQ(ImportC3d(WriteFixture(s.spec, "fps.c3d"), options).error().code,
            ErrorCode::kInvalidArgument);
}

TEST(C3dInspectTest, ListsMarkersHeadMarkersAndMissingSamples) {
  Synthetic s = MakeHeadCapture(30, "Sub:", 0.0, false);
  for (int k = 0; k < 7; ++k) s.spec.points[static_cast<size_t>(k * 5 + 2)].residual = -1.0f;
  for (int k = 0; k < 3; ++k) s.spec.points[static_cast<size_t>(k * 5 + 1)].residual = -1.0f;
  Result<InspectReport> report = InspectC3d(WriteFixture(s.spec, "inspect.c3d"), {});
  ASSERT_TRUE(report) << report.error().ToString();
  EXPECT_EQ(report->format, "c3d");
  EXPECT_EQ(report->frames, 30);
  EXPECT_DOUBLE_EQ(report->fps, 120.0);
  EXPECT_EQ(report->items.size(), 5u);
  EXPECT_EQ(report->head_items,
            (std::vector<std::string>{"Sub:LFHD", "Sub:RFHD", "Sub:LBHD", "Sub:RBHD"}));
  EXPECT_EQ(report->gap_frames, 3);
  std::string notes;
  for (const std::string& n : report->notes) notes += n + "\n";
  EXPECT_NE(notes.find("head marker Sub:LBHD: 7 missing samples"), std::string::npos) << notes;
  EXPECT_NE(notes.find("Intel processor, float storage"), std::string::npos) << notes;
}

// ---------------------------------------------------------------------------------------------
// The five real captures.

struct RealFile {
  const char* name;
  int64_t frames;
  double fps;
  const char* first_head_label;
  bool vicon_angles;
};

const RealFile kRealFiles[] = {
    {"PiG_Motion-FlatFoot-Full.c3d", 315, 100, "LFHD", true},
    {"PiG_Calibration-FlatFoot-Full.c3d", 94, 100, "LFHD", true},
    {"shd01.c3d", 237, 250, "AbcdeFghijk:LFHD", false},
    {"Movement_trial.c3d", 323, 120, "LFHD", true},
    {"Static_trial.c3d", 498, 120, "LFHD", true},
};

double Percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(std::floor(q * static_cast<double>(v.size() - 1)))];
}

TEST(C3dRealFilesTest, ReadAndFitWithinTheResidualBudget) {
  if (!HaveShared()) GTEST_SKIP() << "no shared data";
  for (const RealFile& rf : kRealFiles) {
    SCOPED_TRACE(rf.name);
    std::string path = SharedPath(std::string("c3d/") + rf.name);
    Result<C3dFile> file = ReadC3d(path);
    ASSERT_TRUE(file) << file.error().ToString();
    EXPECT_EQ(file->processor, C3dProcessor::kIntel);
    EXPECT_TRUE(file->float_storage);
    EXPECT_EQ(file->frame_count, rf.frames);
    EXPECT_EQ(file->point_units, "mm");

    Result<HeadTrack> track = ImportC3d(path, {});
    ASSERT_TRUE(track) << track.error().ToString();
    EXPECT_TRUE(Validate(*track));
    EXPECT_EQ(track->size(), rf.frames);
    EXPECT_DOUBLE_EQ(track->fps, rf.fps);
    EXPECT_EQ(track->info.head.substr(0, std::string(rf.first_head_label).size()),
              rf.first_head_label);
    EXPECT_TRUE(track->Gaps().empty());
    std::vector<double> residuals;
    for (int64_t k = 0; k < track->size(); ++k) residuals.push_back(track->residual_mm[k]);
    double median = Percentile(residuals, 0.5), p95 = Percentile(residuals, 0.95);
    EXPECT_LE(median, 1.0);
    EXPECT_LE(p95, 2.0);
    EXPECT_GT(median, 0.05);  // real markers are never exactly rigid
    bool z_up = false;
    for (const std::string& n : track->info.notes) z_up = z_up || n.find("lab up axis +Z") == 0;
    EXPECT_TRUE(z_up);
    // Upright subjects: the head's vertical stays within 45 degrees of the world's.
    for (int64_t k = 0; k < track->size(); ++k) {
      ASSERT_GT((track->rotations[k] * Vector3d::UnitY()).y(), std::cos(45 * kRadiansPerDegree))
          << k;
    }
    std::printf("%s: %lld frames at %g Hz, residual median %.3f mm, p95 %.3f mm, %zu gaps\n",
                rf.name, static_cast<long long>(track->size()), track->fps, median, p95,
                track->Gaps().size());
  }
}

TEST(C3dRealFilesTest, PiGMotionMissingLfhdFramesAreFittedFromThreeMarkers) {
  if (!HaveShared()) GTEST_SKIP() << "no shared data";
  std::string path = SharedPath("c3d/PiG_Motion-FlatFoot-Full.c3d");
  Result<InspectReport> report = InspectC3d(path, {});
  ASSERT_TRUE(report) << report.error().ToString();
  EXPECT_EQ(report->head_items, (std::vector<std::string>{"LFHD", "RFHD", "LBHD", "RBHD"}));
  EXPECT_EQ(report->gap_frames, 0);
  bool noted = false;
  for (const std::string& n : report->notes)
    noted = noted || n == "head marker LFHD: 30 missing samples";
  EXPECT_TRUE(noted);
  Result<InspectReport> prefixed = InspectC3d(SharedPath("c3d/shd01.c3d"), {});
  ASSERT_TRUE(prefixed);
  EXPECT_EQ(prefixed->items.size(), 27u);
  EXPECT_EQ(prefixed->head_items.front(), "AbcdeFghijk:LFHD");
}

// Plug-in Gait's global head angles (x, y, z in degrees) are Cardan angles in the order
// tilt about the head's lateral axis, obliquity about the forward axis, rotation about the
// vertical: R = Ry(x) Rx(y) Rz(z) in Plug-in Gait axes (X forward, Y left, Z up). The right
// side's output negates y and z.
Matrix3d ViconHead(const C3dPoint& p, bool right) {
  double s = right ? -1.0 : 1.0;
  return (Eigen::AngleAxisd(p.x * kRadiansPerDegree, Vector3d::UnitY()) *
          Eigen::AngleAxisd(s * p.y * kRadiansPerDegree, Vector3d::UnitX()) *
          Eigen::AngleAxisd(s * p.z * kRadiansPerDegree, Vector3d::UnitZ()))
      .toRotationMatrix();
}

// Plug-in Gait's own per-frame head axes from the four markers (no fit): X = front minus back
// midpoints, Z = X cross left, Y = Z cross X.
Matrix3d PlugInGaitAxes(const C3dFile& f, int64_t k, const int64_t idx[4]) {
  Vector3d p[4];
  for (int i = 0; i < 4; ++i) {
    const C3dPoint& q = f.point(k, idx[i]);
    p[i] = Vector3d(q.x, q.y, q.z);
  }
  Vector3d front = (p[0] + p[1]) / 2 - (p[2] + p[3]) / 2;
  Vector3d left = (p[0] + p[2]) / 2 - (p[1] + p[3]) / 2;
  Matrix3d a;
  a.col(0) = front.normalized();
  a.col(2) = front.cross(left).normalized();
  a.col(1) = a.col(2).cross(a.col(0));
  return a;
}

double RotationAngleDeg(const Matrix3d& m) {
  return Eigen::AngleAxisd(m).angle() / kRadiansPerDegree;
}

TEST(C3dRealFilesTest, OrientationAgreesWithViconHeadAngles) {
  if (!HaveShared()) GTEST_SKIP() << "no shared data";
  for (const RealFile& rf : kRealFiles) {
    if (!rf.vicon_angles) continue;
    SCOPED_TRACE(rf.name);
    std::string path = SharedPath(std::string("c3d/") + rf.name);
    Result<C3dFile> file = ReadC3d(path);
    Result<HeadTrack> track = ImportC3d(path, {});
    ASSERT_TRUE(file && track);
    int64_t idx[4];
    const char* names[4] = {"LFHD", "RFHD", "LBHD", "RBHD"};
    for (int i = 0; i < 4; ++i) idx[i] = *FindC3dLabel(file->labels, names[i]);
    for (const char* side : {"LHeadAngles", "RHeadAngles"}) {
      Result<int64_t> angles = FindC3dLabel(file->labels, side);
      ASSERT_TRUE(angles);
      bool right = side[0] == 'R';
      std::vector<int64_t> frames;
      for (int64_t k = 0; k < track->size(); ++k) {
        if (track->is_valid(k) && file->point(k, *angles).valid()) frames.push_back(k);
      }
      ASSERT_GT(frames.size(), 80u);
      std::vector<Matrix3d> vicon, ours, direct;
      for (int64_t k : frames) {
        vicon.push_back(ViconHead(file->point(k, *angles), right));
        ours.push_back(track->rotations[k].toRotationMatrix());
        direct.push_back(PlugInGaitAxes(*file, k, idx));
      }
      // Rotations between two frames are free of the constant parts that differ between the
      // conventions (axis naming, progression frame, head offset): compare their angles over
      // every pair of frames, and between consecutive frames.
      std::vector<double> pair_diff, step_diff, decode_diff;
      double range = 0.0;
      for (size_t i = 0; i < frames.size(); ++i) {
        for (size_t j = i + 1; j < frames.size(); ++j) {
          double v = RotationAngleDeg(vicon[i].transpose() * vicon[j]);
          range = std::max(range, v);
          pair_diff.push_back(std::abs(v - RotationAngleDeg(ours[i].transpose() * ours[j])));
          if (j == i + 1) {
            decode_diff.push_back(
                std::abs(v - RotationAngleDeg(direct[i].transpose() * direct[j])));
            if (frames[j] == frames[i] + 1) step_diff.push_back(pair_diff.back());
          }
        }
      }
      // The decoding of Vicon's angles is right: Plug-in Gait's direct construction matches.
      EXPECT_LT(Percentile(decode_diff, 1.0), 0.01);
      // The head does move (the comparison is not vacuous): 2.2 to 21 degrees in these files.
      EXPECT_GT(range, 2.0);
      // Vicon builds the head axes from the four raw markers of each frame, the fit spreads
      // marker noise over all four: with ~0.5 mm noise on a band ~150 mm long and ~80 mm wide,
      // per-frame axis differences of a few tenths of a degree are expected (atan(0.5/80) =
      // 0.36 deg), and a marker glitch (PiG_Motion frames 26-34) a couple of degrees.
      double median = Percentile(pair_diff, 0.5), p95 = Percentile(pair_diff, 0.95);
      double worst = Percentile(pair_diff, 1.0), step95 = Percentile(step_diff, 0.95);
      EXPECT_LT(median, 0.15);
      EXPECT_LT(p95, 0.6);
      EXPECT_LT(worst, 3.0);
      EXPECT_LT(step95, 0.15);
      std::printf(
          "%s %s: %zu frames, head turns up to %.2f deg; |angle difference| over pairs: "
          "median %.3f p95 %.3f max %.3f deg; consecutive frames p95 %.4f deg\n",
          rf.name, side, frames.size(), range, median, p95, worst, step95);
    }
  }
}

}  // namespace
}  // namespace headmotion::motion
