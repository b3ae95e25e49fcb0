// Files written by the exporter, imported by Blender's own BVH and glTF importers: the head
// bone / node must move as the track says. Runs only where `blender` is on the PATH
// (scripts/packages.txt installs it); tests/blender/read_head_motion.py does the Blender side.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <thread>

#include "headmotion/motion/export.h"
#include "headmotion/motion/import.h"
#include "headmotion/motion/rig.h"
#include "support/test_support.h"

extern char** environ;

namespace headmotion::motion {
namespace {

namespace fs = std::filesystem;
using headmotion::testing::ReadFile;
using headmotion::testing::TempDir;

std::optional<fs::path> FindBlender() {
  const char* path = std::getenv("PATH");
  if (!path) return std::nullopt;
  std::string_view rest(path);
  while (!rest.empty()) {
    const size_t colon = rest.find(':');
    const fs::path candidate = fs::path(rest.substr(0, colon)) / "blender";
    if (::access(candidate.c_str(), X_OK) == 0) return candidate;
    if (colon == std::string_view::npos) break;
    rest.remove_prefix(colon + 1);
  }
  return std::nullopt;
}

// Runs `args` with stdout and stderr to `log`; the exit code, or -1 on a time-out.
int RunChild(const std::vector<std::string>& args, const fs::path& log,
             std::chrono::seconds limit) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int spawned = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (spawned != 0) return -2;
  const auto deadline = std::chrono::steady_clock::now() + limit;
  int status = 0;
  while (::waitpid(pid, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() > deadline) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      return -1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -3;
}

// Two seconds of lively head motion at 30 fps starting at 0.5 s (frame 15 in Blender's
// glTF import at 30 fps), with translation.
HeadTrack MakeTrack() {
  HeadTrack t;
  t.fps = 30.0;
  t.start_time_s = 0.5;
  for (int i = 0; i < 60; ++i) {
    const double s = i / 30.0;
    t.rotations.push_back(FromYawPitchRoll(
        {0.9 * std::sin(2.0 * s), 0.4 * std::sin(3.1 * s + 0.3), 0.25 * std::sin(1.3 * s)}));
    t.translations_m.emplace_back(0.01 * std::sin(s), 0.1 + 0.005 * s, 0.02 * std::cos(s));
  }
  return t;
}

struct BlenderMotion {
  nlohmann::json json;
  std::string log;
};

std::optional<BlenderMotion> ImportInBlender(const fs::path& blender, const fs::path& file,
                                             const fs::path& dir) {
  const fs::path out = dir / (file.filename().string() + ".motion.json");
  const fs::path log = dir / (file.filename().string() + ".log");
  const std::string script =
      std::string(HEADMOTION_SOURCE_DIR) + "/tests/blender/read_head_motion.py";
  const auto started = std::chrono::steady_clock::now();
  int code = RunChild({blender.string(), "-b", "--factory-startup", "--python-exit-code", "1",
                       "--python", script, "--", file.string(), "head", out.string(), "30"},
                      log, std::chrono::seconds(240));
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  std::cout << "blender import of " << file.filename() << ": " << seconds << " s\n";
  BlenderMotion motion;
  motion.log = ReadFile(log);
  EXPECT_EQ(code, 0) << motion.log;
  if (code != 0 || !fs::exists(out)) return std::nullopt;
  motion.json = nlohmann::json::parse(ReadFile(out));
  return motion;
}

void ExpectMotion(const HeadTrack& track, const nlohmann::json& got, double metres_per_unit,
                  double rotation_tol_rad, double translation_tol_m) {
  const auto& rotations = got.at("rotations_wxyz");
  const auto& translations = got.at("translations");
  ASSERT_EQ(rotations.size(), static_cast<size_t>(track.size()));
  ASSERT_EQ(translations.size(), static_cast<size_t>(track.size()));
  double worst_rotation = 0.0, worst_translation = 0.0;
  for (int64_t i = 0; i < track.size(); ++i) {
    const auto& r = rotations[static_cast<size_t>(i)];
    Eigen::Quaterniond q(r[0].get<double>(), r[1].get<double>(), r[2].get<double>(),
                         r[3].get<double>());
    worst_rotation = std::max(worst_rotation, q.normalized().angularDistance(track.rotations[i]));
    const auto& t = translations[static_cast<size_t>(i)];
    Eigen::Vector3d p(t[0].get<double>(), t[1].get<double>(), t[2].get<double>());
    worst_translation =
        std::max(worst_translation, (p * metres_per_unit - track.translations_m[i]).norm());
  }
  std::cout << "worst rotation error " << worst_rotation << " rad, translation "
            << worst_translation << " m\n";
  EXPECT_LE(worst_rotation, rotation_tol_rad);
  EXPECT_LE(worst_translation, translation_tol_m);
  // A few frames by name, so that a failure shows where.
  for (int64_t i : {0, 17, 59}) {
    const auto& r = rotations[static_cast<size_t>(i)];
    Eigen::Quaterniond q(r[0].get<double>(), r[1].get<double>(), r[2].get<double>(),
                         r[3].get<double>());
    EXPECT_LE(q.normalized().angularDistance(track.rotations[i]), rotation_tol_rad)
        << "frame " << i;
  }
}

// Blender keeps animation curves in 32-bit floats (measured error ~2e-7 rad); 1e-5 rad leaves room.
constexpr double kBlenderRotationTolerance = 1e-5;

TEST(BlenderTest, ImportsTheBvhWithTheHeadBoneMovingAsTheTrack) {
  std::optional<fs::path> blender = FindBlender();
  if (!blender) GTEST_SKIP() << "blender is not installed";
  const fs::path dir = TempDir();
  const HeadTrack track = MakeTrack();
  for (RotationOrder order : {RotationOrder::kYXZ, RotationOrder::kZXY}) {
    ExportOptions options;
    options.rotation_order = order;
    const fs::path file = dir / (std::string("take_") + RotationOrderName(order) + ".bvh");
    ASSERT_TRUE(WriteHeadTrack(track, file.string(), options).ok());
    std::optional<BlenderMotion> got = ImportInBlender(*blender, file, dir);
    ASSERT_TRUE(got.has_value());
    EXPECT_EQ(got->json.at("importer"), "bvh");
    EXPECT_DOUBLE_EQ(got->json.at("fps").get<double>(), 30.0);  // From the Frame Time.
    EXPECT_EQ(got->json.at("first_frame").get<int>(), 1);
    EXPECT_EQ(got->json.at("last_frame").get<int>(), 60);
    ExpectMotion(track, got->json, options.bvh_metres_per_unit, kBlenderRotationTolerance, 1e-6);
  }
}

TEST(BlenderTest, ImportsTheGlbWithTheHeadNodeMovingAsTheTrack) {
  std::optional<fs::path> blender = FindBlender();
  if (!blender) GTEST_SKIP() << "blender is not installed";
  const fs::path dir = TempDir();
  const HeadTrack track = MakeTrack();
  for (const char* name : {"take.glb", "take.gltf"}) {
    const fs::path file = dir / name;
    ASSERT_TRUE(WriteHeadTrack(track, file.string()).ok());
    std::optional<BlenderMotion> got = ImportInBlender(*blender, file, dir);
    ASSERT_TRUE(got.has_value());
    EXPECT_EQ(got->json.at("importer"), "gltf");
    EXPECT_EQ(got->json.at("parent"), "neck");
    // Keyframes at start_time_s * fps .. : frames 15 to 74 at 30 fps.
    EXPECT_EQ(got->json.at("first_frame").get<int>(), 15);
    EXPECT_EQ(got->json.at("last_frame").get<int>(), 74);
    ExpectMotion(track, got->json, 1.0, kBlenderRotationTolerance, 1e-6);
  }
}

// Retargeting onto a character built in Blender (tests/blender/rig_motion.py): its neck leans
// 20 degrees and is rolled 90 degrees, its head is tilted and rolled -90 degrees, and Blender's
// own exporters write it as glTF (node rest rotations) and BVH (Z up). The head bone's world
// orientation in Blender must be the track's rotation, in the character's frame, at every frame.
class BlenderRig : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    blender_ = FindBlender();
    if (!blender_) return;
    dir_ = new fs::path(TempDir());
    const std::string script = std::string(HEADMOTION_SOURCE_DIR) + "/tests/blender/rig_motion.py";
    const int code = RunChild({blender_->string(), "-b", "--factory-startup", "--python-exit-code",
                               "1", "--python", script, "--", "make", dir_->string()},
                              *dir_ / "make.log", std::chrono::seconds(240));
    made_ = code == 0 && fs::exists(*dir_ / "rig.glb") && fs::exists(*dir_ / "rig.bvh");
    if (!made_) std::cout << ReadFile(*dir_ / "make.log");
  }

