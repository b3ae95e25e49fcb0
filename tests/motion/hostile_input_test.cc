// Motion readers on hostile input: line endings of every platform, absurd frame rates in the
// file and in the options, repeated JSON keys, glTF fields tinygltf would misread, node
// cycles, and control characters that must not reach a message raw. One defect per case.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "headmotion/motion/export.h"
#include "headmotion/motion/formats/bvh/bvh.h"
#include "headmotion/motion/formats/face_csv/face_csv.h"
#include "headmotion/motion/formats/gltf/gltf.h"
#include "headmotion/motion/formats/head_track_csv/head_track_csv.h"
#include "headmotion/motion/formats/motion_json/motion_json.h"
#include "headmotion/motion/frame_rate.h"
#include "headmotion/motion/import.h"
#include "support/test_support.h"

namespace headmotion::motion {
namespace {

using headmotion::testing::TempDir;
using headmotion::testing::WriteFile;
using Json = nlohmann::json;

// Two joints, three frames; `eol` ends every line.
std::string TinyBvh(const std::string& eol, const std::string& frame_time = "0.04") {
  const std::vector<std::string> lines = {
      "HIERARCHY",
      "ROOT Hips",
      "{",
      "\tOFFSET 0 90 0",
      "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation",
      "\tJOINT Head",
      "\t{",
      "\t\tOFFSET 0 60 0",
      "\t\tCHANNELS 3 Zrotation Xrotation Yrotation",
      "\t\tEnd Site",
      "\t\t{",
      "\t\t\tOFFSET 0 20 0",
      "\t\t}",
      "\t}",
      "}",
      "MOTION",
      "Frames: 3",
      "Frame Time: " + frame_time,
      "0 90 0 0 0 0 0 0 0",
      "0 90 0 0 0 0 0 5 0",
      "0 90 0 0 0 0 0 10 0",
  };
  std::string text;
  for (const std::string& line : lines) text += line + eol;
  return text;
}

// No byte below 0x20 or 0x7f, and no run of more than 12 digits (a number printed in full).
void ExpectPrintableAndShort(const std::string& message) {
  for (char c : message) {
    auto u = static_cast<unsigned char>(c);
    EXPECT_TRUE(u >= 0x20 && u != 0x7f) << "raw control byte " << int{u} << " in: " << message;
  }
  int digits = 0;
  for (char c : message) {
    digits = std::isdigit(static_cast<unsigned char>(c)) ? digits + 1 : 0;
    EXPECT_LE(digits, 12) << message;
  }
  EXPECT_LT(message.size(), 400u) << message;
}

TEST(HostileBvhTest, LfCrlfAndCrOnlyLineEndingsReadAlike) {
  Result<BvhFile> lf = ParseBvh(TinyBvh("\n"), "lf.bvh");
  ASSERT_TRUE(lf.ok()) << lf.error().ToString();
  for (const char* eol : {"\r\n", "\r", "\n\r"}) {
    Result<BvhFile> other = ParseBvh(TinyBvh(eol), "other.bvh");
    ASSERT_TRUE(other.ok()) << other.error().ToString();
    EXPECT_EQ(other->frames(), 3);
    EXPECT_EQ(other->values, lf->values);
    EXPECT_TRUE(other->notes.empty()) << other->notes.front();
    EXPECT_EQ(other->declared_frames_line,
              lf->declared_frames_line * (eol[1] == '\r' ? 2 : 1) - (eol[1] == '\r' ? 1 : 0));
  }
}

TEST(HostileBvhTest, CrOnlyErrorsNameTheRightLine) {
  std::string text = TinyBvh("\r");
  text.replace(text.find("0 90 0 0 0 0 0 5 0"), 1, "x");
  Result<BvhFile> bvh = ParseBvh(text, "cr.bvh");
  ASSERT_FALSE(bvh.ok());
  EXPECT_EQ(bvh.error().location, "line 20, column 1") << bvh.error().ToString();
}

TEST(HostileBvhTest, CrOnlyFileImports) {
  const std::filesystem::path path = TempDir() / "cr.bvh";
  WriteFile(path, TinyBvh("\r"));
  Result<HeadTrack> track = ImportHeadTrack(path.string(), {});
  ASSERT_TRUE(track.ok()) << track.error().ToString();
  EXPECT_EQ(track->size(), 3);
  EXPECT_DOUBLE_EQ(track->fps, 25.0);
}

TEST(HostileBvhTest, FrameTimesOutsideThePlausibleRangeAreRefused) {
  for (const char* bad : {"1e300", "1e-300", "20", "0.00001", "inf"}) {
    Result<BvhFile> bvh = ParseBvh(TinyBvh("\n", bad), "t.bvh");
    ASSERT_FALSE(bvh.ok()) << bad;
    EXPECT_EQ(bvh.error().location.rfind("line 18, column ", 0), 0u) << bvh.error().ToString();
    ExpectPrintableAndShort(bvh.error().message);
    if (std::string(bad) != "inf") {
      EXPECT_NE(bvh.error().message.find("plausible"), std::string::npos) << bvh.error().ToString();
    }
  }
  // The limits themselves are plausible; 0 stays "unknown" (a note, the rate must be given).
  for (const char* edge : {"10", "0.0001"}) {
    Result<BvhFile> bvh = ParseBvh(TinyBvh("\n", edge), "t.bvh");
    EXPECT_TRUE(bvh.ok()) << edge << ": " << bvh.error().ToString();
  }
  Result<BvhFile> zero = ParseBvh(TinyBvh("\n", "0"), "t.bvh");
  ASSERT_TRUE(zero.ok());
  EXPECT_FALSE(zero->notes.empty());
}

TEST(HostileBvhTest, ControlCharactersInTokensAreEscaped) {
  std::string text = TinyBvh("\n");
  text.replace(text.find("Zrotation Xrotation Yrotation\n\t\tEnd"), 9, "Zrot\x01\x1b[2J");
  Result<BvhFile> bvh = ParseBvh(text, "c.bvh");
  ASSERT_FALSE(bvh.ok());
  EXPECT_NE(bvh.error().message.find("\\x01\\x1b[2J"), std::string::npos) << bvh.error().ToString();
  ExpectPrintableAndShort(bvh.error().ToString());
}

TEST(ImportOptionsTest, ValidateRefusesImplausibleRatesAndRanges) {
  struct Case {
    const char* name;
    std::function<void(ImportOptions&)> edit;
    const char* location;
    const char* message;
  };
  const std::vector<Case> cases = {
      {"fps 0", [](ImportOptions& o) { o.fps = 0.0; }, "option fps", "positive"},
      {"fps negative", [](ImportOptions& o) { o.fps = -30.0; }, "option fps", "positive"},
      {"fps tiny", [](ImportOptions& o) { o.fps = 1e-300; }, "option fps", "plausible"},
      {"fps huge", [](ImportOptions& o) { o.fps = 20000.0; }, "option fps", "10000 fps"},
      {"fps nan", [](ImportOptions& o) { o.fps = std::nan(""); }, "option fps", "finite"},
      {"frame time huge", [](ImportOptions& o) { o.frame_time_s = 1e300; }, "option frame_time",
       "plausible"},
      {"frame time negative", [](ImportOptions& o) { o.frame_time_s = -0.04; }, "option frame_time",
       "positive"},
      {"rate and time disagree",
       [](ImportOptions& o) {
         o.fps = 30.0;
         o.frame_time_s = 0.04;
       },
       "option fps", "disagree"},
      {"confidence above 1", [](ImportOptions& o) { o.min_confidence = 2.0; },
       "option min_confidence", "[0, 1]"},
      {"negative angle column", [](ImportOptions& o) { o.angle_columns_begin = -3; },
       "option angle_columns", "column 0 or later"},
  };
  EXPECT_TRUE(ValidateImportOptions({}).ok());
  ImportOptions both;
  both.fps = 25.0;
  both.frame_time_s = 0.04;
  EXPECT_TRUE(ValidateImportOptions(both).ok());
  EXPECT_EQ(RequestedFrameRate(both), 25.0);
  for (const Case& c : cases) {
    ImportOptions options;
    c.edit(options);
    Status s = ValidateImportOptions(options, "take.bvh");
    ASSERT_FALSE(s.ok()) << c.name;
    EXPECT_EQ(s.error().code, ErrorCode::kInvalidArgument) << c.name;
    EXPECT_EQ(s.error().file, "take.bvh") << c.name;
    EXPECT_EQ(s.error().location, c.location) << c.name << ": " << s.error().ToString();
    EXPECT_NE(s.error().message.find(c.message), std::string::npos)
        << c.name << ": " << s.error().ToString();
    ExpectPrintableAndShort(s.error().message);
  }
}

TEST(ImportOptionsTest, EveryImporterRefusesAnImplausibleRateBeforeReading) {
  // The file does not exist: the option is refused first, naming the path.
  ImportOptions options;
  options.fps = 1e-300;
  const std::string path = (TempDir() / "none").string();
  for (auto import : {ImportBvh, ImportC3d, ImportSmplxNpz, Import3dmmMat, ImportArkitCsv,
                      ImportOpenFaceCsv, ImportHeadTrackCsv, ImportMotionJson, ImportGltf}) {
    Result<HeadTrack> t = import(path, options);
    ASSERT_FALSE(t.ok());
    EXPECT_EQ(t.error().location, "option fps") << t.error().ToString();
    EXPECT_EQ(t.error().file, path) << t.error().ToString();
  }
}

TEST(FrameRateTest, ProblemsAreStatedReadably) {
  EXPECT_EQ(FrameRateProblem(30.0), "");
  EXPECT_EQ(FrameRateProblem(kMinFrameRate), "");
  EXPECT_EQ(FrameRateProblem(kMaxFrameRate), "");
  EXPECT_EQ(FrameTimeProblem(1.0 / kMaxFrameRate), "");
  EXPECT_EQ(FrameTimeProblem(1.0 / kMinFrameRate), "");
  EXPECT_EQ(FrameRateProblem(1e300),
            "1e+300 fps is outside the plausible frame rates 0.1 to 10000 fps");
  EXPECT_EQ(FrameTimeProblem(1e-300),
            "1e-300 s is outside the plausible frame times 0.0001 to 10 s (0.1 to 10000 fps)");
  EXPECT_NE(FrameRateProblem(0.0).find("positive"), std::string::npos);
}

Json ValidMotionJson() {
  HeadTrack t;
  t.fps = 25.0;
  for (int i = 0; i < 4; ++i) t.rotations.push_back(FromYawPitchRoll({0.1 * i, 0.0, 0.0}));
  Result<std::string> text = FormatMotionJson(t);
  EXPECT_TRUE(text.ok());
  return Json::parse(*text);
}

TEST(HostileMotionJsonTest, ImplausibleFpsIsRefused) {
  for (double fps : {1e-300, 1e300, 0.01, 50000.0}) {
    Json doc = ValidMotionJson();
    doc["fps"] = fps;
    doc.erase("duration_s");
    Result<HeadTrack> t = ParseMotionJson(doc.dump(), "m.json");
    ASSERT_FALSE(t.ok()) << fps;
    EXPECT_EQ(t.error().location, "field fps") << t.error().ToString();
    EXPECT_NE(t.error().message.find("plausible"), std::string::npos) << t.error().ToString();
    ExpectPrintableAndShort(t.error().message);
  }
}

TEST(HostileMotionJsonTest, RepeatedKeysAreRefused) {
  const std::string text = ValidMotionJson().dump(1);
  // A second "fps" after the first: nlohmann alone would keep the last silently.
  std::string twice = text;
  twice.insert(twice.rfind('}'), ", \"fps\": 50");
  Result<HeadTrack> t = ParseMotionJson(twice, "m.json");
  ASSERT_FALSE(t.ok());
  EXPECT_NE(t.error().message.find("'fps' appears twice"), std::string::npos)
      << t.error().ToString();
  EXPECT_EQ(t.error().file, "m.json");
  // Located at the second key.
  const size_t second = twice.rfind("\"fps\"");
  const auto line = 1 + std::count(twice.begin(), twice.begin() + static_cast<long>(second), '\n');
  EXPECT_EQ(t.error().location.rfind("line " + std::to_string(line) + ", column ", 0), 0u)
      << t.error().ToString();
  // The same file through the importer table.
  const std::filesystem::path path = TempDir() / "twice.json";
  WriteFile(path, twice);
  EXPECT_FALSE(ImportHeadTrack(path.string(), {}).ok());
}

TEST(HostileMotionJsonTest, QuotedFileTextIsShortAndPrintable) {
  Json doc = ValidMotionJson();
  doc["format"] = std::string("\x1b[31mred\x07", 9) + std::string(5000, 'A');
  Result<HeadTrack> t = ParseMotionJson(doc.dump(), "m.json");
  ASSERT_FALSE(t.ok());
  EXPECT_NE(t.error().message.find("\\x1b[31mred\\x07"), std::string::npos) << t.error().ToString();
  ExpectPrintableAndShort(t.error().message);
  doc = ValidMotionJson();
  doc.erase("quaternions_wxyz");
  doc["euler_deg"] = Json::array();
  for (int i = 0; i < 4; ++i) doc["euler_deg"].push_back({0, 0, 0});
  doc["rotation_order"] = std::string("\x01\x02", 2) + std::string(300, 'Z');
  t = ParseMotionJson(doc.dump(), "m.json");
  ASSERT_FALSE(t.ok());
  EXPECT_EQ(t.error().location, "field rotation_order") << t.error().ToString();
  ExpectPrintableAndShort(t.error().message);
}

Json ValidGltf() {
  HeadTrack t;
  t.fps = 25.0;
  for (int i = 0; i < 5; ++i) t.rotations.push_back(FromYawPitchRoll({0.1 * i, 0.05 * i, 0.0}));
  Result<std::string> text = FormatGltf(t, {}, false);
  EXPECT_TRUE(text.ok());
  return Json::parse(*text);
}

int NodeNamed(const Json& doc, const std::string& name) {
  for (size_t i = 0; i < doc["nodes"].size(); ++i) {
    if (doc["nodes"][i].value("name", "") == name) return static_cast<int>(i);
  }
  return -1;
}

TEST(HostileGltfTest, FieldDefectsNameTheFieldAndValue) {
  const Json valid = ValidGltf();
  ASSERT_TRUE(ParseGltfHeadTrack(valid.dump(), "g.gltf").ok());
  const int head = NodeNamed(valid, "head"), neck = NodeNamed(valid, "neck");
  ASSERT_GE(head, 0);
  ASSERT_GE(neck, 0);
  struct Case {
    const char* name;
    std::function<void(Json&)> edit;
    std::string location;
    const char* message;
  };
  const std::vector<Case> cases = {
      {"negative accessor offset", [](Json& d) { d["accessors"][1]["byteOffset"] = -100; },
       "accessors[1].byteOffset", "is -100: must be an integer >= 0"},
      {"fractional count", [](Json& d) { d["accessors"][0]["count"] = 2.5; }, "accessors[0].count",
       "is 2.5"},
      {"negative view length", [](Json& d) { d["bufferViews"][0]["byteLength"] = -4; },
       "bufferViews[0].byteLength", "is -4"},
      {"text view offset", [](Json& d) { d["bufferViews"][1]["byteOffset"] = "8"; },
       "bufferViews[1].byteOffset", "is \"8\""},
      {"negative buffer index", [](Json& d) { d["bufferViews"][0]["buffer"] = -1; },
       "bufferViews[0].buffer", "is -1"},
      {"false buffer length",
       [](Json& d) {
         d["buffers"][0]["byteLength"] = d["buffers"][0]["byteLength"].get<int>() + 100;
       },
       "buffers[0].byteLength", "but the data URI holds"},
      {"negative child", [head](Json& d) { d["nodes"][head]["children"] = {-2}; },
       "nodes[" + std::to_string(head) + "].children[0]", "is -2"},
      {"child out of range", [head](Json& d) { d["nodes"][head]["children"] = {99}; },
       "nodes[" + std::to_string(head) + "].children", "node 99 does not exist"},
      {"two parents",
       [head, neck](Json& d) {
         d["nodes"].push_back({{"name", "other"}, {"children", {head}}});
         (void)neck;
       },
       "nodes[" + std::to_string(valid["nodes"].size()) + "].children", "at most one parent"},
      {"cycle of two", [head, neck](Json& d) { d["nodes"][head]["children"] = {neck}; },
       "nodes[" + std::to_string(std::min(head, neck)) + "]", "cycle"},
      {"own child",
       [head, neck](Json& d) {
         d["nodes"][neck]["children"] = {head, neck};
       },
       "nodes[" + std::to_string(neck) + "]", "own ancestor"},
  };
  for (const Case& c : cases) {
    Json doc = valid;
    c.edit(doc);
    Result<HeadTrack> t = ParseGltfHeadTrack(doc.dump(), "g.gltf");
    ASSERT_FALSE(t.ok()) << c.name;
    EXPECT_EQ(t.error().file, "g.gltf") << c.name;
    EXPECT_EQ(t.error().location, c.location) << c.name << ": " << t.error().ToString();
    EXPECT_NE(t.error().message.find(c.message), std::string::npos)
        << c.name << ": " << t.error().ToString();
    ExpectPrintableAndShort(t.error().message);
    // The inspector meets the same defect.
    EXPECT_FALSE(SummarizeGltf(doc.dump(), "g.gltf").ok()) << c.name;
  }
}

TEST(HostileGltfTest, QuotedFileTextIsShortAndPrintable) {
  Json doc = ValidGltf();
  doc["animations"][0]["samplers"][0]["interpolation"] =
      std::string("\x1b]0;title\x07", 10) + std::string(1000, 'x');
  Result<HeadTrack> t = ParseGltfHeadTrack(doc.dump(), "g.gltf");
  ASSERT_FALSE(t.ok());
  EXPECT_NE(t.error().message.find("\\x1b]0;title\\x07"), std::string::npos)
      << t.error().ToString();
  ExpectPrintableAndShort(t.error().message);
  doc = ValidGltf();
  doc["nodes"][0]["name"] = std::string("\x1b[2J", 4) + std::string(500, 'n');
  GltfReadOptions options;
  options.node = "missing";
  t = ParseGltfHeadTrack(doc.dump(), "g.gltf", options);
  ASSERT_FALSE(t.ok());
  ExpectPrintableAndShort(t.error().message);
}

TEST(HostileCsvTest, ImplausibleRatesAndControlCharactersInCells) {
  // Rows 1 ms apart in time_s give 1000 fps (plausible); 10 us apart give 100000 fps.
  HeadTrack t;
  t.fps = 25.0;
  for (int i = 0; i < 3; ++i) t.rotations.push_back(FromYawPitchRoll({0.1 * i, 0.0, 0.0}));
  Result<std::string> csv = FormatHeadTrackCsv(t);
  ASSERT_TRUE(csv.ok());
  std::string fast = *csv;
  for (const char* from : {"0.04,", "0.08,"}) {
    size_t at = fast.find(std::string("\n") + from);
    ASSERT_NE(at, std::string::npos) << fast;
    fast.replace(at + 1, std::strlen(from), std::string(from) == "0.04," ? "0.00001," : "0.00002,");
  }
  Result<HeadTrack> r = ParseHeadTrackCsv(fast, "t.csv");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("plausible"), std::string::npos) << r.error().ToString();
  std::string control = *csv;
  control.replace(control.find("\n0.04,") + 1, 4, std::string("\x1b[1m", 4));
  r = ParseHeadTrackCsv(control, "t.csv");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("\\x1b[1m"), std::string::npos) << r.error().ToString();
  ExpectPrintableAndShort(r.error().message);
}

}  // namespace
}  // namespace headmotion::motion
