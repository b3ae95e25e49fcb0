// Readers of the exported formats on input they did not write: glTF from other tools
// (CUBICSPLINE, normalized integers, interleaved buffers, external buffers), and invalid
// motion JSON, glTF and GLB, one defect per case, plus truncation and corrupt-byte loops.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <numbers>

#include "headmotion/motion/export.h"
#include "headmotion/motion/formats/gltf/gltf.h"
#include "headmotion/motion/formats/motion_json/motion_json.h"
#include "headmotion/motion/import.h"
#include "support/test_support.h"

namespace headmotion::motion {
namespace {

using headmotion::testing::TempDir;
using headmotion::testing::WriteFile;
using Json = nlohmann::json;

HeadTrack SmallTrack(int frames = 6, bool translation = true) {
  HeadTrack t;
  t.fps = 25.0;
  t.start_time_s = 2.0;
  for (int i = 0; i < frames; ++i) {
    t.rotations.push_back(FromYawPitchRoll({0.1 * i, -0.05 * i, 0.02 * i}));
    if (translation) t.translations_m.emplace_back(0.001 * i, 0.1, -0.002 * i);
  }
  return t;
}

std::string Base64(const std::string& bytes) {
  static const char* kDigits = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const auto n = static_cast<uint32_t>(static_cast<unsigned char>(bytes[i]) << 16 |
                                         static_cast<unsigned char>(bytes[i + 1]) << 8 |
                                         static_cast<unsigned char>(bytes[i + 2]));
    for (int k = 3; k >= 0; --k) out += kDigits[(n >> (6 * k)) & 63];
  }
  if (i < bytes.size()) {
    uint32_t n = static_cast<uint32_t>(static_cast<unsigned char>(bytes[i])) << 16;
    if (i + 1 < bytes.size())
      n |= static_cast<uint32_t>(static_cast<unsigned char>(bytes[i + 1])) << 8;
    out += kDigits[(n >> 18) & 63];
    out += kDigits[(n >> 12) & 63];
    out += i + 1 < bytes.size() ? kDigits[(n >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

// Little-endian buffer bytes built by the tests.
struct Bytes {
  std::string data;
  size_t Floats(std::initializer_list<float> values) {
    const size_t at = data.size();
    for (float v : values) {
      char b[4];
      std::memcpy(b, &v, 4);
      data.append(b, 4);
    }
    return at;
  }
  size_t Shorts(std::initializer_list<int16_t> values) {
    const size_t at = data.size();
    for (int16_t v : values) {
      data += static_cast<char>(v & 0xFF);
      data += static_cast<char>((v >> 8) & 0xFF);
    }
    return at;
  }
};

// A glTF document with one buffer (embedded), the given views and accessors, two nodes
// ("neck" -> "Head") and one animation rotating node 1 with sampler input 0 / output 1.
Json Document(const Bytes& bytes, Json views, Json accessors, const std::string& interpolation) {
  Json doc;
  doc["asset"] = {{"version", "2.0"}};
  doc["buffers"] =
      Json::array({{{"byteLength", bytes.data.size()},
                    {"uri", "data:application/octet-stream;base64," + Base64(bytes.data)}}});
  doc["bufferViews"] = std::move(views);
  doc["accessors"] = std::move(accessors);
  doc["nodes"] = Json::array({{{"name", "neck"}, {"children", {1}}}, {{"name", "Head"}}});
  doc["scenes"] = Json::array({{{"nodes", {0}}}});
  doc["animations"] = Json::array(
      {{{"channels",
         Json::array({{{"sampler", 0}, {"target", {{"node", 1}, {"path", "rotation"}}}}})},
        {"samplers",
         Json::array({{{"input", 0}, {"output", 1}, {"interpolation", interpolation}}})}}});
  return doc;
}

Json View(size_t offset, size_t length, size_t stride = 0) {
  Json v = {{"buffer", 0}, {"byteOffset", offset}, {"byteLength", length}};
  if (stride) v["byteStride"] = stride;
  return v;
}

Json Accessor(int view, int component, const char* type, size_t count, bool normalized = false) {
  Json a = {{"bufferView", view}, {"componentType", component}, {"type", type}, {"count", count}};
  if (normalized) a["normalized"] = true;
  return a;
}

Result<HeadTrack> Parse(const Json& doc, const GltfReadOptions& options = {}) {
  return ParseGltfHeadTrack(doc.dump(), "foreign.gltf", options);
}

const Eigen::Quaterniond kQ[3] = {
    Eigen::Quaterniond::Identity(),
    FromYawPitchRoll({0.3, 0.0, 0.0}),
    FromYawPitchRoll({0.3, -0.2, 0.1}),
};

TEST(GltfForeignTest, LinearFloatsWithoutExtrasGiveTheRateFromTheSpacing) {
  Bytes b;
  b.Floats({1.0f, 1.04f, 1.08f});
  for (const Eigen::Quaterniond& q : kQ) {
    b.Floats({static_cast<float>(q.x()), static_cast<float>(q.y()), static_cast<float>(q.z()),
              static_cast<float>(q.w())});
  }
  Json doc = Document(b, {View(0, 12), View(12, 48)},
                      {Accessor(0, 5126, "SCALAR", 3), Accessor(1, 5126, "VEC4", 3)}, "LINEAR");
  Result<HeadTrack> t = Parse(doc);
  ASSERT_TRUE(t.ok()) << t.error().ToString();
  EXPECT_EQ(t->size(), 3);
  EXPECT_DOUBLE_EQ(t->fps, 25.0);  // 24.99999.. from 32-bit times, snapped.
  EXPECT_NEAR(t->start_time_s, 1.0, 1e-9);
  EXPECT_EQ(t->info.head, "Head");  // Case-insensitive default.
  EXPECT_EQ(t->info.reference, "neck");
  EXPECT_FALSE(t->has_translation());
  for (int i = 0; i < 3; ++i) EXPECT_LE(t->rotations[i].angularDistance(kQ[i]), 1e-6);

  // STEP keyframes are read the same way; an unknown interpolation is refused.
  doc["animations"][0]["samplers"][0]["interpolation"] = "STEP";
  EXPECT_TRUE(Parse(doc).ok());
  // One keyframe per frame: uneven times are refused with the way out.
  Bytes uneven = b;
  std::memcpy(uneven.data.data() + 8, "\0\0\xa0\x3f", 4);  // 1.25 s
  Json bad = Document(uneven, doc["bufferViews"], doc["accessors"], "LINEAR");
  Result<HeadTrack> u = Parse(bad);
  ASSERT_FALSE(u.ok());
  EXPECT_EQ(u.error().code, ErrorCode::kData);
  EXPECT_EQ(u.error().location, "animations[0].samplers[0]");
  EXPECT_NE(u.error().message.find("breaks the even spacing"), std::string::npos)
      << u.error().ToString();
  // The rate given as an option does not excuse uneven keyframes.
  GltfReadOptions with_fps;
  with_fps.fps = 25.0;
  EXPECT_FALSE(Parse(bad, with_fps).ok());
}

TEST(GltfForeignTest, CubicSplineNormalizedShortsAndInterleavedViews) {
  // CUBICSPLINE: in-tangent, value, out-tangent per keyframe; tangents are not rotations.
  Bytes b;
  b.Floats({0.0f, 0.5f});
  for (const Eigen::Quaterniond& q : {kQ[1], kQ[2]}) {
    b.Floats({9, 9, 9, 9});
    b.Floats({static_cast<float>(q.x()), static_cast<float>(q.y()), static_cast<float>(q.z()),
              static_cast<float>(q.w())});
    b.Floats({-9, 9, -9, 9});
  }
  Json doc =
      Document(b, {View(0, 8), View(8, 96)},
               {Accessor(0, 5126, "SCALAR", 2), Accessor(1, 5126, "VEC4", 6)}, "CUBICSPLINE");
  Result<HeadTrack> t = Parse(doc);
  ASSERT_TRUE(t.ok()) << t.error().ToString();
  EXPECT_DOUBLE_EQ(t->fps, 2.0);
  EXPECT_LE(t->rotations[0].angularDistance(kQ[1]), 1e-6);
  EXPECT_LE(t->rotations[1].angularDistance(kQ[2]), 1e-6);
  doc["accessors"][1]["count"] = 4;  // Not 3 per keyframe.
  Result<HeadTrack> wrong = Parse(doc);
  ASSERT_FALSE(wrong.ok());
  EXPECT_NE(wrong.error().message.find("needs 3 each"), std::string::npos);

  // Normalized signed shorts, interleaved with another attribute (stride 16 bytes).
  Bytes s;
  s.Floats({0.0f, 0.1f, 0.2f});
  for (const Eigen::Quaterniond& q : kQ) {
    auto c = [](double v) { return static_cast<int16_t>(std::lround(v * 32767.0)); };
    s.Shorts({c(q.x()), c(q.y()), c(q.z()), c(q.w())});
    s.Floats({123.0f, 456.0f});  // Another attribute in the same view.
  }
  Json shorts =
      Document(s, {View(0, 12), View(12, 48, 16)},
               {Accessor(0, 5126, "SCALAR", 3), Accessor(1, 5122, "VEC4", 3, true)}, "LINEAR");
  t = Parse(shorts);
  ASSERT_TRUE(t.ok()) << t.error().ToString();
  EXPECT_DOUBLE_EQ(t->fps, 10.0);
  for (int i = 0; i < 3; ++i) EXPECT_LE(t->rotations[i].angularDistance(kQ[i]), 2e-4) << i;
  shorts["accessors"][1].erase("normalized");
  Result<HeadTrack> raw = Parse(shorts);
  ASSERT_FALSE(raw.ok());
  EXPECT_NE(raw.error().message.find("normalized"), std::string::npos) << raw.error().ToString();
}

TEST(GltfForeignTest, NodeChoiceAndNotes) {
  Result<std::string> text = FormatGltf(SmallTrack(), {}, false);
  ASSERT_TRUE(text.ok());
  Json doc = Json::parse(*text);
  // Animate the parent too, and add a second animation.
  Json parent_channel = doc["animations"][0]["channels"][0];
  parent_channel["target"]["node"] = 0;
  doc["animations"][0]["channels"].push_back(parent_channel);
  doc["animations"].push_back(doc["animations"][0]);
  doc["animations"][1]["name"] = "other";
  GltfReadOptions neck;
  neck.node = "NECK";
  Result<HeadTrack> t = Parse(doc, neck);
  ASSERT_TRUE(t.ok()) << t.error().ToString();
  EXPECT_EQ(t->info.head, "neck");
  EXPECT_EQ(t->info.reference, "world");
  t = Parse(doc);
  ASSERT_TRUE(t.ok());
  EXPECT_EQ(t->info.head, "head");
  ASSERT_EQ(t->info.notes.size(), 2u);
  EXPECT_NE(t->info.notes[0].find("parent node 'neck' is animated too"), std::string::npos);
  EXPECT_NE(t->info.notes[1].find("2 animations; read 'head_motion'"), std::string::npos);
  GltfReadOptions missing;
  missing.node = "skull";
  Result<HeadTrack> m = Parse(doc, missing);
  ASSERT_FALSE(m.ok());
  EXPECT_EQ(m.error().code, ErrorCode::kNotFound);
  EXPECT_NE(m.error().message.find("(nodes: neck, head)"), std::string::npos) << m.error().message;
}

TEST(GltfForeignTest, ExternalBuffersOnlyFromTheFilesOwnFolder) {
  const auto dir = TempDir();
  Result<std::string> text = FormatGltf(SmallTrack(), {}, false);
  ASSERT_TRUE(text.ok());
  Json doc = Json::parse(*text);
  // The same buffer as bytes: the BIN chunk of the .glb form.
  Result<std::string> glb = FormatGltf(SmallTrack(), {}, true);
  ASSERT_TRUE(glb.ok());
  uint32_t json_length = 0;
  std::memcpy(&json_length, glb->data() + 12, 4);
  const std::string bin = glb->substr(20 + json_length + 8);
  ASSERT_GE(bin.size(), doc["buffers"][0]["byteLength"].get<size_t>());
  std::filesystem::create_directories(dir / "take");
  WriteFile(dir / "take" / "motion.bin", bin);
  WriteFile(dir / "outside.bin", bin);
  doc["buffers"][0]["uri"] = "motion.bin";
  doc["buffers"][0]["byteLength"] = bin.size();
  WriteFile(dir / "take" / "take.gltf", doc.dump());
  Result<HeadTrack> beside = ImportHeadTrack((dir / "take" / "take.gltf").string(), {});
  ASSERT_TRUE(beside.ok()) << beside.error().ToString();
  EXPECT_EQ(beside->size(), 6);
  for (const char* escape : {"../outside.bin", "%2e%2e/outside.bin", "/etc/passwd", "sub/x.bin"}) {
    doc["buffers"][0]["uri"] = escape;
    WriteFile(dir / "take" / "escape.gltf", doc.dump());
    Result<HeadTrack> t = ImportHeadTrack((dir / "take" / "escape.gltf").string(), {});
    ASSERT_FALSE(t.ok()) << escape;
    EXPECT_NE(t.error().message.find("not read"), std::string::npos) << t.error().ToString();
  }
  // From memory nothing external is read at all.
  doc["buffers"][0]["uri"] = "motion.bin";
  EXPECT_FALSE(ParseGltfHeadTrack(doc.dump(), "mem.gltf").ok());
}

// One defect per case, applied to a valid document; each must fail with a located error.
TEST(GltfInvalidTest, EveryDefectFailsWithALocatedError) {
  Result<std::string> text = FormatGltf(SmallTrack(), {}, false);
  ASSERT_TRUE(text.ok());
  const Json valid = Json::parse(*text);
  ASSERT_TRUE(Parse(valid).ok());
  struct Case {
    const char* name;
    std::function<void(Json&)> edit;
    const char* message;
  };
  const std::vector<Case> cases = {
      {"no asset", [](Json& d) { d.erase("asset"); }, "glTF: "},
      {"no animations", [](Json& d) { d.erase("animations"); }, "no animation rotates a node"},
      {"input accessor missing", [](Json& d) { d["animations"][0]["samplers"][0]["input"] = 99; },
       "does not exist"},
      {"channel sampler missing", [](Json& d) { d["animations"][0]["channels"][0]["sampler"] = 7; },
       "sampler 7"},
      {"times as VEC3", [](Json& d) { d["accessors"][0]["type"] = "VEC3"; }, "element type"},
      {"rotation as VEC3", [](Json& d) { d["accessors"][1]["type"] = "VEC3"; }, "element type"},
      {"unsigned int", [](Json& d) { d["accessors"][1]["componentType"] = 5125; },
       "component type"},
      {"integer times",
       [](Json& d) {
         d["accessors"][0]["componentType"] = 5123;
         d["accessors"][0]["normalized"] = true;
       },
       "normalized rotations"},
      {"count past the view", [](Json& d) { d["accessors"][1]["count"] = 7; }, "run past"},
      {"huge count", [](Json& d) { d["accessors"][1]["count"] = 4000000000u; }, "run past"},
      {"offset past the view", [](Json& d) { d["accessors"][1]["byteOffset"] = 4; }, "run past"},
      {"view past the buffer", [](Json& d) { d["bufferViews"][1]["byteLength"] = 100000; },
       "past the buffer"},
      {"stride too small", [](Json& d) { d["bufferViews"][1]["byteStride"] = 8; }, ""},
      {"no bufferView", [](Json& d) { d["accessors"][1].erase("bufferView"); }, ""},
      {"sparse",
       [](Json& d) {
         d["accessors"][1]["sparse"] = {{"count", 1},
                                        {"indices", {{"bufferView", 0}, {"componentType", 5123}}},
                                        {"values", {{"bufferView", 1}}}};
       },
       "sparse"},
      {"interpolation",
       [](Json& d) { d["animations"][0]["samplers"][0]["interpolation"] = "BEZIER"; },
       "interpolation"},
      {"output count", [](Json& d) { d["accessors"][1]["count"] = 5; }, "5 elements for 6"},
      {"translation on other keyframes",
       [](Json& d) {
         d["accessors"].push_back(d["accessors"][0]);
         d["accessors"].back()["count"] = 5;
         d["animations"][0]["samplers"][1]["input"] = d["accessors"].size() - 1;
       },
       "keyframes"},
      {"extras fps", [](Json& d) { d["animations"][0]["extras"]["headmotion"]["fps"] = -3; },
       "needs a positive, finite frame rate"},
      {"extras fps text", [](Json& d) { d["animations"][0]["extras"]["headmotion"]["fps"] = "25"; },
       "finite number"},
      {"extras start",
       [](Json& d) { d["animations"][0]["extras"]["headmotion"]["start_time_s"] = 9; },
       "disagrees"},
      {"extras fps disagrees",
       [](Json& d) { d["animations"][0]["extras"]["headmotion"]["fps"] = 50; }, "even spacing"},
      {"extras not object", [](Json& d) { d["animations"][0]["extras"]["headmotion"] = 1; },
       "not an object"},
      {"buffer byteLength", [](Json& d) { d["buffers"][0]["byteLength"] = 3; },
       "is 3 but the data URI holds"},
      {"bad data uri",
       [](Json& d) { d["buffers"][0]["uri"] = "data:application/octet-stream;base64,@@@"; },
       "payload is not base64"},
      {"deep extras",
       [](Json& d) {
         Json deep = Json::array();
         for (int i = 0; i < 100; ++i) deep = Json::array({deep});
         d["extras"] = deep;
       },
       "nests deeper than 64"},
  };
  for (const Case& c : cases) {
    Json doc = valid;
    c.edit(doc);
    Result<HeadTrack> t = Parse(doc);
    ASSERT_FALSE(t.ok()) << c.name;
    EXPECT_EQ(t.error().file, "foreign.gltf") << c.name;
    EXPECT_FALSE(t.error().location.empty()) << c.name << ": " << t.error().ToString();
    EXPECT_NE(t.error().message.find(c.message), std::string::npos)
        << c.name << ": " << t.error().ToString();
  }
  // Rotations that are not unit quaternions.
  Bytes b;
  b.Floats({0.0f, 0.04f});
  b.Floats({0, 0, 0, 2});
  b.Floats({0, 0, 0, 1});
  Json doc = Document(b, {View(0, 8), View(8, 32)},
                      {Accessor(0, 5126, "SCALAR", 2), Accessor(1, 5126, "VEC4", 2)}, "LINEAR");
  Result<HeadTrack> t = Parse(doc);
  ASSERT_FALSE(t.ok());
  EXPECT_NE(t.error().message.find("not a unit quaternion (norm 2)"), std::string::npos);
  // Times that do not increase.
  Bytes d;
  d.Floats({0.5f, 0.5f});
  d.Floats({0, 0, 0, 1});
  d.Floats({0, 0, 0, 1});
  t = Parse(Document(d, {View(0, 8), View(8, 32)},
                     {Accessor(0, 5126, "SCALAR", 2), Accessor(1, 5126, "VEC4", 2)}, "LINEAR"));
  ASSERT_FALSE(t.ok());
  EXPECT_NE(t.error().message.find("does not follow"), std::string::npos);
  // Syntax errors carry the line and column.
  t = ParseGltfHeadTrack("{\n  \"asset\": {\"version\": \"2.0\"},\n  oops\n}", "x.gltf");
  ASSERT_FALSE(t.ok());
  EXPECT_EQ(t.error().location, "line 3, column 3") << t.error().ToString();
}

TEST(GltfInvalidTest, GlbContainerDefectsNameTheirByte) {
  Result<std::string> good = FormatGltf(SmallTrack(), {}, true);
  ASSERT_TRUE(good.ok());
  ASSERT_TRUE(ParseGltfHeadTrack(*good, "x.glb").ok());
  uint32_t json_length = 0;
  std::memcpy(&json_length, good->data() + 12, 4);
  auto set32 = [](std::string bytes, size_t at, uint32_t value) {
    std::memcpy(bytes.data() + at, &value, 4);
    return bytes;
  };
  struct Case {
    const char* name;
    std::string bytes;
    const char* location;
  };
  const std::vector<Case> cases = {
      {"short header", good->substr(0, 16), "byte 16"},
      {"version 1", set32(*good, 4, 1), "byte 4"},
      {"length past the end", set32(*good, 8, static_cast<uint32_t>(good->size() + 4)), "byte 8"},
      {"length below 20", set32(*good, 8, 12), "byte 8"},
      {"JSON chunk type", set32(*good, 16, 0x12345678), "byte 16"},
      {"JSON chunk too long", set32(*good, 12, 0xFFFFFFF0u), "byte 12"},
      {"JSON chunk unaligned", set32(*good, 12, json_length - 1), "byte 12"},
      {"BIN chunk type", set32(*good, 20 + json_length + 4, 0x11111111), ""},
      {"BIN chunk too long", set32(*good, 20 + json_length, 0x7FFFFFF0u), ""},
  };
  for (const Case& c : cases) {
    Result<HeadTrack> t = ParseGltfHeadTrack(c.bytes, "x.glb");
    ASSERT_FALSE(t.ok()) << c.name;
    EXPECT_FALSE(t.error().location.empty()) << c.name << ": " << t.error().ToString();
    if (*c.location) {
      EXPECT_EQ(t.error().location, c.location) << c.name << ": " << t.error().ToString();
    }
  }
}

TEST(MotionJsonInvalidTest, EveryDefectFailsWithALocatedError) {
  HeadTrack track = SmallTrack(4);
  track.valid = {1, 1, 0, 1};
  track.rotations[2] = Eigen::Quaterniond(NAN, NAN, NAN, NAN);
  Result<std::string> text = FormatMotionJson(track);
  ASSERT_TRUE(text.ok());
  const Json valid = Json::parse(*text);
  ASSERT_TRUE(ParseMotionJson(valid.dump(), "m.json").ok());
  struct Case {
    const char* name;
    std::function<void(Json&)> edit;
    const char* location;
    const char* message;
  };
  const std::vector<Case> cases = {
      {"array root", [](Json& d) { d = Json::array({d}); }, "top level", "one object"},
      {"number root", [](Json& d) { d = 0.071; }, "top level", "one object"},
      {"no format", [](Json& d) { d.erase("format"); }, "field format", "missing"},
      {"other format", [](Json& d) { d["format"] = "gltf"; }, "field format",
       "not 'headmotion-motion'"},
      {"newer version", [](Json& d) { d["version"] = 2; }, "field version",
       "newer than this reader"},
      {"version text", [](Json& d) { d["version"] = "1"; }, "field version", "not an integer"},
      {"version 0", [](Json& d) { d["version"] = 0; }, "field version", "1 or more"},
      {"no fps", [](Json& d) { d.erase("fps"); }, "field fps", "missing"},
      {"fps 0", [](Json& d) { d["fps"] = 0; }, "field fps", "positive"},
      {"fps text", [](Json& d) { d["fps"] = "25"; }, "field fps", "expected a number"},
      {"start null", [](Json& d) { d["start_time_s"] = nullptr; }, "field start_time_s", "number"},
      {"frames 0", [](Json& d) { d["frames"] = 0; }, "field frames", "1 or more"},
      {"frames 2.5", [](Json& d) { d["frames"] = 2.5; }, "field frames", "not an integer"},
      {"frames too many",
       [](Json& d) {
         d["frames"] = 5;
         d.erase("duration_s");
       },
       "field valid", "5 flags"},
      {"duration", [](Json& d) { d["duration_s"] = 1.0; }, "field duration_s", "disagrees"},
      {"quaternion short",
       [](Json& d) {
         d["quaternions_wxyz"][1] = {1, 0, 0};
       },
       "field quaternions_wxyz[1]", "4 numbers"},
      {"quaternion text", [](Json& d) { d["quaternions_wxyz"][3][2] = "0"; },
       "field quaternions_wxyz[3][2]", "expected a number"},
      {"quaternion null in a valid frame", [](Json& d) { d["quaternions_wxyz"][0][0] = nullptr; },
       "field quaternions_wxyz[0][0]", "null in a frame with a sample"},
      {"quaternion not unit",
       [](Json& d) {
         d["quaternions_wxyz"][1] = {2, 0, 0, 0};
       },
       "field quaternions_wxyz[1]", "unit length"},
      {"quaternions not array", [](Json& d) { d["quaternions_wxyz"] = 4; },
       "field quaternions_wxyz", "array of frames"},
      {"quaternion count", [](Json& d) { d["quaternions_wxyz"].erase(0); },
       "field quaternions_wxyz", "holds 3 frames"},
      {"valid 2", [](Json& d) { d["valid"][0] = 2; }, "field valid[0]", "0 or 1"},
      {"no rotations",
       [](Json& d) {
         d.erase("quaternions_wxyz");
         d.erase("euler_deg");
       },
       "field quaternions_wxyz", "neither"},
      {"euler without order",
       [](Json& d) {
         d.erase("quaternions_wxyz");
         d.erase("rotation_order");
       },
       "field rotation_order", "missing"},
      {"euler bad order",
       [](Json& d) {
         d.erase("quaternions_wxyz");
         d["rotation_order"] = "XXZ";
       },
       "field rotation_order", "unknown rotation order"},
      {"translation width",
       [](Json& d) {
         d["translations_m"][2] = {0, 0};
       },
       "field translations_m[2]", "3 numbers"},
      {"residual text",
       [](Json& d) {
         d["residual_mm"] = {"a", 1, 2, 3};
       },
       "field residual_mm[0]", "expected a number"},
  };
  for (const Case& c : cases) {
    Json doc = valid;
    if (std::string(c.name) == "residual text") doc["residual_mm"] = {0, 0, 0, 0};
    c.edit(doc);
    Result<HeadTrack> t = ParseMotionJson(doc.dump(1), "m.json");
    ASSERT_FALSE(t.ok()) << c.name;
    EXPECT_EQ(t.error().file, "m.json") << c.name;
    EXPECT_EQ(t.error().location, c.location) << c.name << ": " << t.error().ToString();
    EXPECT_NE(t.error().message.find(c.message), std::string::npos)
        << c.name << ": " << t.error().ToString();
  }
  Result<HeadTrack> syntax =
      ParseMotionJson("{\n  \"format\": \"headmotion-motion\",\n  ]", "m.json");
  ASSERT_FALSE(syntax.ok());
  EXPECT_EQ(syntax.error().location, "line 3, column 3") << syntax.error().ToString();
  // A number beyond double range is located by its token.
  Result<HeadTrack> overflow =
      ParseMotionJson("{\"format\": \"headmotion-motion\",\n \"fps\": 2e999}", "m.json");
  ASSERT_FALSE(overflow.ok());
  EXPECT_EQ(overflow.error().location, "line 2, column 9") << overflow.error().ToString();
  Result<HeadTrack> gltf_overflow = ParseGltfHeadTrack("{\"asset\": 1e999}", "o.gltf");
  ASSERT_FALSE(gltf_overflow.ok());
  EXPECT_EQ(gltf_overflow.error().location, "line 1, column 11")
      << gltf_overflow.error().ToString();
  Result<HeadTrack> newer = ParseMotionJson("{\"format\": \"headmotion-motion\", \"version\": 9}");
  ASSERT_FALSE(newer.ok());
  EXPECT_EQ(newer.error().code, ErrorCode::kUnsupported);
}

TEST(MotionJsonTest, EulerAnglesAloneAreReadInTheirOrder) {
  const HeadTrack track = SmallTrack(5);
  for (RotationOrder order : {RotationOrder::kYXZ, RotationOrder::kZXY, RotationOrder::kXYZ}) {
    ExportOptions options;
    options.rotation_order = order;
    Result<std::string> text = FormatMotionJson(track, options);
    ASSERT_TRUE(text.ok());
    Json doc = Json::parse(*text);
    doc.erase("quaternions_wxyz");
    Result<HeadTrack> t = ParseMotionJson(doc.dump(), "e.json");
    ASSERT_TRUE(t.ok()) << t.error().ToString();
    for (int64_t i = 0; i < track.size(); ++i) {
      EXPECT_LE(t->rotations[i].angularDistance(track.rotations[i]), 1e-12);
    }
  }
}

// Every prefix and single-byte corruptions of each format: no crash, and either a located
// error or a track that validates.
void CheckDamaged(const std::string& bytes, const std::string& name,
                  const std::function<Result<HeadTrack>(const std::string&)>& parse) {
  int failures = 0;
  for (size_t n = 0; n < bytes.size(); ++n) {
    Result<HeadTrack> t = parse(bytes.substr(0, n));
    // Text may lose its trailing newline and stay whole.
    if (bytes.find_first_not_of(" \r\n", n) == std::string::npos) continue;
    ASSERT_FALSE(t.ok()) << name << " prefix " << n;
    ASSERT_FALSE(t.error().location.empty())
        << name << " prefix " << n << ": " << t.error().ToString();
    ++failures;
  }
  const size_t step = std::max<size_t>(1, bytes.size() / 1500);
  for (size_t at = 0; at < bytes.size(); at += step) {
    for (char value : {'\0', '\xFF', '"', '9', '{'}) {
      std::string damaged = bytes;
      damaged[at] = value;
      Result<HeadTrack> t = parse(damaged);
      if (t.ok()) {
        EXPECT_TRUE(Validate(*t).ok()) << name << " byte " << at;
      } else {
        ASSERT_FALSE(t.error().location.empty())
            << name << " byte " << at << ": " << t.error().ToString();
      }
    }
  }
  EXPECT_GT(failures, 0);
}

TEST(ExportReadersDamageTest, TruncatedAndCorruptFilesNeverCrash) {
  const HeadTrack track = SmallTrack(3);
  ExportOptions no_mesh;
  no_mesh.gltf_mesh = false;
  Result<std::string> glb = FormatGltf(track, no_mesh, true);
  Result<std::string> gltf = FormatGltf(track, no_mesh, false);
  Result<std::string> json = FormatMotionJson(track);
  ASSERT_TRUE(glb.ok() && gltf.ok() && json.ok());
  auto gltf_parse = [](const std::string& b) { return ParseGltfHeadTrack(b, "d.glb"); };
  CheckDamaged(*glb, "glb", gltf_parse);
  CheckDamaged(*gltf, "gltf", gltf_parse);
  CheckDamaged(*json, "json", [](const std::string& b) { return ParseMotionJson(b, "d.json"); });
}

}  // namespace
}  // namespace headmotion::motion
