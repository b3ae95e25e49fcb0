// `headmotion live AUDIO|-|--mic [DEVICE] [-o OUT] [--send URL ...]`: head motion for speech as
// it arrives. The audio (raw PCM on standard input, a file, a microphone) is pushed into a
// synthesis::StreamSynthesizer block by block; each pose goes to the senders as soon as it is
// final (JSON lines on stdout by default); at the end of the input, or on SIGINT / SIGTERM,
// the stream is finished and the whole track written to -o. Messages go to stderr.
#include <unistd.h>

#include <chrono>
#include <iostream>
#include <memory>
#include <optional>

#include "cli_args.h"
#include "command.h"
#include "direction_options.h"
#include "export_options.h"
#include "headmotion/core/atomic_file.h"
#include "headmotion/core/text.h"
#include "headmotion/database/database.h"
#include "headmotion/live/sender.h"
#include "headmotion/motion/export.h"
#include "headmotion/synthesis/stream.h"
#include "headmotion/synthesis/synthesize.h"
#include "live_input.h"
#include "stop_request.h"

namespace headmotion::cli {
namespace {

struct LiveArgs {
  std::string input;
  std::optional<double> rate;
  std::string sample_format = "s16le";
  std::optional<double> lookahead_s;
  bool realtime = false;
  std::string mic_device;
  bool mic = false;  // --mic was given (with or without a device).
  bool list_devices = false;
  bool sample_format_given = false;
  std::string output;
  std::vector<std::string> send;
  std::string database;
  // --fps, --seed, --intensity; the translation follows --no-translation.
  synthesis::OutputParams params;
  synthesis::DirectionParams direction;  // --style, --style-weight, --activity.
  std::string cues;  // --cues: JSON lines from a file or a FIFO, or OSC (osc://HOST:PORT).
  ExportArgs export_args;
  bool quiet = false;
};

Error Usage(const std::string& message) { return MakeError(ErrorCode::kInvalidArgument, message); }

int ListDevices() {
  Result<std::vector<InputDevice>> devices = ListInputDevices();
  if (!devices) return ReportError(devices.error());
  for (const InputDevice& d : *devices) {
    std::cout << d.index << ": " << EscapeForTerminal(d.name) << " ["
              << EscapeForTerminal(d.host_api) << "], " << FormatDouble(d.default_rate_hz, 6)
              << " Hz, " << d.max_input_channels << " input channel"
              << (d.max_input_channels == 1 ? "" : "s") << (d.is_default ? " (default)" : "")
              << "\n";
  }
  return 0;
}

// Which input the arguments name, and the options that only some inputs take.
Status CheckInputChoice(const LiveArgs& args) {
  if (args.mic == !args.input.empty()) {
    return Usage(args.mic ? "give either an audio file (or - for standard input) or --mic, not both"
                          : "no audio: give a file, - (raw PCM on standard input) or --mic");
  }
  if (args.realtime && (args.mic || args.input == "-")) {
    return Usage(
        "--realtime paces an audio file; standard input and the microphone arrive at "
        "their own pace");
  }
  if (args.sample_format_given && args.input != "-") {
    return Usage("--sample-format is the encoding of raw PCM on standard input (-)");
  }
  return Status::Ok();
}

Result<std::unique_ptr<LiveInput>> OpenInput(const LiveArgs& args) {
  if (args.mic) return OpenMicrophone(args.mic_device, args.rate.value_or(0.0));
  if (args.input == "-") {
    const SampleFormat format =
        args.sample_format == "f32le" ? SampleFormat::kF32le : SampleFormat::kS16le;
    return OpenPcm(STDIN_FILENO, "-", args.rate.value_or(16000.0), format);
  }
  return OpenAudioFile(args.input, args.rate.value_or(0.0), args.realtime);
}

live::Pose ToLivePose(const synthesis::StreamPose& p) {
  live::Pose pose;
  pose.time_s = p.time_s;
  pose.rotation = p.rotation;
  pose.translation_m = p.translation_m;
  return pose;
}

void PrintStats(const std::vector<live::SenderStats>& stats) {
  for (const live::SenderStats& s : stats) {
    std::cerr << "headmotion: live: " << EscapeForTerminal(s.url) << ": sent " << s.sent
              << ", dropped " << s.dropped;
    if (s.url.rfind("ws", 0) == 0) std::cerr << ", clients " << s.clients;
    if (!s.error.empty()) std::cerr << ", error: " << EscapeForTerminal(s.error);
    std::cerr << "\n";
  }
}

// Warnings about cues that arrived over OSC and were ignored: the first at once, later ones at
// most one a second (a sender repeating a bad message must not flood the terminal), with the
// count of those left unprinted since.
class IgnoredCues {
 public:
  explicit IgnoredCues(bool quiet) : quiet_(quiet) {}
  void Add(const Error& error) {
    ++count_;
    const auto now = std::chrono::steady_clock::now();
    if (printed_ && now - last_ < std::chrono::seconds(1)) {
      ++unprinted_;
      return;
    }
    if (!quiet_) {
      ReportWarning(error.ToString() + "; ignored" +
                    (unprinted_ > 0
                         ? " (and " + std::to_string(unprinted_) + " more since the last message)"
                         : ""));
    }
    printed_ = true;
    last_ = now;
    unprinted_ = 0;
  }
  int64_t count() const { return count_; }