  void SetUp() override {
    if (!blender_) GTEST_SKIP() << "blender is not installed";
    ASSERT_TRUE(made_) << "Blender did not build the rig";
  }

  // Per frame, how far Blender turned the head and neck from their rest (character frame).
  static std::optional<nlohmann::json> ReadRigMotion(const fs::path& file) {
    const std::string script = std::string(HEADMOTION_SOURCE_DIR) + "/tests/blender/rig_motion.py";
    const fs::path out = file.string() + ".turns.json";
    const fs::path log = file.string() + ".log";
    const int code =
        RunChild({blender_->string(), "-b", "--factory-startup", "--python-exit-code", "1",
                  "--python", script, "--", "read", file.string(), "head", "neck", out.string()},
                 log, std::chrono::seconds(240));
    EXPECT_EQ(code, 0) << ReadFile(log);
    if (code != 0 || !fs::exists(out)) return std::nullopt;
    return nlohmann::json::parse(ReadFile(out));
  }

  // Worst angle (degrees) between Blender's turns of `bone` and `expected`.
  static double WorstDegrees(const nlohmann::json& got, const char* bone,
                             const std::vector<Eigen::Quaterniond>& expected) {
    const auto& turns = got.at(bone);
    EXPECT_EQ(turns.size(), expected.size());
    double worst = 0.0;
    for (size_t i = 0; i < std::min(turns.size(), expected.size()); ++i) {
      const auto& r = turns[i];
      Eigen::Quaterniond q(r[0].get<double>(), r[1].get<double>(), r[2].get<double>(),
                           r[3].get<double>());
      worst = std::max(worst, q.normalized().angularDistance(expected[i]) * kDegreesPerRadian);
    }
    return worst;
  }

