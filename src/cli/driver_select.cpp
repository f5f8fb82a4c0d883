#include "driver_select.hpp"

#include <core/device.hpp>
#include <vkiso/vkiso.hpp>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <system_error>

namespace vkiso::cli {

namespace {

std::vector<std::string> split_paths(const char* value, const char* fallback) {
    std::vector<std::string> out;
    std::stringstream in(value && *value ? value : fallback);
    for (std::string part; std::getline(in, part, ':');)
        if (!part.empty()) out.push_back(part);
    return out;
}

bool holds_lavapipe_manifest(const std::string& dir) {
    std::error_code ec;
    for (std::filesystem::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
        const std::string name = it->path().filename().string();
        if (name.rfind(kLavapipeManifest, 0) == 0 && name.size() > 5 && name.compare(name.size() - 5, 5, ".json") == 0)
            return true;
    }
    return false;
}

}  // namespace

std::vector<std::string> driver_manifest_dirs(const Getenv& env) {
    const char* home = env("HOME");
    const std::string home_dir = home && *home ? home : "";
    std::vector<std::string> roots;
    if (const char* c = env("XDG_CONFIG_HOME"); c && *c) roots.push_back(c);
    else if (!home_dir.empty()) roots.push_back(home_dir + "/.config");
    for (const std::string& d : split_paths(env("XDG_CONFIG_DIRS"), "/etc/xdg")) roots.push_back(d);
    roots.push_back("/etc");
    if (const char* d = env("XDG_DATA_HOME"); d && *d) roots.push_back(d);
    else if (!home_dir.empty()) roots.push_back(home_dir + "/.local/share");
    for (const std::string& d : split_paths(env("XDG_DATA_DIRS"), "/usr/local/share:/usr/share")) roots.push_back(d);
    for (std::string& r : roots) r += "/vulkan/icd.d";
    return roots;
}

std::optional<std::string> drivers_for(const std::vector<std::string>& devices, const Getenv& env,
                                       const std::vector<std::string>& dirs) {
    bool lavapipe = false;
    for (const std::string& d : devices) {
        DeviceSpec spec;
        try {
            spec = parse_device(d);
        } catch (const Error&) {
            return std::nullopt;  // refused where it is used, with parse_device's message
        }
        if (!spec.vulkan()) continue;
        if (spec.kind != DeviceSpec::Kind::lavapipe) return std::nullopt;  // a GPU, or auto: every driver
        lavapipe = true;
    }
    if (!lavapipe) return std::nullopt;
    for (const char* chosen : {kDriversSelect, "VK_DRIVER_FILES", "VK_ICD_FILENAMES", "VK_ADD_DRIVER_FILES"})
        if (const char* v = env(chosen); v && *v) return std::nullopt;
    // Where the loader would find no lavapipe by that name, filtering would
    // leave it none: the tool then runs as it did.
    if (std::none_of(dirs.begin(), dirs.end(), holds_lavapipe_manifest)) return std::nullopt;
    return std::string(kLavapipeManifest) + "*";
}

void load_only_drivers_for(const std::vector<std::string>& devices) {
#if defined(__linux__)
    const Getenv env = [](const char* name) { return static_cast<const char*>(std::getenv(name)); };
    if (const auto value = drivers_for(devices, env, driver_manifest_dirs(env)))
        setenv(kDriversSelect, value->c_str(), 0);
#else
    (void)devices;
#endif
}

}  // namespace vkiso::cli
