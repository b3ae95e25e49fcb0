// Leak-check exceptions for the sanitizer builds of the tests that draw, which draw text with
// cairo: fontconfig keeps its configuration and font patterns in process-wide caches that it
// never frees (the CLI has the same exceptions, apps/headmotion/sanitizer_options.cc).
// Include in exactly one source file of a test executable.
#pragma once

#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#define HEADMOTION_TEST_ASAN 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__)
#define HEADMOTION_TEST_ASAN 1
#endif

#ifdef HEADMOTION_TEST_ASAN
extern "C" const char* __lsan_default_suppressions();
extern "C" const char* __lsan_default_suppressions() { return "leak:libfontconfig.so\n"; }
extern "C" const char* __lsan_default_options();
extern "C" const char* __lsan_default_options() { return "print_suppressions=0"; }
#endif