  // `headmotion synth` of the LibriVox clip as a head-track CSV in `dir`, read back.
  static Result<HeadTrack> SynthesiseSpeech(const fs::path& dir) {
    const fs::path reference = dir / "speech.csv";
    testing::CommandResult r =
        testing::RunCli({"synth", testing::kLibriVoxClip, "-o", reference.string(), "-q"});
    if (r.exit_code != 0) return MakeError(ErrorCode::kInternal, "synth failed: " + r.err);
    return ImportHeadTrack(reference.string(), ImportOptions{});
  }

  static std::vector<Eigen::Quaterniond> Share(const HeadTrack& track, double share) {
    std::vector<Eigen::Quaterniond> out;
    for (const Eigen::Quaterniond& q : track.rotations) out.push_back(PartialRotation(q, share));
    return out;
  }

  static inline std::optional<fs::path> blender_;
  static inline fs::path* dir_ = nullptr;
  static inline bool made_ = false;
};

// The tolerance is 0.5 degrees; Blender's 32-bit curves and glTF's floats keep the
// measured error near 1e-3 degrees.
constexpr double kRigToleranceDeg = 0.01;

TEST_F(BlenderRig, ImportedMotionOnTheRigsHeadMatchesTheTrackInWorldSpace) {
  const fs::path dir = TempDir();
  const HeadTrack track = MakeTrack();  // Up to 52 degrees of yaw, 23 of pitch, 14 of roll.
  ASSERT_TRUE(WriteHeadTrack(track, (dir / "track.csv").string()).ok());
  for (const char* rig : {"rig.glb", "rig.bvh"}) {
    for (double share : {0.0, 0.4}) {
      const std::string ext = std::string(rig).substr(3);
      const fs::path out = dir / ("on_" + std::to_string(static_cast<int>(share * 10)) + "_" + ext);
      testing::CommandResult r = testing::RunCli(
          {"import", (dir / "track.csv").string(), "--target-rig", (*dir_ / rig).string(),
           "--neck-share", std::to_string(share), "-o", out.string()});
      ASSERT_EQ(r.exit_code, 0) << r.err;
      std::optional<nlohmann::json> got = ReadRigMotion(out);
      ASSERT_TRUE(got.has_value());
      const double head = WorstDegrees(*got, "head", track.rotations);
      const double neck = WorstDegrees(*got, "neck", Share(track, share));
      std::cout << rig << " neck share " << share << ": worst head error " << head << " deg, neck "
                << neck << " deg" << std::endl;
      EXPECT_LE(head, kRigToleranceDeg) << rig << " share " << share;
      EXPECT_LE(neck, kRigToleranceDeg) << rig << " share " << share;
    }
  }
}

