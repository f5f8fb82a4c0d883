// The tool loads only the Vulkan driver its devices need. The loader opens
// every driver it finds when the instance is made: where lavapipe alone is
// asked for, the drivers of absent GPUs (on Debian radeon, intel and
// intel_hasvk, and their libraries) are 5-6 MiB of the tool's peak memory
// and part of its set-up (docs/performance.md, "Memory"), and on a machine
// with a real GPU its driver is larger still. The loader's own filter,
// VK_LOADER_DRIVERS_SELECT (loader 1.3.234 on; older loaders ignore it),
// matches manifest file names; Mesa names lavapipe's lvp_icd.<arch>.json.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace vkiso::cli {

constexpr const char* kDriversSelect = "VK_LOADER_DRIVERS_SELECT";
constexpr const char* kLavapipeManifest = "lvp_icd.";  // how lavapipe's manifest's name starts

using Getenv = std::function<const char*(const char*)>;

// The directories the loader searches for driver manifests on Linux, in its
// order (XDG config and data directories, /etc), from `env`.
std::vector<std::string> driver_manifest_dirs(const Getenv& env);

// The value for VK_LOADER_DRIVERS_SELECT that loads lavapipe alone, where
// `devices` names only lavapipe among the Vulkan devices (cpu and reference
// use none), the caller has not chosen drivers themselves (that variable,
// VK_DRIVER_FILES, VK_ICD_FILENAMES or VK_ADD_DRIVER_FILES), and a lavapipe
// manifest lies in `dirs`; else nothing, and the loader loads what it would.
std::optional<std::string> drivers_for(const std::vector<std::string>& devices, const Getenv& env,
                                       const std::vector<std::string>& dirs);

// Sets VK_LOADER_DRIVERS_SELECT as drivers_for says (on Linux, whose
// loader's directories driver_manifest_dirs knows), before this process
// makes its first Vulkan instance.
void load_only_drivers_for(const std::vector<std::string>& devices);

}  // namespace vkiso::cli
