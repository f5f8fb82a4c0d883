// The three backends: the reference, the fast CPU path and a Vulkan device
// (gpu::Extractor and gpu::ResidentVolume as they are).
#include "backend.hpp"

#include <cpu/cpu.hpp>
#include <cpu/labels.hpp>
#include <reference/labels.hpp>
#include <reference/reference.hpp>
#include <vkiso/gpu.hpp>

#include <algorithm>
#include <cstring>
#include <optional>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace vkiso::backend {

namespace {

// Building pipelines compiles shaders on the host (all of it on lavapipe),
// and reading a volume may have freed buffers too: glibc keeps what was
// freed, so hand it back before the next large allocation (on ch2, 16 MiB
// less at the peak).
void trim_heap() {
#if defined(__GLIBC__)
    malloc_trim(0);
#endif
}

// A host device's resident volume: the caller's samples (borrowed) or a
// copy of them, which later writes to the caller's do not reach.
struct HostResident : Resident {
    Volume copy;

    HostResident(const VolumeView& volume, bool borrow) {
        volume.validate_shape();  // before a copy reads `bytes()` from `data`
        view_ = volume;
        if (borrow) return;
        copy = Volume::of_type(volume.type, volume.nx, volume.ny, volume.nz);
        std::memcpy(copy.data(), volume.data, volume.bytes());
        view_.data = copy.data();
    }
};

const HostResident& host_resident(const Resident& volume) {
    const auto* r = dynamic_cast<const HostResident*>(&volume);
    if (!r) throw Error("extract: the resident volume was uploaded to another device");
    return *r;
}

class ReferenceBackend final : public Backend {
public:
    ReferenceBackend() { label_ = "reference"; }

    Mesh extract(const VolumeView& volume, float iso, Method method, Report* report, std::vector<PlaneOffset>* planes,
                 std::uint64_t mesh_limit) override {
        reference::PassSeconds s;
        std::vector<PlaneOffset> counted;
        Mesh mesh = reference::extract(volume, iso, method, report ? &s : nullptr, planes || mesh_limit ? &counted : nullptr);
        // The oracle counts as it makes the mesh: the limit is checked after.
        if (mesh_limit && mesh_bytes(mesh.vertex_count(), mesh.triangle_count()) > mesh_limit)
            throw MeshOverLimit("the mesh of " + std::to_string(mesh_bytes(mesh.vertex_count(), mesh.triangle_count())) +
                                    " bytes passes its limit of " + std::to_string(mesh_limit),
                                std::move(counted));
        if (planes) *planes = std::move(counted);
        if (report) *report = {{{"vertices", s.vertices}, {"triangles", s.triangles}}, {}};
        return mesh;
    }
    // Nothing to keep but the samples: the oracle reads them all every time.
    std::unique_ptr<Resident> upload(const VolumeView& volume, bool borrow) override {
        volume.validate();  // now, as a GPU upload does, not at the first extraction
        return std::make_unique<HostResident>(volume, borrow);
    }
    Mesh extract(const Resident& volume, float iso, Method method, Report* report,
                 std::vector<PlaneOffset>* planes) override {
        return extract(host_resident(volume).view(), iso, method, report, planes, 0);
    }
    std::vector<Mesh> extract_labels(const VolumeView& volume, std::span<const float>, std::span<const float> labels,
                                     bool shared_faces, Report* report) override {
        if (report) *report = {};
        return reference::extract_labels(volume, labels, shared_faces);
    }
};

// The fast CPU path's resident volume: cpu::ResidentVolume over the samples.
struct CpuResident : HostResident {
    cpu::ResidentVolume ranges;  // declared after the copy it reads
    CpuResident(const VolumeView& volume, bool borrow) : HostResident(volume, borrow), ranges(view_) {}
};

Report cpu_report(const cpu::PassSeconds& s) {
    return {{{"bits", s.bits}, {"classify", s.classify}, {"generate", s.generate}}, {}};
}

class CpuBackend final : public Backend {
public:
    explicit CpuBackend(unsigned threads) : threads_(threads), extractor_(threads) { label_ = "cpu"; }