TEST_F(BlenderRig, SynthesisedMotionOnTheRigsHeadMatchesTheSynthesisedTrack) {
  if (!fs::exists(testing::kLibriVoxClip)) GTEST_SKIP() << "pocketsphinx-testdata not installed";
  const fs::path dir = TempDir();
  Result<HeadTrack> track = SynthesiseSpeech(dir);
  ASSERT_TRUE(track.ok()) << track.error().ToString();
  for (const char* rig : {"rig.glb", "rig.bvh"}) {
    const fs::path out = dir / (std::string("speech_on_") + rig);
    testing::CommandResult r = testing::RunCli({"synth", testing::kLibriVoxClip, "--target-rig", (*dir_ / rig).string(),
                         "--joint", "HEAD", "--parent", "Neck", "--neck-share", "0.3", "-o",
                         out.string(), "-q"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    std::optional<nlohmann::json> got = ReadRigMotion(out);
    ASSERT_TRUE(got.has_value());
    const double head = WorstDegrees(*got, "head", track->rotations);
    std::cout << rig << ": worst head error " << head << " deg over " << track->size() << " frames"
              << std::endl;
    EXPECT_LE(head, kRigToleranceDeg) << rig;
    EXPECT_LE(WorstDegrees(*got, "neck", Share(*track, 0.3)), kRigToleranceDeg) << rig;
  }
}

// The add-on (integrations/blender), installed from its zip into a temporary user-scripts
// folder, run on the generated character: its head's world turn is the synthesised rotation
// at every frame, the neck carries its share, the speech is in the sequencer where the motion
// starts and the scene's range covers the motion.
TEST_F(BlenderRig, AddonKeysTheSelectedArmaturesHeadFromSpeech) {
  if (!fs::exists(testing::kLibriVoxClip)) GTEST_SKIP() << "pocketsphinx-testdata not installed";
  const fs::path dir = TempDir();
  Result<HeadTrack> track = SynthesiseSpeech(dir);
  ASSERT_TRUE(track.ok()) << track.error().ToString();
  const std::string script = std::string(HEADMOTION_SOURCE_DIR) + "/tests/blender/addon_test.py";
  const fs::path scripts = dir / "user_scripts";
  fs::create_directories(scripts);
  ASSERT_EQ(::setenv("BLENDER_USER_SCRIPTS", scripts.c_str(), 1), 0);
  struct Mode {
    const char* name;
    int start_frame;
    double neck_share;
  };
  for (const Mode& mode : {Mode{"file", 10, 0.3}, Mode{"strip", 25, 0.0}}) {
    const fs::path out = dir / (std::string(mode.name) + ".json");
    const fs::path log = dir / (std::string(mode.name) + ".log");
    const int code = RunChild({blender_->string(), "-b", "--factory-startup", "--python-exit-code",
                               "1", "--python", script, "--", HEADMOTION_BLENDER_ADDON_ZIP,
                               testing::CliPath(), testing::kLibriVoxClip, mode.name, out.string()},
                              log, std::chrono::seconds(240));
    ASSERT_EQ(code, 0) << ReadFile(log);
    const nlohmann::json got = nlohmann::json::parse(ReadFile(out));
    EXPECT_EQ(got.at("frame_start").get<int>(), mode.start_frame) << mode.name;
    EXPECT_EQ(got.at("frame_end").get<int64_t>(), mode.start_frame + track->size() - 1);
    ASSERT_EQ(got.at("strips").size(), 1u) << mode.name;  // Added once, or the user's own.
    EXPECT_EQ(got.at("strips")[0].at("frame_start").get<double>(), mode.start_frame);
    EXPECT_EQ(got.at("strips")[0].at("file"), testing::kLibriVoxClip);
    EXPECT_EQ(got.at("rotation_mode"), "QUATERNION");
    const double head = WorstDegrees(got, "head", track->rotations);
    const double neck = WorstDegrees(got, "neck", Share(*track, mode.neck_share));
    std::cout << "add-on, " << mode.name << ": worst head error " << head << " deg, neck " << neck
              << " deg" << std::endl;
    EXPECT_LE(head, kRigToleranceDeg) << mode.name;
    EXPECT_LE(neck, kRigToleranceDeg) << mode.name;
  }
  // Installed where BLENDER_USER_SCRIPTS points, nowhere else.
  EXPECT_TRUE(fs::exists(scripts / "addons" / "headmotion_blender" / "__init__.py"));
  ::unsetenv("BLENDER_USER_SCRIPTS");
}

}  // namespace
}  // namespace headmotion::motion
