// Head motion through the C API: the pose arrays, motion from the caller's arrays, writing
// every export format, importing captured motion.
#include <cstdlib>
#include <cstring>

#include "c_api.h"
#include "headmotion/motion/rotation.h"

namespace headmotion::capi {
namespace {

const hm_export_options kExportDefaults = {
    .struct_size = sizeof(hm_export_options),
    .translation = 1,
    .joint_name = nullptr,
    .parent_name = nullptr,
    .animation_name = nullptr,
    .rotation_order = HM_ROTATION_YXZ,
    .head_length_m = motion::ExportOptions{}.head_length_m,
    .bvh_metres_per_unit = motion::ExportOptions{}.bvh_metres_per_unit,
    .bvh_decimals = motion::ExportOptions{}.bvh_decimals,
    .gltf_mesh = 1,
};

const hm_import_options kImportDefaults = {
    .struct_size = sizeof(hm_import_options),
    .format = nullptr,
    .reference = nullptr,
    .head = nullptr,
    .markers = nullptr,
    .marker_count = 0,
    .frame_time_s = 0.0,
    .fps = 0.0,
    .take = nullptr,
};

const char* RotationOrderName(hm_rotation_order order) {
  switch (order) {
    case HM_ROTATION_YXZ:
      return "YXZ";
    case HM_ROTATION_XYZ:
      return "XYZ";
    case HM_ROTATION_XZY:
      return "XZY";
    case HM_ROTATION_YZX:
      return "YZX";
    case HM_ROTATION_ZXY:
      return "ZXY";
    case HM_ROTATION_ZYX:
      return "ZYX";
  }
  return nullptr;
}

hm_status ToExportOptions(const hm_export_options* user, motion::ExportOptions& out) {
  hm_export_options o;
  if (hm_status s =
          ReadParams(user, kExportDefaults, sizeof(hm_export_options), "hm_export_options", o);
      s != HM_OK) {
    return s;
  }
  const char* order = RotationOrderName(o.rotation_order);
  if (order == nullptr) {
    return Invalid("hm_export_options.rotation_order is " +
                   std::to_string(static_cast<int>(o.rotation_order)) +
                   ", not an hm_rotation_order");
  }
  bindings::ExportSettings settings;
  const motion::ExportOptions defaults;
  settings.options.translation = o.translation != 0;
  settings.options.joint_name = OrDefault(o.joint_name, defaults.joint_name);
  settings.options.parent_name = OrDefault(o.parent_name, defaults.parent_name);
  settings.options.animation_name = OrDefault(o.animation_name, defaults.animation_name);
  settings.options.head_length_m = o.head_length_m;
  settings.options.bvh_metres_per_unit = o.bvh_metres_per_unit;
  settings.options.bvh_decimals = o.bvh_decimals;
  settings.options.gltf_mesh = o.gltf_mesh != 0;
  settings.rotation_order = order;
  Result<motion::ExportOptions> options = bindings::MakeExportOptions(settings);
  if (!options) return SetError(options.error());
  out = *options;
  return HM_OK;
}

hm_status ToOutputFormat(hm_format format, const std::string& path, motion::OutputFormat& out) {
  const char* name = nullptr;
  switch (format) {
    case HM_FORMAT_AUTO:
      name = "";
      break;
    case HM_FORMAT_CSV:
      name = "csv";
      break;
    case HM_FORMAT_BVH:
      name = "bvh";
      break;
    case HM_FORMAT_JSON:
      name = "json";
      break;
    case HM_FORMAT_GLTF:
      name = "gltf";
      break;
    case HM_FORMAT_GLB:
      name = "glb";
      break;
  }
  if (name == nullptr) {
    return Invalid("format " + std::to_string(static_cast<int>(format)) + " is not an hm_format");
  }
  Result<motion::OutputFormat> f = bindings::OutputFormatFor(path, name);
  if (!f) return SetError(f.error());
  out = *f;
  return HM_OK;
}

}  // namespace
}  // namespace headmotion::capi

using namespace headmotion;
using namespace headmotion::capi;

