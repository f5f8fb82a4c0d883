// The library's front door: routes an extraction to the device that runs it.
#include <vkiso/vkiso.hpp>

#include <gpu/context.hpp>
#include <gpu/extractor.hpp>
#include <reference/reference.hpp>

#include <chrono>

namespace vkiso {

namespace {
// How `--json` names the device: what one would pass to --device to get it.
std::string gpu_device_label(const gpu::DeviceInfo& info) {
    return info.lavapipe ? "lavapipe" : "gpu:" + std::to_string(info.gpu_ordinal) + " (" + info.name + ")";
}
}  // namespace

Mesh extract(const Volume& volume, const ExtractOptions& options, ExtractInfo* info) {
    const auto start = std::chrono::steady_clock::now();
    Mesh mesh;
    std::string device = options.device;
    if (options.device == "cpu") {
        mesh = reference::extract(volume, options.iso, options.method);
    } else {
        volume.validate();  // before paying for a device
        gpu::Context context(gpu::ContextOptions{options.device, false});
        gpu::Extractor extractor(context);
        mesh = extractor.extract(volume, options.iso, options.method);
        device = gpu_device_label(context.info());
    }
    if (options.drop_degenerate) mesh = drop_degenerate(mesh);
    if (info) {
        info->device = device;
        info->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    }
    return mesh;
}

}  // namespace vkiso
