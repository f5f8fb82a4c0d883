// The library's front door: routes an extraction to the device that runs it.
#include <vkiso/vkiso.hpp>

#include <reference/reference.hpp>

#include <chrono>

namespace vkiso {

Mesh extract(const Volume& volume, const ExtractOptions& options, ExtractInfo* info) {
    const auto start = std::chrono::steady_clock::now();
    Mesh mesh;
    if (options.device == "cpu") {
        mesh = reference::extract(volume, options.iso, options.method);
    } else {
        throw Error("unknown device '" + options.device + "'; expected cpu");
    }
    if (options.drop_degenerate) mesh = drop_degenerate(mesh);
    if (info) {
        info->device = options.device;
        info->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    }
    return mesh;
}

}  // namespace vkiso