 private:
  bool quiet_ = false;
  bool printed_ = false;
  std::chrono::steady_clock::time_point last_;
  int64_t count_ = 0, unprinted_ = 0;
};

int Run(const LiveArgs& args) {
  if (args.list_devices) return ListDevices();
  if (Status ok = CheckInputChoice(args); !ok) return ReportError(ok.error());
  std::vector<std::string> urls = args.send;
  if (urls.empty()) urls.push_back("jsonl:-");
  if (Status ok = live::SenderSet::Check(urls); !ok) return ReportError(ok.error());
  if (!args.output.empty()) {
    if (Status ok = CheckMotionOutput(args.output); !ok) return ReportError(ok.error());
  }
  std::string db_path = args.database;
  if (db_path.empty()) {
    Result<std::string> found = database::FindDefaultDatabase();
    if (!found) return ReportError(found.error());
    db_path = *found;
  }
  std::vector<FileUse> files = {{db_path, "the database", false}};
  if (!args.mic && args.input != "-") files.push_back({args.input, "the audio input", false});
  if (!args.output.empty()) files.push_back({args.output, "the motion output (-o)", true});
  if (!args.export_args.target_rig.empty()) {
    files.push_back({args.export_args.target_rig, "the target rig (--target-rig)", false});
  }
  const bool osc_cues = OscCues::IsUrl(args.cues);
  if (!args.cues.empty() && !osc_cues) files.push_back({args.cues, "the cues (--cues)", false});
  AddSenderOutputs(urls, files);
  if (int refused = CheckFiles(files)) return refused;
  if (!args.output.empty()) {
    if (Status ok = CheckWritable(args.output); !ok) return ReportError(ok.error());
  }

  synthesis::SynthesisParams params;
  params.output = args.params;
  params.direction = args.direction;
  params.output.translation = !args.export_args.no_translation;
  if (Status ok = params.Validate(); !ok) return ReportError(ok.error());
  synthesis::LiveParams live_params;
  if (args.lookahead_s) live_params.lookahead_s = *args.lookahead_s;
  if (Status ok = live_params.Validate(); !ok) return ReportError(ok.error());
  Result<motion::ExportOptions> export_options = ToExportOptions(args.export_args);
  if (!export_options) return ReportError(export_options.error());
  if (export_options->target_rig) {
    if (args.output.empty()) {
      return ReportError(MakeError(ErrorCode::kInvalidArgument, "", "--target-rig",
                                   "applies to the motion file (-o OUT), which is not written"));
    }
    if (Status ok = CheckMotionOutput(args.output, *export_options); !ok) {
      return ReportError(ok.error());
    }
  }

  Result<database::Database> db = database::Database::Open(db_path);
  if (!db) return ReportError(db.error());
  if (int refused = CheckDirection(*db, args.direction)) return refused;
  std::optional<CueLines> cue_lines;
  std::optional<OscCues> cue_socket;
  if (osc_cues) {
    Result<OscCues> opened_socket = OscCues::Open(args.cues);
    if (!opened_socket) return ReportError(opened_socket.error());
    cue_socket.emplace(std::move(*opened_socket));
  } else if (!args.cues.empty()) {
    Result<CueLines> opened_cues = CueLines::Open(args.cues);
    if (!opened_cues) return ReportError(opened_cues.error());
    cue_lines.emplace(std::move(*opened_cues));
  }
  Result<std::unique_ptr<LiveInput>> opened = OpenInput(args);
  if (!opened) return ReportError(opened.error());
  LiveInput& input = **opened;
  SetSubject(input.name());
  Result<synthesis::StreamSynthesizer> synth =
      synthesis::StreamSynthesizer::Create(*db, input.sample_rate(), params, live_params);
  if (!synth) return ReportError(synth.error().InFile(input.name()));

  live::SenderOptions sender_options;
  std::vector<std::string> listening;
  sender_options.on_listening = [&listening](const std::string& address) {
    listening.push_back(address);
  };
  Result<live::SenderSet> senders = live::SenderSet::Open(urls, sender_options);
  if (!senders) return ReportError(senders.error());
  if (!args.quiet) {
    for (const std::string& address : listening) {
      std::cerr << "headmotion: live: listening on " << address << "\n";
    }
    if (cue_socket) {
      std::cerr << "headmotion: live: cues on " << cue_socket->address() << "\n";
    }
    std::cerr << "headmotion: live: " << EscapeForTerminal(input.name()) << " at "
              << FormatDouble(input.sample_rate(), 6) << " Hz, lookahead "
              << FormatDouble(synth->lookahead_s(), 4) << " s, latency "
              << FormatDouble(synth->latency_s(), 4) << " s\n";
  }

  // The poses go out as they become final; the whole track is kept only for -o.
  const bool keep = !args.output.empty();
  std::vector<synthesis::StreamPose> fresh, all;
  auto deliver = [&] {
    fresh.clear();
    synth->Pull(fresh);
    for (const synthesis::StreamPose& p : fresh) senders->Send(ToLivePose(p));
    if (keep) all.insert(all.end(), fresh.begin(), fresh.end());
  };
  auto fail = [&](const Error& error) {
    RestoreSignalHandlers();
    senders->Close();
    return ReportError(error);
  };

  // The cue lines or OSC messages that have arrived, pushed before the audio that follows them.
  // A bad line of a file or FIFO ends the session; a bad OSC message, or a cue of one that the
  // synthesiser refuses, is a warning and ignored (anyone on the port may send).
  std::vector<synthesis::Cue> cues;
  std::vector<Error> rejected;
  IgnoredCues ignored(args.quiet);
  int64_t osc_taken = 0;
  auto take_cues = [&](bool at_end) -> Status {
    if (cue_socket) {
      cues.clear();
      rejected.clear();
      const double now_s = static_cast<double>(synth->stats().samples) / input.sample_rate();
      cue_socket->Poll(now_s, cues, rejected);
      for (const Error& e : rejected) ignored.Add(e);
      for (const synthesis::Cue& c : cues) {
        if (Status ok = synth->PushCue(c); !ok) {
          ignored.Add(ok.error().InFile(cue_socket->address()));
        } else {
          ++osc_taken;
        }
      }
      return Status::Ok();
    }
    if (!cue_lines) return Status::Ok();
    cues.clear();
    HM_RETURN_IF_ERROR(cue_lines->Poll(cues, at_end));
    for (const synthesis::Cue& c : cues) {
      if (Status ok = synth->PushCue(c); !ok) return ok.error().InFile(args.cues);
    }
    return Status::Ok();
  };

  InstallStopHandler();
  std::vector<float> block;
  if (Status ok = take_cues(false); !ok) return fail(ok.error());
  for (;;) {
    Result<bool> more = input.Read(block);
    if (!more) return fail(more.error());
    if (!*more) break;
    if (Status ok = take_cues(false); !ok) return fail(ok.error());
    if (Status ok = synth->Push(block); !ok) return fail(ok.error().InFile(input.name()));
    deliver();
  }
  const bool stopped = StopRequested();
  if (synth->stats().samples == 0 && !stopped) {
    return fail(MakeError(ErrorCode::kData, input.name(), "", "the input holds no audio"));
  }
  if (synth->stats().samples > 0) {
    if (Status ok = take_cues(true); !ok) return fail(ok.error());
    if (Status ok = synth->Finish(); !ok) return fail(ok.error().InFile(input.name()));
    deliver();
  }
  // From here on SIGINT / SIGTERM end the process again, removing the temporary of -o.
  RestoreSignalHandlers();
  const std::vector<live::SenderStats> stats = senders->Close();
  if (!args.quiet) {
    for (const std::string& w : input.warnings()) ReportWarning(w);
  }

  if (keep && !all.empty()) {
    motion::HeadTrack track =
        synthesis::PosesToTrack(all, params.output.fps, params.output.translation);
    synthesis::AddNeckOffset(track, *export_options);
    Result<motion::OutputFormat> format = motion::OutputFormatFromPath(args.output);
    if (Status ok = motion::WriteHeadTrack(track, args.output, *format, *export_options); !ok) {
      return ReportError(ok.error());
    }
  }
  if (!args.quiet) {
    const synthesis::StreamStats s = synth->stats();
    std::cerr << "headmotion: live: " << s.poses << " poses, "
              << FormatDouble(static_cast<double>(s.samples) / input.sample_rate(), 6) << " s of "
              << EscapeForTerminal(input.name()) << (stopped ? ", stopped by a signal" : "")
              << (keep && all.empty() ? "; nothing heard, -o not written" : "") << "\n";
    if (cue_socket) {
      std::cerr << "headmotion: live: " << cue_socket->address() << ": cues " << osc_taken
                << ", ignored " << ignored.count() << "\n";
    }
    PrintStats(stats);
  }
  return 0;
}

// A function rather than a lambda in the macro: the lambda's commas would split its arguments.
CommandRunner SetUpLive(CLI::App& app) {
  auto args = std::make_shared<LiveArgs>();
  auto* sub = app.add_subcommand(
      "live",
      "Head motion for speech as it arrives (standard input, a file, a microphone), "
      "streamed to avatar apps or as JSON lines");
  sub->add_option("audio", args->input,
                  "An audio file, or - for raw mono PCM on standard input (--rate, "
                  "--sample-format)");
  sub->add_option("--rate", args->rate,
                  "Sample rate (Hz) of standard input (default 16000); a file is resampled to "
                  "it, the microphone records at it (default: the file's, the device's)")
      ->check(Number(1000, 384000));
  auto* format = sub->add_option("--sample-format", args->sample_format,
                                 "Encoding of standard input: s16le or f32le")
                     ->check(CLI::IsMember({"s16le", "f32le"}))
                     ->capture_default_str();
  sub->add_option("--lookahead", args->lookahead_s,
                  "Audio (s) a pose may wait for before it is final (default " +
                      FormatDouble(synthesis::LiveParams{}.lookahead_s) + ")")
      ->check(Number(0, 2));
  sub->add_flag("--realtime", args->realtime,
                "Read a file at its own speed, as if it were being spoken (default: as fast as "
                "it decodes)");
  auto* mic = sub->add_option("--mic", args->mic_device,
                              "Record from a microphone (PortAudio): an input device's index or "
                              "part of its name; none: the default input device")
                  ->expected(0, 1);
  sub->add_flag("--list-devices", args->list_devices,
                "List the audio input devices (index, name, default rate, input channels)");
  sub->add_option("-o,--output", args->output,
                  "At the end, write the whole track here (.bvh, .csv, .json, .gltf, .glb), "
                  "atomically");
  sub->add_option("--send", args->send,
                  "Receiver URL, repeatable (as headmotion play: vmc://, osc://, opentrack://, "
                  "livelink://, ws://, jsonl:-, jsonl:FILE). Default: jsonl:- (stdout)")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  sub->add_option("--db", args->database, "Motion database (default: the built-in one)");
  sub->add_option("--fps", args->params.fps, "Output frame rate")
      ->check(Number(1, 1000))
      ->capture_default_str();
  sub->add_option("--seed", args->params.seed,
                  "0: the best path; other values: other plausible motion")
      ->check(Unsigned64())
      ->capture_default_str();
  sub->add_option("--intensity", args->params.intensity, "Scale the motion around the neutral pose")
      ->check(Number(0, 10))
      ->capture_default_str();
  AddDirectionOptions(sub, &args->direction);
  sub->add_option("--cues", args->cues,
                  "Cues as JSON lines (one {time_s, kind, ...} object per line, "
                  "docs/formats/cues.md) from a file or a FIFO, or as OSC messages on "
                  "osc://[HOST]:PORT (UDP, HOST default 127.0.0.1; /headmotion/cue/nod ...), "
                  "read as they arrive; each acts within the lookahead");
  AddExportOptions(sub, &args->export_args);
  sub->add_flag("-q,--quiet", args->quiet, "Print nothing but errors on stderr");
  sub->footer(
      "Poses are sent as they become final, lookahead plus the pitch tracker's delay after "
      "the audio they belong to. SIGINT / SIGTERM (or a closed standard output) end the input: "
      "the stream is finished, -o "
      "written and the senders closed (exit 0). Schema and details: docs/live.md.");
  return [args, mic, format] {
    args->mic = mic->count() > 0;
    args->sample_format_given = format->count() > 0;
    return Run(*args);
  };
}

}  // namespace
}  // namespace headmotion::cli

HM_REGISTER_COMMAND(live, headmotion::cli::SetUpLive);
