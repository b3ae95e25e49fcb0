// glTF 2.0 output: two nodes (parent -> head), one animation with a rotation channel (and a
// translation channel), optionally a small head mesh; written by tinygltf.
#include <bit>
#include <cmath>
#include <cstring>
#include <sstream>

#include "headmotion/core/text.h"
#include "headmotion/motion/formats/gltf/gltf.h"
#include "motion/export_internal.h"
#include "motion/formats/gltf/tinygltf.h"

namespace headmotion::motion {
namespace {

namespace gltf = headmotion_tinygltf;

// Little-endian bytes of the one buffer, whatever the host's byte order.
class ByteWriter {
 public:
  explicit ByteWriter(std::vector<unsigned char>* out) : out_(out) {}
  size_t size() const { return out_->size(); }
  void Float(float value) {
    uint32_t bits = 0;
    std::memcpy(&bits, &value, sizeof bits);
    Uint(bits, 4);
  }
  void Uint16(uint16_t value) { Uint(value, 2); }
  void Align4() {
    while (out_->size() % 4) out_->push_back(0);
  }

 private:
  void Uint(uint32_t value, int bytes) {
    for (int b = 0; b < bytes; ++b) out_->push_back(static_cast<unsigned char>(value >> (8 * b)));
  }
  std::vector<unsigned char>* out_;
};

int AddView(gltf::Model& model, size_t offset, size_t length, int target) {
  gltf::BufferView view;
  view.buffer = 0;
  view.byteOffset = offset;
  view.byteLength = length;
  view.target = target;
  model.bufferViews.push_back(view);
  return static_cast<int>(model.bufferViews.size()) - 1;
}

int AddAccessor(gltf::Model& model, int view, int component_type, int type, size_t count,
                std::vector<double> min = {}, std::vector<double> max = {}) {
  gltf::Accessor accessor;
  accessor.bufferView = view;
  accessor.componentType = component_type;
  accessor.type = type;
  accessor.count = count;
  accessor.minValues = std::move(min);
  accessor.maxValues = std::move(max);
  model.accessors.push_back(accessor);
  return static_cast<int>(model.accessors.size()) - 1;
}

struct MeshData {
  std::vector<Eigen::Vector3f> positions, normals;
  std::vector<uint16_t> indices;
};

// An axis-aligned box with flat normals, faces wound counter-clockwise seen from outside.
void AddBox(const Eigen::Vector3f& lo, const Eigen::Vector3f& hi, MeshData* mesh) {
  const Eigen::Vector3f c = (lo + hi) / 2, h = (hi - lo) / 2;
  // Normal axis, tangent axes u, v with u x v = normal.
  const int faces[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 2, 0}, {1, 0, 2}, {2, 0, 1}, {2, 1, 0}};
  for (int f = 0; f < 6; ++f) {
    const int axis = faces[f][0];
    const float sign = f % 2 == 0 ? 1.0f : -1.0f;
    Eigen::Vector3f n = Eigen::Vector3f::Zero(), u = Eigen::Vector3f::Zero(),
                    v = Eigen::Vector3f::Zero();
    n[axis] = sign;
    u[faces[f][1]] = h[faces[f][1]];
    v[faces[f][2]] = h[faces[f][2]];
    const Eigen::Vector3f centre = c + n.cwiseProduct(h);
    const auto base = static_cast<uint16_t>(mesh->positions.size());
    const Eigen::Vector3f corners[4] = {centre - u - v, centre + u - v, centre + u + v,
                                        centre - u + v};
    for (const Eigen::Vector3f& corner : corners) {
      mesh->positions.push_back(corner);
      mesh->normals.push_back(n);
    }
    for (int k : {0, 1, 2, 0, 2, 3}) mesh->indices.push_back(static_cast<uint16_t>(base + k));
  }
}

// A head-sized box (pivot at its base, towards the back) with a nose on +Z, so that viewers
// show which way the face looks. Sizes scale with the head length.
MeshData HeadMesh(double head_length_m) {
  const auto s = static_cast<float>(head_length_m);
  MeshData mesh;
  AddBox(Eigen::Vector3f(-0.3f, 0.0f, -0.3f) * s, Eigen::Vector3f(0.3f, 0.9f, 0.4f) * s, &mesh);
  AddBox(Eigen::Vector3f(-0.06f, 0.3f, 0.4f) * s, Eigen::Vector3f(0.06f, 0.45f, 0.55f) * s, &mesh);
  return mesh;
}

void AddMesh(gltf::Model& model, ByteWriter& bytes, double head_length_m) {
  const MeshData mesh = HeadMesh(head_length_m);
  Eigen::Vector3f lo = mesh.positions[0], hi = mesh.positions[0];
  bytes.Align4();
  const size_t positions_at = bytes.size();
  for (const Eigen::Vector3f& p : mesh.positions) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
    for (int k = 0; k < 3; ++k) bytes.Float(p[k]);
  }
  const size_t normals_at = bytes.size();
  for (const Eigen::Vector3f& n : mesh.normals) {
    for (int k = 0; k < 3; ++k) bytes.Float(n[k]);
  }
  const size_t indices_at = bytes.size();
  for (uint16_t i : mesh.indices) bytes.Uint16(i);
  const size_t end = bytes.size();
  bytes.Align4();

