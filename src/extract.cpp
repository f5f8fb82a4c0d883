// The library's front door: routes an extraction to the device that runs it.
#include <vkiso/vkiso.hpp>

#include <gpu/context.hpp>
#include <gpu/extractor.hpp>
#include <reference/reference.hpp>

#include <chrono>

namespace vkiso {

Mesh extract(const Volume& volume, const ExtractOptions& options, ExtractInfo* info) {
    const auto start = std::chrono::steady_clock::now();
    Mesh mesh;
    std::string device = options.device;
    if (options.device == "cpu") {
        mesh = reference::extract(volume, options.iso, options.method);
    } else {
        gpu::Context context(gpu::ContextOptions{options.device, false});
        gpu::Extractor extractor(context);
        mesh = extractor.extract(volume, options.iso, options.method);
        device = gpu::device_label(context.info());
    }
    if (options.drop_degenerate) mesh = drop_degenerate(mesh);
    if (info) {
        info->device = device;
        info->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    }
    return mesh;
}

}  // namespace vkiso
