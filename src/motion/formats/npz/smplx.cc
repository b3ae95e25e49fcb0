// SMPL-X .npz importer.
//
// Frames: the SMPL-X body frame is +Y up, the body faces +Z and +X points to the body's left,
// and every joint's rest frame is aligned with it. That is the canonical head frame, so the
// chained rotations are used as they are (no axis change).

#include "headmotion/motion/formats/npz/smplx.h"

#include <cmath>
#include <string>
#include <vector>

#include "headmotion/core/text.h"
#include "headmotion/motion/import.h"
#include "motion/quote.h"

namespace headmotion::motion {
namespace {

constexpr int kHeadJoint = 15;
const char* const kChainNames[] = {"pelvis", "spine1", "spine2", "spine3", "neck", "head"};
constexpr int kChainSize = 6;

struct ChainChoice {
  int first = 0;  // First chain position multiplied in.
  int last = 5;   // Chain position of the head joint (inclusive).
  std::string reference;
  std::string head;
};

int ChainPosition(const std::string& name) {
  std::string lower = ToLower(name);
  for (int i = 0; i < kChainSize; ++i) {
    if (lower == kChainNames[i]) return i;
  }
  return -1;
}

Result<ChainChoice> ChooseChain(const ImportOptions& options, const std::string& file) {
  ChainChoice c;
  c.head = options.head.empty() ? "head" : ToLower(options.head);
  c.last = ChainPosition(c.head);
  if (c.last != 4 && c.last != 5) {
    return MakeError(ErrorCode::kInvalidArgument, file, "option head",
                     "SMPL-X head joint must be 'head' or 'neck', not '" + options.head + "'");
  }
  c.reference = options.reference.empty() ? "spine3" : ToLower(options.reference);
  if (c.reference == "world") {
    c.first = 0;
    return c;
  }
  int ref = ChainPosition(c.reference);
  if (ref < 0 || ref >= c.last) {
    return MakeError(ErrorCode::kInvalidArgument, file, "option reference",
                     "SMPL-X reference must be world, pelvis, spine1, spine2, spine3" +
                         std::string(c.last == 5 ? " or neck" : "") + " (an ancestor of " + c.head +
                         "), not '" + options.reference + "'");
  }
  c.first = ref + 1;
  return c;
}

struct PosesInfo {
  int64_t frames = 0;
  int64_t joints = 0;
};

Result<PosesInfo> CheckPoses(const NpyArray& poses, const NpySource& src) {
  if (poses.dtype.kind != 'f') {
    return MakeError(
        ErrorCode::kFormat, src.file, "entry " + src.entry,
        "poses must be floating point (axis-angle radians), found dtype " + poses.dtype.Descr());
  }
  if (poses.shape.size() != 2 || poses.shape[1] % 3 != 0) {
    return MakeError(ErrorCode::kFormat, src.file, "entry " + src.entry,
                     "poses must have shape (frames, 3 * joints), found " + poses.ShapeString());
  }
  PosesInfo info{poses.shape[0], poses.shape[1] / 3};
  if (info.joints <= kHeadJoint) {
    return MakeError(ErrorCode::kFormat, src.file, "entry " + src.entry,
                     "poses has " + std::to_string(info.joints) +
                         " joints; the head is joint 15, so at least 16 are needed (shape " +
                         poses.ShapeString() + ")");
  }
  if (info.frames == 0) {
    return MakeError(ErrorCode::kData, src.file, "entry " + src.entry, "poses has no frames");
  }
  return info;
}

// Frame rate from the archive: BEAT2 writes `mocap_frame_rate`, AMASS `mocap_framerate`.
Result<double> ArchiveFps(const NpzArchive& archive) {
  for (const char* key : {"mocap_frame_rate", "mocap_framerate"}) {
    if (!archive.Has(key)) continue;
    Result<NpyArray> array = archive.Read(key);
    if (!array) return array.error();
    NpySource src{archive.source_name(), std::string(key) + ".npy"};
    Result<std::vector<double>> values = NpyToDoubles(*array, src);
    if (!values) return values.error();
    if (values->size() != 1) {
      return MakeError(
          ErrorCode::kData, src.file, "entry " + src.entry,
          "frame rate must be one positive number, found shape " + array->ShapeString());
    }
    HM_RETURN_IF_ERROR(
        CheckFrameRate(values->front(), ErrorCode::kData, src.file, "entry " + src.entry));
    return values->front();
  }
  return MakeError(ErrorCode::kNotFound, archive.source_name(), "entry mocap_frame_rate.npy",
                   "the archive states no frame rate; give fps");
}

Eigen::Quaterniond AxisAngle(double x, double y, double z) {
  Eigen::Vector3d v(x, y, z);
  double angle = v.norm();
  if (angle < 1e-12) return Eigen::Quaterniond::Identity();
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, v / angle));
}

}  // namespace