  const size_t count = mesh.positions.size();
  const int positions = AddAccessor(
      model, AddView(model, positions_at, normals_at - positions_at, TINYGLTF_TARGET_ARRAY_BUFFER),
      TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, count, {lo.x(), lo.y(), lo.z()},
      {hi.x(), hi.y(), hi.z()});
  const int normals = AddAccessor(
      model, AddView(model, normals_at, indices_at - normals_at, TINYGLTF_TARGET_ARRAY_BUFFER),
      TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, count);
  const int indices = AddAccessor(
      model, AddView(model, indices_at, end - indices_at, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER),
      TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_TYPE_SCALAR, mesh.indices.size());

  gltf::Material material;
  material.name = "head";
  material.pbrMetallicRoughness.baseColorFactor = {0.80, 0.62, 0.52, 1.0};
  material.pbrMetallicRoughness.metallicFactor = 0.0;
  material.pbrMetallicRoughness.roughnessFactor = 0.8;
  model.materials.push_back(material);

  gltf::Primitive primitive;
  primitive.attributes["POSITION"] = positions;
  primitive.attributes["NORMAL"] = normals;
  primitive.indices = indices;
  primitive.material = 0;
  primitive.mode = TINYGLTF_MODE_TRIANGLES;
  gltf::Mesh head;
  head.name = "head";
  head.primitives.push_back(primitive);
  model.meshes.push_back(head);
}

// Checks the options and the track, and starts the model: its asset and its one buffer.
Status StartModel(const HeadTrack& track, const ExportOptions& options, gltf::Model& model) {
  HM_RETURN_IF_ERROR(ValidateExportOptions(options));
  HM_RETURN_IF_ERROR(internal::CheckExportable(track, "glTF", true));
  model.asset.version = "2.0";
  model.asset.generator = "headmotion";
  model.buffers.resize(1);
  return Status::Ok();
}

// Keyframe times, seconds on the track's timeline as 32-bit floats (glTF's only choice):
// the input accessor of every sampler.
Result<int> AddKeyframeTimes(gltf::Model& model, ByteWriter& bytes, const HeadTrack& track) {
  const auto n = static_cast<size_t>(track.size());
  const size_t times_at = bytes.size();
  float previous_time = 0.0f;
  for (size_t i = 0; i < n; ++i) {
    const auto t = static_cast<float>(track.time_s(static_cast<int64_t>(i)));
    if (!std::isfinite(t)) {
      return MakeError(ErrorCode::kData, "", "frame " + std::to_string(i),
                       "frame time " + FormatDouble(track.time_s(static_cast<int64_t>(i))) +
                           " s is beyond the range of glTF's 32-bit float times");
    }
    if (i > 0 && !(t > previous_time)) {
      return MakeError(ErrorCode::kData, "", "frame " + std::to_string(i),
                       "frame times " + FormatDouble(track.time_s(static_cast<int64_t>(i))) +
                           " s and the previous one are equal as 32-bit floats: glTF cannot "
                           "hold this rate at this time offset");
    }
    previous_time = t;
    bytes.Float(t);
  }
  return AddAccessor(model, AddView(model, times_at, bytes.size() - times_at, 0),
                     TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_SCALAR, n,
                     {static_cast<float>(track.time_s(0))}, {previous_time});
}

