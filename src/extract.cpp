// The library's front door: routes an extraction to the device that runs it.
#include <vkiso/vkiso.hpp>

#include <core/sizes.hpp>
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

Mesh extract(const VolumeView& volume, const ExtractOptions& options, ExtractInfo* info) {
    using Clock = std::chrono::steady_clock;
    const auto start = Clock::now();
    validate_iso(options.iso);
    require_extraction_memory({volume.nx, volume.ny, volume.nz}, "volume", sample_size(volume.type));
    // Set-up (a Vulkan context, the method's pipelines) is timed apart from
    // the extraction, so a cold start and the work itself can be read apart.
    std::string fallback;
    std::unique_ptr<gpu::Context> context;
    std::unique_ptr<gpu::Extractor> extractor;
    const bool oracle = options.device == "reference";
    if (options.device != "cpu" && !oracle) context = make_context(options.device, fallback);
    if (context) {
        extractor = std::make_unique<gpu::Extractor>(*context);
        extractor->prepare(options.method);
    }
    const auto ready = Clock::now();
    gpu::PassTimes pt;
    Mesh mesh = extractor ? extractor->extract(volume, options.iso, options.method, &pt)
                : oracle  ? reference::extract(volume, options.iso, options.method)
                          : cpu::extract(volume, options.iso, options.method);
    if (std::getenv("VKISO_DEBUG_PASSES")) fprintf(stderr, "upload %.4f ranges %.4f select %.4f classify %.4f scan %.4f generate %.4f readback %.4f total %.4f active %llu\n", pt.upload_s, pt.ranges_s, pt.select_s, pt.classify_s, pt.scan_s, pt.generate_s, pt.readback_s, pt.total_s, (unsigned long long)pt.active_points);
    if (options.drop_degenerate) mesh = drop_degenerate(mesh);
    if (info) {
        info->device = context ? gpu::device_label(context->info()) : oracle ? "reference" : "cpu";
        info->fallback = fallback;
        info->setup_seconds = std::chrono::duration<double>(ready - start).count();
        info->seconds = std::chrono::duration<double>(Clock::now() - ready).count();
    }
    return mesh;
}

}  // namespace vkiso
