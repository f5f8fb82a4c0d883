// The environment of a test executable that runs lavapipe, set before its
// first Vulkan context. Include it from exactly one source file of the
// executable (it defines the sanitizer hook).
#pragma once

#include <cstdlib>
#include <filesystem>

// Leak detection off for these executables only: the Vulkan loader and Mesa
// keep allocations alive past exit that LeakSanitizer would report.
extern "C" const char* __asan_default_options() { return "detect_leaks=0"; }

namespace vkiso::test {
namespace {

// Validation on for every context the tests make, and for the command lines
// they run (ctest gives a test one environment variable only); the command
// lines run lavapipe too, so leak detection is off for them as well.
const bool kValidation = ::setenv("VKISO_VALIDATION", "1", 0) == 0 && ::setenv("ASAN_OPTIONS", "detect_leaks=0", 0) == 0;
// Pipeline caches in a scratch directory, not the user's.
const bool kCacheDir =
    ::setenv("VKISO_PIPELINE_CACHE", (std::filesystem::temp_directory_path() / "vkiso-test-pipeline-cache").c_str(), 0) == 0;

}  // namespace
}  // namespace vkiso::test