// Unit quaternions x, y, z, w as an accessor; neighbours kept on one hemisphere so that
// interpolating viewers take the short way between them. Returns the accessor; `kept` (if
// given) receives the quaternions as written.
int AddRotations(gltf::Model& model, ByteWriter& bytes,
                 const std::vector<Eigen::Quaterniond>& rotations,
                 std::vector<Eigen::Quaterniond>* kept = nullptr) {
  const size_t at = bytes.size();
  Eigen::Quaterniond previous = rotations[0];
  for (const Eigen::Quaterniond& r : rotations) {
    Eigen::Quaterniond q = r.normalized();
    if (q.dot(previous) < 0.0) q.coeffs() = -q.coeffs();
    previous = q;
    if (kept) kept->push_back(q);
    for (double v : {q.x(), q.y(), q.z(), q.w()}) bytes.Float(static_cast<float>(v));
  }
  return AddAccessor(model, AddView(model, at, bytes.size() - at, 0), TINYGLTF_COMPONENT_TYPE_FLOAT,
                     TINYGLTF_TYPE_VEC4, rotations.size());
}

// A LINEAR sampler from the keyframe times to `output`, and its channel on `node`.
void AddChannel(gltf::Animation& animation, int times, int output, int node, const char* path) {
  gltf::AnimationSampler sampler;
  sampler.input = times;
  sampler.output = output;
  sampler.interpolation = "LINEAR";
  animation.samplers.push_back(sampler);
  gltf::AnimationChannel channel;
  channel.sampler = static_cast<int>(animation.samplers.size()) - 1;
  channel.target_node = node;
  channel.target_path = path;
  animation.channels.push_back(channel);
}

// The exact timeline, which 32-bit keyframe times only approximate.
gltf::Value TimelineExtras(const HeadTrack& track) {
  gltf::Value::Object timeline;
  timeline["version"] = gltf::Value(1);
  timeline["fps"] = gltf::Value(track.fps);
  timeline["start_time_s"] = gltf::Value(track.start_time_s);
  timeline["frames"] = gltf::Value(static_cast<int>(std::min<int64_t>(track.size(), 0x7FFFFFFF)));
  gltf::Value::Object extras;
  extras["headmotion"] = gltf::Value(std::move(timeline));
  return gltf::Value(std::move(extras));
}

Result<std::string> Serialize(gltf::Model& model, bool binary) {
  try {
    gltf::TinyGLTF writer;
    std::ostringstream out;
    if (!writer.WriteGltfSceneToStream(&model, out, /*prettyPrint=*/!binary, binary)) {
      return MakeError(ErrorCode::kInternal, "glTF writer failed");
    }
    return out.str();
  } catch (const std::exception& e) {
    return MakeError(ErrorCode::kInternal, std::string("glTF writer failed: ") + e.what());
  }
}

}  // namespace

Result<std::string> FormatGltf(const HeadTrack& track, const ExportOptions& options, bool binary) {
  gltf::Model model;
  HM_RETURN_IF_ERROR(StartModel(track, options, model));
  const bool translation = options.translation && track.has_translation();
  const auto n = static_cast<size_t>(track.size());
  ByteWriter bytes(&model.buffers[0].data);

  Result<int> times = AddKeyframeTimes(model, bytes, track);
  if (!times) return times.error();
  std::vector<Eigen::Quaterniond> rotations;
  rotations.reserve(n);
  const int rotation_values = AddRotations(model, bytes, track.rotations, &rotations);
  int translation_values = -1;
  if (translation) {
    const size_t translations_at = bytes.size();
    for (const Eigen::Vector3d& t : track.translations_m) {
      for (int k = 0; k < 3; ++k) bytes.Float(static_cast<float>(t[k]));
    }
    translation_values =
        AddAccessor(model, AddView(model, translations_at, bytes.size() - translations_at, 0),
                    TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, n);
  }
  if (options.gltf_mesh) AddMesh(model, bytes, options.head_length_m);

  gltf::Node parent;
  parent.name = options.parent_name;
  parent.children = {1};
  gltf::Node head;
  head.name = options.joint_name;
  const Eigen::Quaterniond& q0 = rotations[0];
  head.rotation = {q0.x(), q0.y(), q0.z(), q0.w()};
  if (translation) {
    const Eigen::Vector3d& t0 = track.translations_m[0];
    head.translation = {t0.x(), t0.y(), t0.z()};
  } else {
    head.translation = {0.0, options.neck_offset_m, 0.0};
  }
  if (options.gltf_mesh) head.mesh = 0;
  model.nodes = {parent, head};

  gltf::Animation animation;
  animation.name = options.animation_name;
  AddChannel(animation, *times, rotation_values, 1, "rotation");
  if (translation) AddChannel(animation, *times, translation_values, 1, "translation");
  animation.extras = TimelineExtras(track);
  model.animations.push_back(animation);

  gltf::Scene scene;
  scene.name = options.animation_name;
  scene.nodes = {0};
  model.scenes.push_back(scene);
  model.defaultScene = 0;

  return Serialize(model, binary);
}