    Mesh extract(const VolumeView& volume, float iso, Method method, Report* report, std::vector<PlaneOffset>* planes,
                 std::uint64_t mesh_limit) override {
        cpu::PassSeconds s;
        Mesh mesh = extractor_.extract(volume, iso, method, report ? &s : nullptr, planes, mesh_limit);
        if (report) *report = cpu_report(s);
        return mesh;
    }
    std::unique_ptr<Resident> upload(const VolumeView& volume, bool borrow) override {
        return std::make_unique<CpuResident>(volume, borrow);  // validates as it builds the ranges
    }
    Mesh extract(const Resident& volume, float iso, Method method, Report* report,
                 std::vector<PlaneOffset>* planes) override {
        const auto* r = dynamic_cast<const CpuResident*>(&volume);
        if (!r) throw Error("extract: the resident volume was uploaded to another device");
        // The resident path counts no planes: those come from a cold
        // extraction of the same samples (the same mesh, byte for byte).
        if (planes) return extract(r->view(), iso, method, report, planes, 0);
        cpu::PassSeconds s;
        Mesh mesh = r->ranges.extract(iso, method, threads_, report ? &s : nullptr);
        if (report) *report = cpu_report(s);
        return mesh;
    }
    std::vector<Mesh> extract_labels(const VolumeView& volume, std::span<const float> values, std::span<const float> labels,
                                     bool shared_faces, Report* report) override {
        cpu::LabelCounts c;
        std::vector<Mesh> meshes = cpu::extract_labels(volume, values, labels, shared_faces, threads_, &c);
        if (report)
            *report = {{},
                       {{"cells_two_values", c.cells_two_values},
                        {"cells_three_values", c.cells_three_values},
                        {"label_cells_loops", c.label_cells_loops},
                        {"label_cells_lower_face", c.label_cells_lower_face}}};
        return meshes;
    }

private:
    unsigned threads_;
    cpu::Extractor extractor_;  // its threads and working arrays, for every cold extraction here
};

// `part`'s passes and counts added to `sum`'s, by name.
void add_report(Report& sum, const Report& part) {
    for (const auto& [name, seconds] : part.passes) {
        auto it = std::find_if(sum.passes.begin(), sum.passes.end(), [&](const auto& p) { return p.first == name; });
        if (it == sum.passes.end()) sum.passes.emplace_back(name, seconds);
        else it->second += seconds;
    }
    for (const auto& [name, count] : part.counts) {
        auto it = std::find_if(sum.counts.begin(), sum.counts.end(), [&](const auto& p) { return p.first == name; });
        if (it == sum.counts.end()) sum.counts.emplace_back(name, count);
        else it->second += count;
    }
}

struct GpuResident : Resident {
    gpu::ResidentVolume volume;
    const gpu::Extractor* owner = nullptr;

    GpuResident(const VolumeView& shape, gpu::ResidentVolume uploaded, const gpu::Extractor* by)
        : volume(std::move(uploaded)), owner(by) {
        view_ = shape;
        view_.data = nullptr;  // the samples are in device memory
    }
    std::uint64_t device_bytes() const override { return volume.device_bytes(); }
};

class GpuBackend final : public Backend {
public:
    explicit GpuBackend(std::unique_ptr<gpu::Context> context)
        : context_(std::move(context)), extractor_(std::make_unique<gpu::Extractor>(*context_)) {
        label_ = gpu::device_label(context_->info());
    }

