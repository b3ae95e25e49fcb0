// Fuzzes the C3D reader and the head-pose import on arbitrary bytes: any input must give a
// C3dFile or a located Error, never a crash, a hang or an out-of-bounds read.
#include <cstddef>
#include <cstdint>
#include <string>

#include "headmotion/motion/formats/c3d/c3d.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace headmotion::motion;
  const std::string bytes(data, data + size);
  C3dReadOptions options;
  options.read_analog = true;
  headmotion::Result<C3dFile> file = ParseC3d(bytes, "fuzz.c3d", options);
  if (!file) return 0;
  for (const C3dParameter& p : file->parameters) (void)p.Strings();
  headmotion::Result<HeadTrack> track = HeadTrackFromC3d(*file, "fuzz.c3d", ImportOptions{});
  if (track) (void)Validate(*track);
  return 0;
}