Result<std::string> FormatGltfRigMotion(const HeadTrack& track, const Rig& rig,
                                        const RetargetSetup& setup, const ExportOptions& options,
                                        bool binary) {
  gltf::Model model;
  HM_RETURN_IF_ERROR(StartModel(track, options, model));
  const auto n = static_cast<size_t>(track.size());
  ByteWriter bytes(&model.buffers[0].data);

  Result<int> times = AddKeyframeTimes(model, bytes, track);
  if (!times) return times.error();
  std::vector<Eigen::Quaterniond> head(n), neck(n);
  for (size_t i = 0; i < n; ++i) {
    const RigPose pose = RetargetPose(setup, rig, track.rotations[i]);
    head[i] = pose.head_local;
    neck[i] = pose.neck_local;
  }
  gltf::Animation animation;
  animation.name = options.animation_name;
  if (setup.neck >= 0 && setup.neck_share > 0.0) {
    AddChannel(animation, *times, AddRotations(model, bytes, neck), setup.neck, "rotation");
  }
  AddChannel(animation, *times, AddRotations(model, bytes, head), setup.head, "rotation");
  animation.extras = TimelineExtras(track);

  // Inverse bind matrices from the rest pose, so that importers build the skins' armatures.
  std::vector<int> skin_matrices;
  for (const std::vector<int>& joints : rig.skins) {
    bytes.Align4();
    const size_t at = bytes.size();
    for (int j : joints) {
      const Eigen::Matrix4d inverse = rig.RestWorldTransform(j).inverse().matrix();
      for (int k = 0; k < 16; ++k) bytes.Float(static_cast<float>(inverse(k % 4, k / 4)));
    }
    skin_matrices.push_back(AddAccessor(model, AddView(model, at, bytes.size() - at, 0),
                                        TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_MAT4,
                                        joints.size()));
  }
  for (size_t s = 0; s < rig.skins.size(); ++s) {
    gltf::Skin skin;
    skin.joints = rig.skins[s];
    skin.inverseBindMatrices = skin_matrices[s];
    model.skins.push_back(skin);
  }

  model.nodes.resize(rig.joints.size());
  for (size_t i = 0; i < rig.joints.size(); ++i) {
    const RigJoint& joint = rig.joints[i];
    gltf::Node& node = model.nodes[i];
    node.name = joint.name;
    // The rig's own rest pose (its bind pose), which the animation replaces when it plays.
    const Eigen::Quaterniond& q = joint.rest_rotation;
    if (q.coeffs() != Eigen::Quaterniond::Identity().coeffs()) {
      node.rotation = {q.x(), q.y(), q.z(), q.w()};
    }
    const Eigen::Vector3d& t = joint.rest_translation;
    if (!t.isZero(0.0)) node.translation = {t.x(), t.y(), t.z()};
    const Eigen::Vector3d& sc = joint.rest_scale;
    if (sc != Eigen::Vector3d::Ones()) node.scale = {sc.x(), sc.y(), sc.z()};
    if (joint.parent >= 0)
      model.nodes[static_cast<size_t>(joint.parent)].children.push_back(static_cast<int>(i));
  }
  model.animations.push_back(animation);
  gltf::Scene scene;
  scene.name = options.animation_name;
  scene.nodes = rig.roots;
  model.scenes.push_back(scene);
  model.defaultScene = 0;
  return Serialize(model, binary);
}

}  // namespace headmotion::motion