extern "C" {

size_t hm_motion_frame_count(const hm_motion* m) {
  return m != nullptr ? m->motion.arrays.times_s.size() : 0;
}
double hm_motion_fps(const hm_motion* m) { return m != nullptr ? m->motion.track.fps : 0.0; }
double hm_motion_start_time_s(const hm_motion* m) {
  return m != nullptr ? m->motion.track.start_time_s : 0.0;
}
const double* hm_motion_times(const hm_motion* m) {
  return m != nullptr ? DataOrNull(m->motion.arrays.times_s) : nullptr;
}
const double* hm_motion_quaternions(const hm_motion* m) {
  return m != nullptr ? DataOrNull(m->motion.arrays.quaternions_wxyz) : nullptr;
}
const double* hm_motion_euler_deg(const hm_motion* m) {
  return m != nullptr ? DataOrNull(m->motion.arrays.euler_deg) : nullptr;
}
const double* hm_motion_translation_m(const hm_motion* m) {
  return m != nullptr ? DataOrNull(m->motion.arrays.translation_m) : nullptr;
}
const uint8_t* hm_motion_valid(const hm_motion* m) {
  if (m == nullptr || m->motion.arrays.valid.empty()) return nullptr;
  return m->motion.arrays.valid.data();
}
size_t hm_motion_warning_count(const hm_motion* m) {
  return m != nullptr ? m->motion.warnings.size() : 0;
}
const char* hm_motion_warning(const hm_motion* m, size_t index) {
  if (m == nullptr || index >= m->motion.warnings.size()) return nullptr;
  return m->motion.warnings[index].c_str();
}

hm_status hm_motion_explanation_json(const hm_motion* m, char** json) {
  return Guard([&] {
    if (m == nullptr) return Invalid("hm_motion_explanation_json: motion is NULL");
    if (json == nullptr) return Invalid("hm_motion_explanation_json: json is NULL");
    if (!m->synthesized) {
      return Invalid("the motion was not synthesised: it has no explanation");
    }
    return CopyOut(m->motion.explanation_json, json);
  });
}

hm_status hm_motion_create(size_t frames, double fps, double start_time_s,
                           const double* quaternions_wxyz, const double* translation_m,
                           const uint8_t* valid, hm_motion** out) {
  return Guard([&] {
    if (out == nullptr) return Invalid("hm_motion_create: out is NULL");
    if (quaternions_wxyz == nullptr) return Invalid("hm_motion_create: quaternions_wxyz is NULL");
    Result<motion::HeadTrack> track = bindings::TrackFromArrays(
        frames, fps, start_time_s, quaternions_wxyz, translation_m, valid);
    if (!track) return SetError(track.error());
    *out = new hm_motion{bindings::MakeMotion(std::move(*track)), false};
    return HM_OK;
  });
}

void hm_motion_free(hm_motion* m) { delete m; }

hm_status hm_export_options_init(hm_export_options* options, size_t struct_size) {
  return Guard([&] {
    return InitParams(options, struct_size, kExportDefaults, sizeof(hm_export_options),
                      "hm_export_options");
  });
}

hm_status hm_motion_write(const hm_motion* m, const char* path, hm_format format,
                          const hm_export_options* options) {
  return Guard([&] {
    if (m == nullptr) return Invalid("hm_motion_write: motion is NULL");
    if (path == nullptr) return Invalid("hm_motion_write: path is NULL");
    motion::ExportOptions o;
    motion::OutputFormat f{};
    if (hm_status s = ToOutputFormat(format, path, f); s != HM_OK) return s;
    if (hm_status s = ToExportOptions(options, o); s != HM_OK) return s;
    if (std::string(path) == "-") return Invalid("hm_motion_write: give a file, not '-'");
    if (Status written = motion::WriteHeadTrack(m->motion.track, path, f, o); !written) {
      return SetError(written.error());
    }
    return HM_OK;
  });
}

hm_status hm_motion_encode(const hm_motion* m, hm_format format, const hm_export_options* options,
                           unsigned char** data, size_t* size) {
  return Guard([&] {
    if (m == nullptr) return Invalid("hm_motion_encode: motion is NULL");
    if (data == nullptr || size == nullptr)
      return Invalid("hm_motion_encode: data or size is NULL");
    if (format == HM_FORMAT_AUTO) {
      return Invalid("hm_motion_encode: name the format (there is no file extension to go by)");
    }
    motion::ExportOptions o;
    motion::OutputFormat f{};
    if (hm_status s = ToOutputFormat(format, "", f); s != HM_OK) return s;
    if (hm_status s = ToExportOptions(options, o); s != HM_OK) return s;
    Result<std::string> bytes = motion::FormatHeadTrack(m->motion.track, f, o);
    if (!bytes) return SetError(bytes.error());
    auto* copy = static_cast<unsigned char*>(std::malloc(bytes->size() > 0 ? bytes->size() : 1));
    if (copy == nullptr) return SetError(HM_ERROR_OUT_OF_MEMORY, "out of memory");
    std::memcpy(copy, bytes->data(), bytes->size());
    *data = copy;
    *size = bytes->size();
    return HM_OK;
  });
}

hm_status hm_import_options_init(hm_import_options* options, size_t struct_size) {
  return Guard([&] {
    return InitParams(options, struct_size, kImportDefaults, sizeof(hm_import_options),
                      "hm_import_options");
  });
}

hm_status hm_import_motion(const char* path, const hm_import_options* options, hm_motion** out) {
  return Guard([&] {
    if (path == nullptr) return Invalid("hm_import_motion: path is NULL");
    if (out == nullptr) return Invalid("hm_import_motion: out is NULL");
    hm_import_options o;
    if (hm_status s =
            ReadParams(options, kImportDefaults, sizeof(hm_import_options), "hm_import_options", o);
        s != HM_OK) {
      return s;
    }
    motion::ImportOptions import;
    Result<motion::MotionFormat> format = motion::ParseMotionFormat(OrDefault(o.format, "auto"));
    if (!format) return SetError(format.error());
    import.format = *format;
    import.reference = OrDefault(o.reference, "");
    import.head = OrDefault(o.head, "");
    if (o.marker_count > 0 && o.markers == nullptr) {
      return Invalid("hm_import_options.markers is NULL but marker_count is not 0");
    }
    for (size_t i = 0; i < o.marker_count; ++i) {
      if (o.markers[i] == nullptr) return Invalid("hm_import_options.markers holds a NULL name");
      import.markers.emplace_back(o.markers[i]);
    }
    if (o.frame_time_s != 0.0) import.frame_time_s = o.frame_time_s;
    if (o.fps != 0.0) import.fps = o.fps;
    Result<bindings::Motion> imported = bindings::ImportMotion(path, import, OrDefault(o.take, ""));
    if (!imported) return SetError(imported.error());
    *out = new hm_motion{std::move(*imported), false};
    return HM_OK;
  });
}

}  // extern "C"
