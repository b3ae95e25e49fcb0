// Fuzzes the .npy parser and, through an in-memory archive, the .npz reader and the SMPL-X
// importer built on it.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "headmotion/motion/formats/npz/npy.h"
#include "headmotion/motion/formats/npz/smplx.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace headmotion::motion;
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  const NpySource source{"fuzz.npy", ""};
  headmotion::Result<NpyArray> array = ParseNpy(bytes, source);
  if (array) {
    (void)NpyToDoubles(*array, source);
    (void)NpyToString(*array, source);
  }
  headmotion::Result<NpzArchive> npz = NpzArchive::FromBuffer(bytes, "fuzz.npz");
  if (npz) {
    for (const std::string& entry : npz->entries()) (void)npz->Read(entry);
    ImportOptions options;
    (void)ImportSmplxNpz(*npz, options);
    (void)InspectSmplxNpz(*npz, options);
    options.reference = "world";
    (void)ImportSmplxNpz(*npz, options);
  }
  return 0;
}
