#include "headmotion/motion/formats/npz/npy.h"

#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

#include "support/test_support.h"

namespace headmotion::motion {
namespace {

using headmotion::testing::HaveShared;
using headmotion::testing::SharedPath;

const NpySource kSrc{"fixture.npy", ""};

// A .npy image with a hand-written header dictionary (padding as numpy does).
std::string RawNpy(const std::string& dict, const std::string& data, int major = 1) {
  std::string header = dict;
  size_t prefix = major == 1 ? 10 : 12;
  size_t total = prefix + header.size() + 1;
  header.append((total + 63) / 64 * 64 - total, ' ');
  header += '\n';
  std::string out = "\x93NUMPY";
  out += static_cast<char>(major);
  out += '\0';
  uint32_t len = static_cast<uint32_t>(header.size());
  out += static_cast<char>(len & 0xff);
  out += static_cast<char>((len >> 8) & 0xff);
  if (major != 1) {
    out += static_cast<char>((len >> 16) & 0xff);
    out += static_cast<char>((len >> 24) & 0xff);
  }
  return out + header + data;
}

template <typename T>
std::string Bytes(const std::vector<T>& v) {
  std::string s(v.size() * sizeof(T), '\0');
  std::memcpy(s.data(), v.data(), s.size());
  return s;
}

TEST(NpyTest, RoundTripsFloat32Matrix) {
  std::vector<float> values = {1.5f, -2.0f, 3.25f, 4.0f, 5.0f, 6.5f};
  std::string bytes = EncodeNpyFloat32({2, 3}, values);
  EXPECT_EQ(bytes.size() % 64, values.size() * 4 % 64);  // data starts on a 64-byte boundary
  Result<NpyArray> a = ParseNpy(bytes, kSrc);
  ASSERT_TRUE(a) << a.error().ToString();
  EXPECT_EQ(a->dtype.Descr(), "<f4");
  EXPECT_EQ(a->ShapeString(), "(2, 3)");
  EXPECT_EQ(a->data_offset % 64, 0);
  Result<std::vector<double>> d = NpyToDoubles(*a, kSrc);
  ASSERT_TRUE(d);
  ASSERT_EQ(d->size(), 6u);
  for (size_t i = 0; i < 6; ++i) EXPECT_DOUBLE_EQ((*d)[i], values[i]);
}

TEST(NpyTest, ReadsEveryNumericDtype) {
  struct Case {
    std::string descr;
    std::string data;
    std::vector<double> expected;
  };
  std::vector<Case> cases = {
      {"<f8", Bytes(std::vector<double>{0.125, -1e300}), {0.125, -1e300}},
      {"<i4", Bytes(std::vector<int32_t>{-7, 2147483647}), {-7, 2147483647}},
      {"<i8", Bytes(std::vector<int64_t>{-9000000000LL, 3}), {-9000000000.0, 3}},
      {"<i2", Bytes(std::vector<int16_t>{-2, 300}), {-2, 300}},
      {"|i1", std::string("\xff\x05", 2), {-1, 5}},
      {"|u1", std::string("\xff\x05", 2), {255, 5}},
      {"<u2", Bytes(std::vector<uint16_t>{65535, 1}), {65535, 1}},
      {"|b1", std::string("\x00\x01", 2), {0, 1}},
      {"<f2", std::string("\x00\x3c\x00\xc0", 4), {1.0, -2.0}},  // IEEE half 1.0, -2.0
      {">f4", std::string("\x3f\xc0\x00\x00\xc0\x20\x00\x00", 8), {1.5, -2.5}},
      {">i4", std::string("\xff\xff\xff\xfe\x00\x00\x01\x00", 8), {-2, 256}},
      {">f8",
       std::string("\x3f\xf0\x00\x00\x00\x00\x00\x00\x40\x00\x00\x00\x00\x00\x00\x00", 16),
       {1.0, 2.0}},
  };
  for (const Case& c : cases) {
    std::string npy =
        RawNpy("{'descr': '" + c.descr + "', 'fortran_order': False, 'shape': (2,), }", c.data);
    Result<NpyArray> a = ParseNpy(npy, kSrc);
    ASSERT_TRUE(a) << c.descr << ": " << a.error().ToString();
    Result<std::vector<double>> d = NpyToDoubles(*a, kSrc);
    ASSERT_TRUE(d) << c.descr;
    ASSERT_EQ(d->size(), 2u) << c.descr;
    EXPECT_DOUBLE_EQ((*d)[0], c.expected[0]) << c.descr;
    EXPECT_DOUBLE_EQ((*d)[1], c.expected[1]) << c.descr;
  }
}

TEST(NpyTest, FortranOrderIsReturnedInCOrder) {
  // The matrix [[1, 2, 3], [4, 5, 6]] stored column by column.
  std::string data = Bytes(std::vector<double>{1, 4, 2, 5, 3, 6});
  std::string npy = RawNpy("{'descr': '<f8', 'fortran_order': True, 'shape': (2, 3), }", data);
  Result<NpyArray> a = ParseNpy(npy, kSrc);
  ASSERT_TRUE(a);
  Result<std::vector<double>> d = NpyToDoubles(*a, kSrc);
  ASSERT_TRUE(d);
  EXPECT_EQ(*d, (std::vector<double>{1, 2, 3, 4, 5, 6}));
}

TEST(NpyTest, ReadsVersion2And3HeadersAndScalars) {
  for (int major : {2, 3}) {
    std::string npy = RawNpy("{\"descr\": \"<i4\", \"fortran_order\": False, \"shape\": ()}",
                             Bytes(std::vector<int32_t>{30}), major);
    Result<NpyArray> a = ParseNpy(npy, kSrc);
    ASSERT_TRUE(a) << a.error().ToString();
    EXPECT_TRUE(a->shape.empty());
    EXPECT_EQ(a->ShapeString(), "()");
    Result<std::vector<double>> d = NpyToDoubles(*a, kSrc);
    ASSERT_TRUE(d);
    EXPECT_EQ(*d, std::vector<double>{30});
  }
}

TEST(NpyTest, ReadsStrings) {
  std::string u = Bytes(std::vector<uint32_t>{'m', 'a', 'l', 'e', 0, 0, 0});
  Result<NpyArray> a =
      ParseNpy(RawNpy("{'descr': '<U7', 'fortran_order': False, 'shape': (), }", u), kSrc);
  ASSERT_TRUE(a);
  Result<std::string> s = NpyToString(*a, kSrc);
  ASSERT_TRUE(s);
  EXPECT_EQ(*s, "male");
  EXPECT_FALSE(NpyToDoubles(*a, kSrc));
  Result<NpyArray> b =
      ParseNpy(RawNpy("{'descr': '|S5', 'fortran_order': False, 'shape': (), }", "smplx"), kSrc);
  ASSERT_TRUE(b);
  EXPECT_EQ(*NpyToString(*b, kSrc), "smplx");
}

TEST(NpyTest, ZeroSizedArraysAreValid) {
  Result<NpyArray> a = ParseNpy(EncodeNpyFloat32({0, 165}, {}), kSrc);
  ASSERT_TRUE(a);
  EXPECT_EQ(a->element_count(), 0);
}

// One case per way a .npy can be wrong, each with where and why.
TEST(NpyTest, InvalidInputsFailWithLocatedMessages) {
  const std::string ok_dict = "{'descr': '<f4', 'fortran_order': False, 'shape': (2, 3), }";
  const std::string six_floats(24, '\0');
  struct Case {
    std::string name;
    std::string bytes;
    std::string location;
    std::string message;
  };
  std::string bad_version = RawNpy(ok_dict, six_floats);
  bad_version[6] = 4;
  std::string long_header = RawNpy(ok_dict, six_floats);
  long_header[8] = '\xff';
  long_header[9] = '\x7f';
  std::vector<Case> cases = {
      {"empty", "", "byte 0", "bad magic"},
      {"bad magic", "\x93NUMPX\x01\x00\x10\x00", "byte 0", "bad magic"},
      {"version 4", bad_version, "byte 6", "npy version 4.0"},
      {"no header length", std::string("\x93NUMPY\x01\x00\x10", 9), "byte 8",
       "before the header length"},
      {"header past the end", long_header.substr(0, 200), "byte 152", "inside the header"},
      {"not a dict", RawNpy("['descr']", six_floats), "byte 10", "expected '{'"},
      {"unknown key", RawNpy("{'descr': '<f4', 'order': 1}", six_floats), "byte 27",
       "unexpected key 'order'"},
      {"missing shape", RawNpy("{'descr': '<f4', 'fortran_order': False}", six_floats), "byte 10",
       "lacks 'shape'"},
      {"structured", RawNpy("{'descr': [('a', '<f4')], 'fortran_order': False, 'shape': (2,)}", ""),
       "byte 20", "structured dtypes"},
      {"object", RawNpy("{'descr': '|O', 'fortran_order': False, 'shape': (2,), }", ""), "byte 20",
       "object arrays"},
      {"complex", RawNpy("{'descr': '<c8', 'fortran_order': False, 'shape': (2,), }", ""),
       "byte 20", "complex"},
      {"byte order", RawNpy("{'descr': '|f4', 'fortran_order': False, 'shape': (2,), }", ""),
       "byte 20", "need a byte order"},
      {"bad bool", RawNpy("{'descr': '<f4', 'fortran_order': 0, 'shape': (2, 3), }", six_floats),
       "byte 44", "True or False"},
      {"negative dimension",
       RawNpy("{'descr': '<f4', 'fortran_order': False, 'shape': (-2, 3), }", six_floats),
       "byte 61", "expected a dimension"},
      {"unterminated shape",
       RawNpy("{'descr': '<f4', 'fortran_order': False, 'shape': (2 3), }", six_floats), "byte 63",
       "expected ',' or ')'"},
      {"data too short", RawNpy(ok_dict, six_floats.substr(0, 20)), "byte 148",
       "needs 24 data bytes, 20 present"},
      {"trailing data", RawNpy(ok_dict, six_floats + "xx"), "byte 152", "2 bytes after"},
      {"huge shape",
       RawNpy("{'descr': '<f8', 'fortran_order': False, 'shape': (99999999999, 99999999999), }",
              ""),
       "byte 128", "needs too many data bytes"},
  };
  for (const Case& c : cases) {
    Result<NpyArray> a = ParseNpy(c.bytes, NpySource{"x.npz", "poses.npy"});
    ASSERT_FALSE(a) << c.name;
    EXPECT_EQ(a.error().file, "x.npz") << c.name;
    EXPECT_EQ(a.error().location, "entry poses.npy, " + c.location) << c.name;
    EXPECT_NE(a.error().message.find(c.message), std::string::npos)
        << c.name << ": " << a.error().ToString();
  }
}

TEST(NpyTest, EveryTruncationFails) {
  std::string npy = EncodeNpyFloat64({3, 2}, {1, 2, 3, 4, 5, 6});
  for (size_t n = 0; n < npy.size(); ++n) {
    Result<NpyArray> a = ParseNpy(std::string_view(npy).substr(0, n), kSrc);
    ASSERT_FALSE(a) << "prefix " << n;
    EXPECT_FALSE(a.error().location.empty());
  }
  EXPECT_TRUE(ParseNpy(npy, kSrc));
}

TEST(NpyTest, CorruptBytesNeverCrashAndFailWithLocations) {
  std::string npy = EncodeNpyFloat32({2, 2}, {1, 2, 3, 4});
  int failures = 0;
  for (size_t i = 0; i < npy.size(); ++i) {
    for (int v : {0x00, 0x20, 0x27, 0x29, 0x2c, 0x39, 0x7f, 0xff}) {
      std::string bad = npy;
      bad[i] = static_cast<char>(v);
      Result<NpyArray> a = ParseNpy(bad, kSrc);
      if (!a) {
        ++failures;
        EXPECT_FALSE(a.error().location.empty());
        continue;
      }
      // Whatever parses must be self-consistent.
      EXPECT_EQ(static_cast<int64_t>(a->data.size()), a->element_count() * a->dtype.item_size);
      if (a->dtype.is_numeric()) {
        EXPECT_TRUE(NpyToDoubles(*a, kSrc));
      }
    }
  }
  EXPECT_GT(failures, 100);
}

std::string SmallNpz(bool compress) {
  Result<std::string> npz =
      EncodeNpz({{"poses.npy", EncodeNpyFloat32({2, 3}, {0.1f, 0.2f, 0.3f, 0.4f, 0.5f, 0.6f})},
                 {"mocap_frame_rate.npy", EncodeNpyInt32({}, {30})}},
                compress);
  EXPECT_TRUE(npz) << npz.error().ToString();
  return npz ? *npz : std::string();
}

TEST(NpzTest, RoundTripsStoredAndDeflatedArchives) {
  for (bool compress : {false, true}) {
    Result<NpzArchive> npz = NpzArchive::FromBuffer(SmallNpz(compress), "mem.npz");
    ASSERT_TRUE(npz) << npz.error().ToString();
    EXPECT_EQ(npz->entries(), (std::vector<std::string>{"poses.npy", "mocap_frame_rate.npy"}));
    EXPECT_TRUE(npz->Has("poses"));
    EXPECT_TRUE(npz->Has("poses.npy"));
    EXPECT_FALSE(npz->Has("trans"));
    Result<NpyArray> poses = npz->Read("poses");
    ASSERT_TRUE(poses);
    EXPECT_EQ(poses->ShapeString(), "(2, 3)");
    Result<NpyArray> missing = npz->Read("trans");
    ASSERT_FALSE(missing);
    EXPECT_EQ(missing.error().code, ErrorCode::kNotFound);
    EXPECT_EQ(missing.error().location, "entry trans.npy");
  }
}

TEST(NpzTest, NotAZipFails) {
  Result<NpzArchive> a = NpzArchive::FromBuffer("short", "x.npz");
  ASSERT_FALSE(a);
  EXPECT_EQ(a.error().location, "byte 0");
  Result<NpzArchive> b = NpzArchive::FromBuffer(std::string(100, 'x'), "x.npz");
  ASSERT_FALSE(b);
  EXPECT_NE(b.error().message.find("not a readable zip"), std::string::npos);
  Result<NpzArchive> c = NpzArchive::Open("/nonexistent/take.npz");
  ASSERT_FALSE(c);
  EXPECT_EQ(c.error().code, ErrorCode::kNotFound);
  Result<NpzArchive> d = NpzArchive::Open(headmotion::testing::TempDir().string());
  ASSERT_FALSE(d);
  EXPECT_EQ(d.error().message, "is a directory, not a file");
}

// Truncated or corrupted archives either fail cleanly or yield consistent arrays.
TEST(NpzTest, TruncationAndCorruptBytesNeverCrash) {
  for (bool compress : {false, true}) {
    std::string npz = SmallNpz(compress);
    for (size_t n = 0; n < npz.size(); ++n) {
      Result<NpzArchive> a = NpzArchive::FromBuffer(npz.substr(0, n), "t.npz");
      if (!a) continue;
      // A zip cut short loses its central directory, so no prefix may read back whole.
      Result<NpyArray> p = a->Read("poses");
      Result<NpyArray> f = a->Read("mocap_frame_rate");
      EXPECT_FALSE(p && f) << "prefix " << n;
    }
    int detected = 0;
    for (size_t i = 0; i < npz.size(); ++i) {
      std::string bad = npz;
      bad[i] = static_cast<char>(bad[i] ^ 0x5a);
      Result<NpzArchive> a = NpzArchive::FromBuffer(bad, "c.npz");
      if (!a) {
        ++detected;
        continue;
      }
      for (const std::string& entry : a->entries()) {
        Result<NpyArray> arr = a->Read(entry);
        if (!arr) {
          ++detected;
          EXPECT_FALSE(arr.error().location.empty());
          continue;
        }
        if (arr->dtype.is_numeric()) {
          EXPECT_TRUE(NpyToDoubles(*arr, NpySource{"c.npz", entry}));
        }
      }
    }
    EXPECT_GT(detected, static_cast<int>(npz.size() / 2)) << "compress " << compress;
  }
}

TEST(NpzTest, CorruptDataIsCaughtByTheChecksum) {
  std::string npz = SmallNpz(false);
  // The first entry's data: flip a float byte inside the stored poses.npy.
  size_t at = npz.find("\x93NUMPY") + 128 + 2;
  npz[at] = static_cast<char>(npz[at] ^ 0x01);
  Result<NpzArchive> a = NpzArchive::FromBuffer(npz, "crc.npz");
  ASSERT_TRUE(a);
  Result<NpyArray> poses = a->Read("poses");
  ASSERT_FALSE(poses);
  EXPECT_EQ(poses.error().code, ErrorCode::kCorrupt);
  EXPECT_NE(poses.error().location.find("entry poses.npy"), std::string::npos);
}

TEST(NpzTest, ReadsTheBeat2Take) {
  if (!HaveShared()) GTEST_SKIP() << "no shared data";
  Result<NpzArchive> npz = NpzArchive::Open(SharedPath("corpus/beat2/2_scott_0_1_1.npz"));
  ASSERT_TRUE(npz) << npz.error().ToString();
  EXPECT_EQ(npz->entries().size(), 7u);
  Result<NpyArray> poses = npz->Read("poses");
  ASSERT_TRUE(poses);
  EXPECT_EQ(poses->dtype.Descr(), "<f4");
  EXPECT_EQ(poses->ShapeString(), "(1906, 165)");
  Result<NpyArray> trans = npz->Read("trans");
  ASSERT_TRUE(trans);
  EXPECT_EQ(trans->dtype.Descr(), "<f8");
  Result<NpyArray> fps = npz->Read("mocap_frame_rate");
  ASSERT_TRUE(fps);
  EXPECT_EQ(*NpyToDoubles(*fps, {}), std::vector<double>{30});
  Result<NpyArray> model = npz->Read("model");
  ASSERT_TRUE(model);
  EXPECT_EQ(*NpyToString(*model, {}), "smplx2020");
  // Pelvis height (y, metres) is plausible for a standing speaker: Y is up.
  Result<std::vector<double>> t = NpyToDoubles(*trans, {});
  ASSERT_TRUE(t);
  EXPECT_GT((*t)[1], 0.8);
  EXPECT_LT((*t)[1], 1.6);
}

}  // namespace
}  // namespace headmotion::motion
