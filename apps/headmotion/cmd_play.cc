// `headmotion play MOTION [--audio AUDIO] [--loop] [--speed X] --send URL...`: streams a head
// track to live receivers (VMC, OSC, opentrack, Live Link, WebSocket, JSON lines) in real time.
// Counts and errors go to stderr, so that `--send jsonl:-` (the default) owns stdout.
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>

#include "cli_args.h"
#include "command.h"
#include "export_options.h"
#include "headmotion/core/text.h"
#include "headmotion/live/player.h"
#include "headmotion/live/sender.h"
#include "headmotion/motion/import.h"
#include "motion_options.h"
#include "stop_request.h"

namespace headmotion::cli {
namespace {

struct PlayArgs {
  MotionArgs motion;
  std::string audio;
  bool loop = false;
  double speed = 1.0;
  std::vector<std::string> send;
  TargetRigArgs rig;
};

Status CheckAudio(const std::string& path) {
  if (path.empty()) return Status::Ok();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    return MakeError(ErrorCode::kNotFound, path, "",
                     "the audio (--audio) is not a readable file (the WebSocket server serves it)");
  }
  return Status::Ok();
}

int Run(const PlayArgs& args) {
  std::vector<std::string> urls = args.send;
  if (urls.empty()) urls.push_back("jsonl:-");
  if (Status ok = live::SenderSet::Check(urls); !ok) return ReportError(ok.error());
  Result<motion::ImportOptions> options = ToImportOptions(args.motion);
  if (!options) return ReportError(options.error());
  if (Status ok = CheckAudio(args.audio); !ok) return ReportError(ok.error());
  std::shared_ptr<const motion::Rig> rig;
  std::optional<motion::RetargetSetup> retarget;
  if (!args.rig.path.empty()) {
    motion::RetargetOptions retarget_options;
    Result<std::shared_ptr<const motion::Rig>> read = ReadTargetRig(args.rig, &retarget_options);
    if (!read) return ReportError(read.error());
    rig = *read;
    retarget = *motion::ResolveRetarget(*rig, retarget_options);  // Checked by ReadTargetRig.
  } else if (!args.rig.head.empty() || !args.rig.neck.empty() || args.rig.neck_share != 0.0) {
    return ReportError(MakeError(ErrorCode::kInvalidArgument, "", "",
                                 "--joint, --parent and --neck-share need --target-rig"));
  }
  std::vector<FileUse> files = {{args.motion.input, "the motion", false}};
  if (rig) files.push_back({args.rig.path, "the target rig (--target-rig)", false});
  if (!args.audio.empty()) files.push_back({args.audio, "the audio (--audio)", false});
  AddSenderOutputs(urls, files);
  if (int refused = CheckFiles(files)) return refused;

  live::SenderOptions sender_options;
  sender_options.audio_path = args.audio;
  sender_options.speed = args.speed;
  // Printed once the track is read, so that a failing run prints exactly one line.
  std::vector<std::string> listening;
  sender_options.on_listening = [&listening](const std::string& address) {
    listening.push_back(address);
  };
  Result<live::SenderSet> senders = live::SenderSet::Open(urls, sender_options);
  if (!senders) return ReportError(senders.error());
  Result<motion::HeadTrack> track = motion::ImportHeadTrack(args.motion.input, *options);
  if (!track) {
    senders->Close();
    return ReportError(track.error());
  }
  for (const std::string& note : track->info.notes) ReportWarning(args.motion.input + ": " + note);
  for (const std::string& address : listening) {
    std::cerr << "headmotion: play: listening on " << address << "\n";
  }

  InstallStopHandler();
  live::PlayOptions play;
  play.speed = args.speed;
  play.loop = args.loop;
  play.stop = StopFlag();
  if (rig) {
    play.rig = rig.get();
    play.retarget = &*retarget;
  }
  Result<live::PlayReport> report = live::PlayTrack(*track, *senders, play);
  RestoreSignalHandlers();
  const std::vector<live::SenderStats> stats = senders->Close();
  if (!report) return ReportError(report.error());
  std::cerr << "headmotion: play: " << report->poses << " poses, "
            << FormatDouble(report->media_s, 6) << " s of " << EscapeForTerminal(args.motion.input)
            << (report->loops > 1 ? " (" + std::to_string(report->loops) + " loops)" : "")
            << (report->stopped ? ", stopped by a signal" : "") << "\n";
  for (const live::SenderStats& s : stats) {
    std::cerr << "headmotion: play: " << EscapeForTerminal(s.url) << ": sent " << s.sent
              << ", dropped " << s.dropped;
    if (s.url.rfind("ws", 0) == 0) std::cerr << ", clients " << s.clients;
    if (!s.error.empty()) std::cerr << ", error: " << EscapeForTerminal(s.error);
    std::cerr << "\n";
  }
  return 0;
}

}  // namespace
}  // namespace headmotion::cli

HM_REGISTER_COMMAND(play, [](CLI::App& app) -> headmotion::cli::CommandRunner {
  auto args = std::make_shared<headmotion::cli::PlayArgs>();
  auto* sub = app.add_subcommand(
      "play",
      "Stream a head track in real time to avatar apps (VMC, OSC, opentrack, Live Link "
      "Face, WebSocket, JSON lines)");
  headmotion::cli::AddMotionOptions(sub, &args->motion);
  sub->add_option("--audio", args->audio,
                  "The speech the track belongs to: served to WebSocket clients at /audio, "
                  "played by the browser viewer in sync");
  sub->add_flag("--loop", args->loop, "Repeat the track until interrupted (Ctrl-C)");
  sub->add_option("--speed", args->speed, "Playback rate (2: twice as fast)")
      ->check(headmotion::cli::Number(0.01, 100.0));
  sub->add_option(
         "--send", args->send,
         "Receiver URL, repeatable: vmc://HOST[:39539], osc://HOST[:9000][?position="
         "ADDR&rotation=ADDR&quaternion=ADDR], opentrack://HOST[:4242], livelink://HOST"
         "[:11111][?subject=NAME&device=ID&fps=N], ws://[HOST]:PORT (a server bound to "
         "HOST exactly, 127.0.0.1 when none is given: ws://:8765 is reachable from this "
         "machine only; port 0 picks a free one), jsonl:- or jsonl:FILE. Default: jsonl:- (stdout)")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  headmotion::cli::AddTargetRigOptions(sub, &args->rig);
  sub->footer(
      "Every server binds 127.0.0.1 unless another host is given explicitly; UDP receivers "
      "may be absent (nothing waits for them) and a stalled WebSocket client loses its oldest "
      "poses, never slowing the stream. Ctrl-C / SIGTERM stop cleanly and print the counts. "
      "Mappings and app set-up: docs/live.md.");
  return [args] { return headmotion::cli::Run(*args); };
});
