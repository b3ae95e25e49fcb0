// headmotion live: plays a head track to senders in real time.
//
//   std::atomic<bool> stop{false};                 // set from a SIGINT handler
//   live::PlayOptions options;  options.speed = 1.0;  options.loop = false;  options.stop = &stop;
//   Result<live::PlayReport> report = live::PlayTrack(track, senders, options);
//
// Frames are paced by a steady clock: frame i of loop k is due at
// start + (k * duration + i / fps) / speed; a late frame is sent at once (never skipped, so a
// receiver sees every pose), frames missing in the track (valid == 0) are not sent.
#pragma once

#include <atomic>
#include <cstdint>

#include "headmotion/core/result.h"
#include "headmotion/live/sender.h"
#include "headmotion/motion/head_track.h"
#include "headmotion/motion/rig.h"

namespace headmotion::live {

struct PlayOptions {
  double speed = 1.0;                       // > 0: 2 plays twice as fast.
  bool loop = false;                        // Repeat until stopped.
  const std::atomic<bool>* stop = nullptr;  // Polled at least every 20 ms while waiting.
  // A target rig and its resolved head and neck (both or neither): every pose also carries
  // the bones' local rotations (Pose::bones), which the jsonl and WebSocket senders send.
  const motion::Rig* rig = nullptr;
  const motion::RetargetSetup* retarget = nullptr;
};

struct PlayReport {
  int64_t poses = 0;     // Poses sent to the set.
  int64_t loops = 0;     // Times the track was started.
  double media_s = 0.0;  // Media time covered.
  bool stopped = false;  // Ended by `stop`, not by the end of the track.
};

// Fails (before sending) on speed <= 0 or not finite, or an invalid track.
Result<PlayReport> PlayTrack(const motion::HeadTrack& track, SenderSet& senders,
                             const PlayOptions& options);

}  // namespace headmotion::live
