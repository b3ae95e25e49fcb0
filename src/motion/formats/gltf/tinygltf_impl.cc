// The one translation unit that compiles tinygltf's implementation (see tinygltf.h).
#define TINYGLTF_IMPLEMENTATION
#include "motion/formats/gltf/tinygltf.h"
