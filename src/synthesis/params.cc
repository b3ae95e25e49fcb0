#include "headmotion/synthesis/params.h"

#include <cmath>
#include <optional>
#include <type_traits>

#include "headmotion/core/text.h"

namespace headmotion::synthesis {

namespace {

// The range of `info` in words: "lie in [1, 1000]", "be > 0", "be >= 0.1".
std::string RangeText(const ParamInfo& info) {
  if (info.max == ParamInfo::kUnbounded) {
    return (info.above_min ? "be > " : "be >= ") + FormatDouble(info.min);
  }
  return (info.above_min ? "lie in (" : "lie in [") + FormatDouble(info.min) + ", " +
         FormatDouble(info.max) + "]";
}

// Fails, naming the field, when `value` lies outside the field's range or is not finite.
Status CheckRange(const ParamInfo& info, double value) {
  const bool above = info.above_min ? value > info.min : value >= info.min;
  if (std::isfinite(value) && above && value <= info.max) return Status::Ok();
  return MakeError(ErrorCode::kInvalidArgument, "", std::string(info.name),
                   "must " + RangeText(info));
}

}  // namespace

Status SynthesisParams::Validate() const {
  Status status = Status::Ok();
  VisitSynthesisParams(*this, [&](const ParamInfo& info, const auto& value) {
    if (status) status = CheckRange(info, static_cast<double>(value));
  });
  return status;
}

std::vector<std::string> TunableSynthesisParamNames() {
  std::vector<std::string> names;
  const SynthesisParams defaults;
  VisitSynthesisParams(defaults, [&](const ParamInfo& info, const auto&) {
    if (info.tunable) names.emplace_back(info.name);
  });
  return names;
}

Status SetSynthesisParam(SynthesisParams& params, std::string_view name, double value) {
  SynthesisParams changed = params;
  std::optional<Status> status;
  VisitSynthesisParams(changed, [&](const ParamInfo& info, auto& field) {
    using Field = std::remove_reference_t<decltype(field)>;
    if (info.name != name) return;
    if (!info.tunable) {
      status = MakeError(ErrorCode::kInvalidArgument, "", std::string(name),
                         "is chosen per run, not tunable");
      return;
    }
    status = CheckRange(info, value);
    if (!*status) return;
    if constexpr (std::is_integral_v<Field> && !std::is_same_v<Field, bool>) {
      if (std::floor(value) != value) {
        status = MakeError(ErrorCode::kInvalidArgument, "", std::string(name),
                           "must be a whole number");
        return;
      }
    }
    if constexpr (std::is_same_v<Field, bool>) {
      field = value != 0.0;
    } else {
      field = static_cast<Field>(value);
    }
  });
  if (!status) {
    return MakeError(ErrorCode::kInvalidArgument, "", std::string(name),
                     "unknown synthesis parameter");
  }
  HM_RETURN_IF_ERROR(*status);
  HM_RETURN_IF_ERROR(changed.Validate());
  params = changed;
  return Status::Ok();
}

}  // namespace headmotion::synthesis
