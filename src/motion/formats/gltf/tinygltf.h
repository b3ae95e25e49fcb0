// tinygltf as headmotion builds it (Debian's libtinygltf-dev header, compiled here).
//
// - No image decoding or encoding (motion files need none, and image decoders are a large
//   attack surface): TINYGLTF_NO_STB_IMAGE / _WRITE, external images are never opened.
// - The implementation is compiled into headmotion (tinygltf_impl.cc) rather than linked from
//   Debian's libtinygltf.so, so it carries the project's sanitizer and fuzzer instrumentation;
//   its namespace is renamed so that a program also linking libtinygltf sees no clash.
#pragma once

#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#define tinygltf headmotion_tinygltf
#include <tiny_gltf.h>
