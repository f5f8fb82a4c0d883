// The library's front door: routes an extraction to the device that runs it.
#include <vkiso/vkiso.hpp>

#include <cpu/cpu.hpp>
#include <gpu/context.hpp>
#include <gpu/extractor.hpp>
#include <reference/reference.hpp>

#include <chrono>
#include <memory>

namespace vkiso {

namespace {

// A Vulkan context for `device`; for "auto", none (and why) where the machine
// has no Vulkan driver or device, so the caller falls back to the CPU.
std::unique_ptr<gpu::Context> make_context(const std::string& device, std::string& fallback) {
    if (device != "auto") return std::make_unique<gpu::Context>(gpu::ContextOptions{device});
    try {
        return std::make_unique<gpu::Context>(gpu::ContextOptions{device});
    } catch (const Error& e) {
        fallback = e.what();
        return nullptr;
    }
}

}  // namespace

Mesh extract(const Volume& volume, const ExtractOptions& options, ExtractInfo* info) {
    const auto start = std::chrono::steady_clock::now();
    Mesh mesh;
    std::string device = options.device, fallback;
    std::unique_ptr<gpu::Context> context;
    const bool oracle = options.device == "reference";
    if (options.device != "cpu" && !oracle) context = make_context(options.device, fallback);
    if (!context) {
        if (!fallback.empty()) volume.validate();  // a bad volume is the error, not the missing driver
        mesh = oracle ? reference::extract(volume, options.iso, options.method) : cpu::extract(volume, options.iso, options.method);
        device = oracle ? "reference" : "cpu";
    } else {
        gpu::Extractor extractor(*context);
        mesh = extractor.extract(volume, options.iso, options.method);
        device = gpu::device_label(context->info());
    }
    if (options.drop_degenerate) mesh = drop_degenerate(mesh);
    if (info) {
        info->device = device;
        info->fallback = fallback;
        info->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    }
    return mesh;
}

}  // namespace vkiso
