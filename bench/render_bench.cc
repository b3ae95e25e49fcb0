// Frames per second of the ball-head renderer for a 640x480 video frame: one panel, and three
// panels side by side in the same frame, each with labels, the angle readout and the time stamp
// (everything but the encoding). The poses sweep yaw, pitch, roll and translation over a few
// seconds of motion so that the head's screen area varies as in real takes.
//
//   build/release/bench/render_bench            (items_per_second = frames per second)
//   taskset -c 0 build/release/bench/render_bench
#include <benchmark/benchmark.h>

#include <cmath>
#include <string>
#include <vector>

#include "headmotion/motion/head_track.h"
#include "headmotion/render/ball_head.h"
#include "headmotion/render/frame_layout.h"

namespace {

using headmotion::render::FrameRenderer;
using headmotion::render::HeadPose;
using headmotion::render::Image;

HeadPose PoseAt(int frame, double phase) {
  const double t = frame / 30.0 + phase;
  HeadPose pose;
  headmotion::motion::YawPitchRoll a;
  a.yaw = 0.45 * std::sin(0.9 * t);
  a.pitch = 0.25 * std::sin(1.7 * t + 0.5);
  a.roll = 0.15 * std::sin(1.1 * t + 1.0);
  pose.rotation = headmotion::motion::FromYawPitchRoll(a);
  pose.translation_m =
      Eigen::Vector3d(0.03 * std::sin(0.7 * t), 0.02 * std::sin(1.3 * t), 0.04 * std::sin(0.5 * t));
  return pose;
}

void BM_RenderFrame(benchmark::State& state) {
  const int panels = static_cast<int>(state.range(0));
  std::vector<std::string> labels;
  for (int i = 0; i < panels; ++i) labels.push_back("track " + std::to_string(i + 1));
  auto frames = FrameRenderer::Create(640, 480, labels, {});
  if (!frames) {
    state.SkipWithError(frames.error().ToString().c_str());
    return;
  }
  Image image(640, 480);
  std::vector<HeadPose> poses(static_cast<size_t>(panels));
  int frame = 0;
  for (auto _ : state) {
    for (int i = 0; i < panels; ++i) poses[static_cast<size_t>(i)] = PoseAt(frame, 2.0 * i);
    frames->Render(poses, frame / 30.0, &image);
    benchmark::DoNotOptimize(image.rgb.data());
    ++frame;
  }
  state.SetItemsProcessed(state.iterations());
  state.SetLabel(std::to_string(panels) + " panel(s) in 640x480");
}
BENCHMARK(BM_RenderFrame)->Arg(1)->Arg(3)->Unit(benchmark::kMillisecond);

// The ball head alone in one 640x480 panel, without text.
void BM_BallHead(benchmark::State& state) {
  headmotion::render::BallHeadOptions options;
  options.antialias = state.range(0) != 0;
  headmotion::render::BallHeadRenderer renderer(640, 480, options);
  Image image(640, 480);
  int frame = 0;
  for (auto _ : state) {
    renderer.Render(PoseAt(frame++, 0.0), &image, 0, 0);
    benchmark::DoNotOptimize(image.rgb.data());
  }
  state.SetItemsProcessed(state.iterations());
  state.SetLabel(options.antialias ? "2x2 at edges" : "no antialiasing");
}
BENCHMARK(BM_BallHead)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