const std::vector<std::string>& SmplxJointNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n = {"pelvis",        "left_hip",       "right_hip",    "spine1",
                                  "left_knee",     "right_knee",     "spine2",       "left_ankle",
                                  "right_ankle",   "spine3",         "left_foot",    "right_foot",
                                  "neck",          "left_collar",    "right_collar", "head",
                                  "left_shoulder", "right_shoulder", "left_elbow",   "right_elbow",
                                  "left_wrist",    "right_wrist",    "jaw",          "left_eye",
                                  "right_eye"};
    for (const char* side : {"left", "right"}) {
      for (const char* finger : {"index", "middle", "pinky", "ring", "thumb"}) {
        for (int k = 1; k <= 3; ++k) {
          n.push_back(std::string(side) + "_" + finger + std::to_string(k));
        }
      }
    }
    return n;
  }();
  return names;
}

const std::vector<int>& SmplxHeadChain() {
  static const std::vector<int> chain = {0, 3, 6, 9, 12, 15};
  return chain;
}

namespace {

// ImportSmplxNpz on options already validated.
Result<HeadTrack> ImportChecked(const NpzArchive& archive, const ImportOptions& options) {
  const std::string& file = archive.source_name();
  Result<ChainChoice> chain = ChooseChain(options, file);
  if (!chain) return chain.error();
  if (!archive.Has("poses")) {
    return MakeError(ErrorCode::kNotFound, file, "entry poses.npy",
                     "the archive has no 'poses' array (not an SMPL-X take?)");
  }
  Result<NpyArray> poses = archive.Read("poses");
  if (!poses) return poses.error();
  NpySource poses_src{file, "poses.npy"};
  Result<PosesInfo> info = CheckPoses(*poses, poses_src);
  if (!info) return info.error();

  HeadTrack track;
  track.info.source_file = file;
  track.info.format = "smplx-npz";
  track.info.reference = chain->reference;
  track.info.head = chain->head;
  if (options.fps) {
    track.fps = *options.fps;
  } else {
    Result<double> fps = ArchiveFps(archive);
    if (!fps) return fps.error();
    track.fps = *fps;
  }

  Result<std::vector<double>> values = NpyToDoubles(*poses, poses_src);
  if (!values) return values.error();
  const auto n = static_cast<size_t>(info->frames);
  const auto stride = static_cast<size_t>(info->joints * 3);
  const std::vector<int>& joints = SmplxHeadChain();
  track.rotations.resize(n);
  int64_t bad_frames = 0;
  for (size_t f = 0; f < n; ++f) {
    Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
    bool finite = true;
    for (int pos = chain->first; pos <= chain->last; ++pos) {
      const double* aa = values->data() + f * stride + static_cast<size_t>(joints[pos]) * 3;
      if (!std::isfinite(aa[0]) || !std::isfinite(aa[1]) || !std::isfinite(aa[2])) {
        finite = false;
        break;
      }
      q = q * AxisAngle(aa[0], aa[1], aa[2]);
    }
    if (!finite) {
      if (track.valid.empty()) track.valid.assign(n, 1);
      track.valid[f] = 0;
      q = Eigen::Quaterniond::Identity();
      ++bad_frames;
    }
    track.rotations[f] = q.normalized();
  }
  if (bad_frames > 0) {
    track.info.notes.push_back(std::to_string(bad_frames) +
                               " frames with non-finite joint rotations marked as gaps");
  }

  // The file has no head position; only the pelvis translation, which is meaningful as a
  // track translation only in the world frame.
  if (chain->reference == "world" && archive.Has("trans")) {
    Result<NpyArray> trans = archive.Read("trans");
    if (!trans) return trans.error();
    NpySource trans_src{file, "trans.npy"};
    if (trans->dtype.kind != 'f' || trans->shape.size() != 2 || trans->shape[0] != info->frames ||
        trans->shape[1] != 3) {
      return MakeError(ErrorCode::kFormat, file, "entry trans.npy",
                       "trans must be floating point of shape (" + std::to_string(info->frames) +
                           ", 3), found " + trans->dtype.Descr() + " " + trans->ShapeString());
    }
    Result<std::vector<double>> t = NpyToDoubles(*trans, trans_src);
    if (!t) return t.error();
    track.translations_m.resize(n);
    for (size_t f = 0; f < n; ++f) {
      track.translations_m[f] = Eigen::Vector3d((*t)[3 * f], (*t)[3 * f + 1], (*t)[3 * f + 2]);
      if (!track.translations_m[f].allFinite()) {
        if (track.valid.empty()) track.valid.assign(n, 1);
        track.valid[f] = 0;
        track.translations_m[f].setZero();
      }
    }
    track.info.notes.push_back("translation is the pelvis translation (trans), not the head's");
  } else if (chain->reference == "world") {
    track.info.notes.push_back("no 'trans' array: the track has no translation");
  }
  if (info->joints != 55) {
    track.info.notes.push_back("poses has " + std::to_string(info->joints) +
                               " joints (SMPL-X has 55); joints 0-15 read as the SMPL-X chain");
  }
  return track;
}

// InspectSmplxNpz on options already validated.
Result<InspectReport> InspectChecked(const NpzArchive& archive, const ImportOptions& options) {
  const std::string& file = archive.source_name();
  InspectReport report;
  report.format = "smplx-npz";
  if (!archive.Has("poses")) {
    return MakeError(ErrorCode::kNotFound, file, "entry poses.npy",
                     "the archive has no 'poses' array (not an SMPL-X take?)");
  }
  Result<NpyArray> poses = archive.Read("poses");
  if (!poses) return poses.error();
  Result<PosesInfo> info = CheckPoses(*poses, NpySource{file, "poses.npy"});
  if (!info) return info.error();
  report.frames = info->frames;
  if (options.fps) {
    report.fps = *options.fps;
    report.notes.push_back("frame rate from the fps option");
  } else {
    Result<double> fps = ArchiveFps(archive);
    if (fps) {
      report.fps = *fps;
    } else {
      report.notes.push_back(fps.error().message);
    }
  }
  const std::vector<std::string>& names = SmplxJointNames();
  for (int64_t j = 0; j < info->joints; ++j) {
    report.items.push_back(j < static_cast<int64_t>(names.size()) ? names[static_cast<size_t>(j)]
                                                                  : "joint" + std::to_string(j));
  }
  report.head_items = {"neck", "head"};
  std::string entries = "arrays:";
  for (const std::string& entry : archive.entries()) {
    Result<NpyArray> a = archive.Read(entry);
    entries += " " + entry;
    if (a) {
      entries += " " + a->dtype.Descr() + a->ShapeString();
      if ((a->dtype.kind == 'U' || a->dtype.kind == 'S') && a->element_count() == 1) {
        Result<std::string> text = NpyToString(*a, NpySource{file, entry});
        if (text) entries += "=" + internal::QuoteToken(*text);
      }
    } else {
      entries += " (unreadable: " + a.error().message + ")";
    }
  }
  report.notes.push_back(entries);
  report.notes.push_back(
      "head orientation = product of local rotations below the reference (default spine3: "
      "neck * head); translation only with reference world (pelvis trans)");
  return report;
}

}  // namespace

Result<HeadTrack> ImportSmplxNpz(const NpzArchive& archive, const ImportOptions& options) {
  HM_RETURN_IF_ERROR(ValidateImportOptions(options, archive.source_name()));
  return ImportChecked(archive, options);
}

Result<InspectReport> InspectSmplxNpz(const NpzArchive& archive, const ImportOptions& options) {
  HM_RETURN_IF_ERROR(ValidateImportOptions(options, archive.source_name()));
  return InspectChecked(archive, options);
}

Result<HeadTrack> ImportSmplxNpz(const std::string& path, const ImportOptions& options) {
  HM_RETURN_IF_ERROR(ValidateImportOptions(options, path));
  Result<NpzArchive> archive = NpzArchive::Open(path);
  if (!archive) return archive.error();
  return ImportChecked(*archive, options);
}

Result<InspectReport> InspectSmplxNpz(const std::string& path, const ImportOptions& options) {
  HM_RETURN_IF_ERROR(ValidateImportOptions(options, path));
  Result<NpzArchive> archive = NpzArchive::Open(path);
  if (!archive) return archive.error();
  return InspectChecked(*archive, options);
}

}  // namespace headmotion::motion
