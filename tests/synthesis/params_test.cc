// The synthesis parameter list: one declaration of every field's name, unit and range, used
// by Validate, the explanation file and setting by name.
#include "headmotion/synthesis/params.h"

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <set>
#include <tuple>
#include <type_traits>

#include "headmotion/synthesis/synthesize.h"

namespace headmotion::synthesis {
namespace {

TEST(SynthesisParams, EveryFieldIsListedOnceAndTheDefaultsAreValid) {
  SynthesisParams params;
  EXPECT_TRUE(params.Validate().ok());
  std::set<std::string> names;
  std::set<const void*> fields;
  VisitSynthesisParams(params, [&](const ParamInfo& info, auto& field) {
    EXPECT_TRUE(names.insert(std::string(info.name)).second) << info.name;
    fields.insert(&field);
    EXPECT_NE(info.name.find('.'), std::string_view::npos) << info.name;
  });
  EXPECT_EQ(fields.size(), names.size());
  // Every member of the four groups (their sizes in scalars, padding aside).
  EXPECT_EQ(names.size(), 35u);
}

TEST(SynthesisParams, TheExplanationRecordsEveryFieldWithItsValue) {
  Explanation ex;
  ex.params.path.repeat_penalty = 2.25;
  ex.params.match.phrases = 7;
  ex.params.output.seed = 12345678901234ULL;
  const nlohmann::json doc = nlohmann::json::parse(ExplanationToJson(ex));
  const nlohmann::json& stored = doc.at("parameters");
  size_t count = 0;
  VisitSynthesisParams(ex.params, [&](const ParamInfo& info, const auto& value) {
    const size_t dot = info.name.find('.');
    const nlohmann::json& v =
        stored.at(std::string(info.name.substr(0, dot))).at(std::string(info.name.substr(dot + 1)));
    using Field = std::remove_cvref_t<decltype(value)>;
    EXPECT_EQ(v.get<Field>(), value) << info.name;
    ++count;
  });
  for (const auto& group : stored.items()) count -= group.value().size();
  EXPECT_EQ(count, 0u);  // Nothing else is written.
}

TEST(SynthesisParams, AValueOutOfRangeIsRefusedNamingItsField) {
  const SynthesisParams defaults;
  VisitSynthesisParams(defaults, [&](const ParamInfo& info, const auto& value) {
    using Field = std::remove_cvref_t<decltype(value)>;
    if constexpr (!std::is_same_v<Field, bool> && !std::is_same_v<Field, uint64_t>) {
      std::vector<double> bad = {info.above_min ? info.min : info.min - 1.0};
      if (std::isfinite(info.max)) bad.push_back(info.max + 1.0);
      if constexpr (std::is_floating_point_v<Field>) bad.push_back(NAN);
      for (double v : bad) {
        SynthesisParams p = defaults;
        VisitSynthesisParams(p, [&](const ParamInfo& other, auto& field) {
          if constexpr (std::is_same_v<std::remove_reference_t<decltype(field)>, Field>) {
            if (other.name == info.name) field = static_cast<Field>(v);
          }
        });
        Status s = p.Validate();
        ASSERT_FALSE(s.ok()) << info.name << " = " << v;
        EXPECT_EQ(s.error().location, info.name);
        SynthesisParams q = defaults;
        if (info.tunable) {
          Status set = SetSynthesisParam(q, info.name, v);
          ASSERT_FALSE(set.ok()) << info.name << " = " << v;
          EXPECT_EQ(set.error().location, info.name);
        }
      }
    }
  });
}

TEST(SynthesisParams, SetByName) {
  SynthesisParams p;
  ASSERT_TRUE(SetSynthesisParam(p, "path.repeat_penalty", 2.5).ok());
  EXPECT_EQ(p.path.repeat_penalty, 2.5);
  ASSERT_TRUE(SetSynthesisParam(p, "match.phrases", 0).ok());
  EXPECT_EQ(p.match.phrases, 0);
  ASSERT_TRUE(SetSynthesisParam(p, "output.intensity", 0.5).ok());
  EXPECT_EQ(p.output.intensity, 0.5);

  const SynthesisParams before = p;
  for (auto [name, value, expected] :
       {std::tuple{"match.phrases", 2.5, "whole number"}, {"output.fps", 60.0, "per run"},
        {"output.seed", 3.0, "per run"}, {"nope", 1.0, "unknown"},
        {"path.repeat_passes", 101.0, "[0, 100]"}, {"join.idle_piece_s", 0.05, ">= 0.1"},
        {"path.position_scale_rad", 0.0, "> 0"}}) {
    Status s = SetSynthesisParam(p, name, value);
    ASSERT_FALSE(s.ok()) << name;
    EXPECT_EQ(s.error().location, name);
    EXPECT_NE(s.error().message.find(expected), std::string::npos) << s.error().ToString();
  }
  EXPECT_EQ(p.match.phrases, before.match.phrases);
  EXPECT_EQ(p.path.repeat_passes, before.path.repeat_passes);
  EXPECT_EQ(p.join.idle_piece_s, before.join.idle_piece_s);
}

TEST(SynthesisParams, TunableNamesLeaveOutWhatEachRunChooses) {
  const std::vector<std::string> names = TunableSynthesisParamNames();
  const std::set<std::string> set(names.begin(), names.end());
  EXPECT_EQ(set.size(), 31u);
  EXPECT_EQ(set.count("output.intensity"), 1u);
  EXPECT_EQ(set.count("match.f0_level_weight"), 1u);
  for (const char* per_run : {"output.fps", "output.seed", "output.still", "output.translation"}) {
    EXPECT_EQ(set.count(per_run), 0u) << per_run;
  }
}

}  // namespace
}  // namespace headmotion::synthesis
