// The one translation unit that compiles tinygltf's implementation (see gltf_internal.h).
#define TINYGLTF_IMPLEMENTATION
#include "motion/gltf_internal.h"