    void prepare(Method method, SampleType type) override {
        const std::size_t built = extractor_->pipelines_built();
        extractor_->prepare(method, type);
        if (extractor_->pipelines_built() != built) trim_heap();
    }
    // The first extraction starts from a trimmed heap (what reading the
    // volume freed goes back first); later ones do not trim again: what an
    // extraction freed is what the next one reuses, where fresh pages would
    // each cost a fault (1.5 ms of lavapipe's 16 ms on the sparse 256^3
    // sphere, 6 of 29 with ccl).
    void make_ready(Method method, SampleType type) override {
        prepare(method, type);
        if (!extracted_) trim_heap();
        extracted_ = true;
    }
    Mesh extract(const VolumeView& volume, float iso, Method method, Report* report, std::vector<PlaneOffset>* planes,
                 std::uint64_t mesh_limit) override {
        return extractor_->extract(volume, iso, method, report, planes, mesh_limit);
    }
    bool smooths() const override { return context_->info().float64; }
    Mesh extract_smoothed(const VolumeView& volume, float iso, Method method, const TaubinOptions& options,
                          const GridFaces* faces) override {
        if (!smooths()) return Backend::extract_smoothed(volume, iso, method, options, faces);
        const gpu::ResidentVolume resident = extractor_->upload(volume);
        return extractor_->extract_smoothed(resident, iso, method, options, faces);
    }
    Mesh extract_smoothed(const VolumeView& volume, float iso, Method method, const SincOptions& options,
                          const GridFaces* faces) override {
        if (!smooths()) return Backend::extract_smoothed(volume, iso, method, options, faces);
        const gpu::ResidentVolume resident = extractor_->upload(volume);
        return extractor_->extract_smoothed(resident, iso, method, options, faces);
    }
    std::unique_ptr<Resident> upload(const VolumeView& volume, bool) override {
        return std::make_unique<GpuResident>(volume, extractor_->upload(volume), extractor_.get());
    }
    Mesh extract(const Resident& volume, float iso, Method method, Report* report,
                 std::vector<PlaneOffset>* planes) override {
        const auto* r = dynamic_cast<const GpuResident*>(&volume);
        if (!r || r->owner != extractor_.get()) throw Error("extract: the resident volume was uploaded to another device");
        return extractor_->extract(r->volume, iso, method, report, planes);
    }
    // The volume uploaded once, its min/max structure serving every label;
    // one that cannot stay resident is read in slabs for each label instead.
    std::vector<Mesh> extract_labels(const VolumeView& volume, std::span<const float>, std::span<const float> labels,
                                     bool shared_faces, Report* report) override {
        if (report) *report = {};
        std::optional<gpu::ResidentVolume> resident;
        try {
            resident = extractor_->upload(volume);
        } catch (const Error&) {
            resident.reset();  // (a plane too large for one slab fails again below, with its message)
        }
        std::vector<Mesh> meshes;
        meshes.reserve(labels.size());
        for (const float label : labels) {
            Report part;
            meshes.push_back(resident ? extractor_->extract_label(*resident, label, shared_faces, report ? &part : nullptr)
                                      : extractor_->extract_label(volume, label, shared_faces, report ? &part : nullptr));
            if (report) add_report(*report, part);
        }
        return meshes;
    }
    std::vector<std::string> notes() const override {
        const std::string& note = extractor_->pipeline_cache_note();
        if (note.empty()) return {};
        return {note};
    }

private:
    // The extractor refers to the context: declared after it, destroyed first.
    std::unique_ptr<gpu::Context> context_;
    bool extracted_ = false;  // make_ready has trimmed the heap once
    std::unique_ptr<gpu::Extractor> extractor_;
};

}  // namespace

std::unique_ptr<Backend> make_backend(const DeviceSpec& device, const Options& options, std::string* fallback) {
    if (device.kind == DeviceSpec::Kind::reference) return std::make_unique<ReferenceBackend>();
    if (device.kind == DeviceSpec::Kind::cpu) return std::make_unique<CpuBackend>(options.threads);
    gpu::ContextOptions co;
    co.device = device.text;
    co.validation = options.validation;
    std::unique_ptr<gpu::Context> context;
    try {
        context = std::make_unique<gpu::Context>(co);
    } catch (const Error& e) {
        // "auto" on a machine with no Vulkan driver or device runs on the CPU.
        if (device.kind != DeviceSpec::Kind::automatic || !options.allow_fallback) throw;
        if (fallback) *fallback = e.what();
        return std::make_unique<CpuBackend>(options.threads);
    }
    return std::make_unique<GpuBackend>(std::move(context));
}

}  // namespace vkiso::backend
