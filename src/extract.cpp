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

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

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

// Building pipelines compiles shaders on the host (all of it on lavapipe),
// and reading a volume may have freed buffers too: glibc keeps what was
// freed, so hand it back before the next large allocation (on ch2, 16 MiB
// less at the peak).
void trim_heap() {
#if defined(__GLIBC__)
    malloc_trim(0);
#endif
}

// The cheap checks of a request, before any device work.
void check_request(const VolumeView& volume, const ExtractOptions& options) {
    validate_iso(options.iso);
    require_extraction_memory({volume.nx, volume.ny, volume.nz}, "volume", sample_size(volume.type));
    if (options.plane_offsets && options.drop_degenerate)
        throw Error("extract: plane offsets describe the mesh as extracted; drop_degenerate would renumber it");
}

}  // namespace

struct Device::State {
    bool oracle = false;
    std::string label, fallback;
    double setup_seconds = 0;
    // The extractor refers to the context: declared after it, destroyed first.
    std::unique_ptr<gpu::Context> context;
    std::unique_ptr<gpu::Extractor> extractor;
};

Device::Device(const std::string& device) : state_(std::make_unique<State>()) {
    const auto start = Clock::now();
    State& s = *state_;
    s.oracle = device == "reference";
    if (device != "cpu" && !s.oracle) s.context = make_context(device, s.fallback);
    if (s.context) s.extractor = std::make_unique<gpu::Extractor>(*s.context);
    s.label = s.context ? gpu::device_label(s.context->info()) : s.oracle ? "reference" : "cpu";
    s.setup_seconds = seconds_since(start);
}

Device::~Device() = default;
Device::Device(Device&&) noexcept = default;
Device& Device::operator=(Device&&) noexcept = default;

const std::string& Device::label() const { return state_->label; }
const std::string& Device::fallback() const { return state_->fallback; }

void Device::prepare(Method method, SampleType type) {
    State& s = *state_;
    if (!s.extractor) return;
    const auto start = Clock::now();
    const std::size_t built = s.extractor->pipelines_built();
    s.extractor->prepare(method, type);
    if (s.extractor->pipelines_built() != built) trim_heap();
    s.setup_seconds += seconds_since(start);
}

Mesh Device::extract(const VolumeView& volume, const ExtractOptions& options, ExtractInfo* info) {
    check_request(volume, options);
    State& s = *state_;
    // Set-up (the method's pipelines, where not prepared yet) is timed apart
    // from the extraction, so a cold start and the work itself can be read apart.
    if (s.extractor) {
        prepare(options.method, volume.type);
        trim_heap();
    }
    const auto ready = Clock::now();
    gpu::PassTimes gpu_passes;
    cpu::PassSeconds cpu_passes;
    std::vector<PlaneOffset> plane_offsets;
    std::vector<PlaneOffset>* planes = options.plane_offsets ? &plane_offsets : nullptr;
    Mesh mesh = s.extractor ? s.extractor->extract(volume, options.iso, options.method, &gpu_passes, planes)
                : s.oracle  ? reference::extract(volume, options.iso, options.method, nullptr, planes)
                            : cpu::extract(volume, options.iso, options.method, 0, &cpu_passes, planes);
    if (options.drop_degenerate) mesh = drop_degenerate(mesh);
    if (info) {
        info->device = s.label;
        info->fallback = s.fallback;
        info->notes.clear();
        if (s.extractor && !s.extractor->pipeline_cache_note().empty())
            info->notes.push_back(s.extractor->pipeline_cache_note());
        info->plane_offsets = std::move(plane_offsets);
        info->setup_seconds = s.setup_seconds;
        info->seconds = seconds_since(ready);
        const gpu::PassTimes& g = gpu_passes;
        info->passes.clear();
        if (s.extractor)
            info->passes = {{"upload", g.upload_s},     {"ranges", g.ranges_s}, {"select", g.select_s},
                            {"classify", g.classify_s}, {"scan", g.scan_s},     {"generate", g.generate_s},
                            {"readback", g.readback_s}};
        else if (!s.oracle)
            info->passes = {{"bits", cpu_passes.bits}, {"classify", cpu_passes.classify}, {"generate", cpu_passes.generate}};
    }
    return mesh;
}

Mesh extract(const VolumeView& volume, const ExtractOptions& options, ExtractInfo* info) {
    check_request(volume, options);  // before a Vulkan context is made for nothing
    Device device(options.device);
    return device.extract(volume, options, info);
}

}  // namespace vkiso
