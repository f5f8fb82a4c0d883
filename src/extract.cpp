// The library's front door: routes an extraction to the device that runs it.
#include <vkiso/vkiso.hpp>

#include <core/sizes.hpp>
#include <cpu/cpu.hpp>
#include <vkiso/gpu.hpp>
#include <reference/reference.hpp>

#include <chrono>
#include <memory>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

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
        extractor->prepare(options.method, volume.type);
#if defined(__GLIBC__)
        // Building the pipelines compiled shaders on the host (all of it on
        // lavapipe), and reading the volume may have freed buffers too: glibc
        // keeps what was freed, so hand it back before the extraction's
        // buffers are made (on ch2, 16 MiB less at the peak).
        malloc_trim(0);
#endif
    }
    const auto ready = Clock::now();
    gpu::PassTimes gpu_passes;
    cpu::PassSeconds cpu_passes;
    if (options.plane_offsets && options.drop_degenerate)
        throw Error("extract: plane offsets describe the mesh as extracted; drop_degenerate would renumber it");
    std::vector<PlaneOffset> plane_offsets;
    std::vector<PlaneOffset>* planes = options.plane_offsets ? &plane_offsets : nullptr;
    Mesh mesh = extractor ? extractor->extract(volume, options.iso, options.method, &gpu_passes, planes)
                : oracle  ? reference::extract(volume, options.iso, options.method, nullptr, planes)
                          : cpu::extract(volume, options.iso, options.method, 0, &cpu_passes, planes);
    if (options.drop_degenerate) mesh = drop_degenerate(mesh);
    if (info) {
        info->device = context ? gpu::device_label(context->info()) : oracle ? "reference" : "cpu";
        info->fallback = fallback;
        info->plane_offsets = std::move(plane_offsets);
        info->setup_seconds = std::chrono::duration<double>(ready - start).count();
        info->seconds = std::chrono::duration<double>(Clock::now() - ready).count();
        const gpu::PassTimes& g = gpu_passes;
        if (extractor)
            info->passes = {{"upload", g.upload_s},     {"ranges", g.ranges_s}, {"select", g.select_s},
                            {"classify", g.classify_s}, {"scan", g.scan_s},     {"generate", g.generate_s},
                            {"readback", g.readback_s}};
        else if (!oracle)
            info->passes = {{"bits", cpu_passes.bits}, {"classify", cpu_passes.classify}, {"generate", cpu_passes.generate}};
    }
    return mesh;
}

}  // namespace vkiso
