// The library's front door: the device string parsed once, and every
// extraction routed through the backend it names (src/backend/).
#include <vkiso/vkiso.hpp>

#include <backend/backend.hpp>
#include <backend/labels.hpp>
#include <core/device.hpp>
#include <core/sizes.hpp>
#include <reference/reference.hpp>
#include <vkiso/tables.hpp>

#include <chrono>
#include <memory>

namespace vkiso {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

// The checks of the options, before any device work.
void check_options(const ExtractOptions& options) {
    validate_iso(options.iso);
    if (options.plane_offsets && options.drop_degenerate)
        throw Error("extract: plane offsets describe the mesh as extracted; drop_degenerate would renumber it");
}

// The cheap checks of a request on the caller's samples. (A resident volume
// passed the memory check's purpose when it was uploaded.)
void check_request(const VolumeView& volume, const ExtractOptions& options) {
    check_options(options);
    require_extraction_memory({volume.nx, volume.ny, volume.nz}, "volume", sample_size(volume.type));
}

}  // namespace

struct ResidentVolume::State {
    const backend::Backend* owner = nullptr;  // the backend that uploaded it
    std::unique_ptr<backend::Resident> resident;
};

ResidentVolume::ResidentVolume() = default;
ResidentVolume::~ResidentVolume() = default;
ResidentVolume::ResidentVolume(ResidentVolume&&) noexcept = default;
ResidentVolume& ResidentVolume::operator=(ResidentVolume&&) noexcept = default;

std::size_t ResidentVolume::nx() const { return state_ ? state_->resident->view().nx : 0; }
std::size_t ResidentVolume::ny() const { return state_ ? state_->resident->view().ny : 0; }
std::size_t ResidentVolume::nz() const { return state_ ? state_->resident->view().nz : 0; }
glm::vec3 ResidentVolume::spacing() const { return state_ ? state_->resident->view().spacing : glm::vec3(0.0f); }
glm::vec3 ResidentVolume::origin() const { return state_ ? state_->resident->view().origin : glm::vec3(0.0f); }
glm::dmat4 ResidentVolume::frame() const { return state_ ? state_->resident->view().frame : glm::dmat4(1.0); }
SampleType ResidentVolume::type() const { return state_ ? state_->resident->view().type : SampleType::f32; }
std::uint64_t ResidentVolume::device_bytes() const { return state_ ? state_->resident->device_bytes() : 0; }

struct Device::State {
    std::string fallback;
    double setup_seconds = 0;
    std::unique_ptr<backend::Backend> backend;
};

Device::Device(const std::string& device) : Device(DeviceOptions{device}) {}

Device::Device(const DeviceOptions& options) : state_(std::make_unique<State>()) {
    const auto start = Clock::now();
    State& s = *state_;
    s.backend = backend::make_backend(parse_device(options.device), {options.validation, options.allow_fallback, options.threads},
                                    &s.fallback);
    s.setup_seconds = seconds_since(start);
}

Device::~Device() = default;
Device::Device(Device&&) noexcept = default;
Device& Device::operator=(Device&&) noexcept = default;

const std::string& Device::label() const { return state_->backend->label(); }
const std::string& Device::fallback() const { return state_->fallback; }

void Device::prepare(Method method, SampleType type) {
    const auto start = Clock::now();
    state_->backend->prepare(method, type);
    state_->setup_seconds += seconds_since(start);
}

namespace {

// One extraction on a device's backend (`state`: Device::State), run(report,
// planes) doing the work itself. Set-up (the method's pipelines, where not
// prepared yet) is timed apart from the extraction, so a cold start and the
// work can be read apart; then ExtractInfo from what the backend reported.
template <class State, class Run>
Mesh timed_extraction(State& s, const VolumeView& volume, const ExtractOptions& options, ExtractInfo* info, Run run) {
    const SampleType type = volume.type;
    const auto setup = Clock::now();
    s.backend->make_ready(options.method, type);
    s.setup_seconds += seconds_since(setup);
    const auto ready = Clock::now();
    backend::Report report;
    std::vector<PlaneOffset> planes;
    Mesh mesh = run(&report, options.plane_offsets ? &planes : nullptr);
    // Collapsed on the grid, where the extractors make coincident vertices
    // bit-equal; then into the world, then facing out of the object.
    if (options.drop_degenerate) mesh = drop_degenerate(mesh);
    transform_mesh(mesh, volume.frame);
    if (options.inside == Inside::above) reverse_facing(mesh);
    if (info) {
        info->device = s.backend->label();
        info->fallback = s.fallback;
        info->notes = s.backend->notes();
        info->plane_offsets = std::move(planes);
        info->setup_seconds = s.setup_seconds;
        info->seconds = seconds_since(ready);
        info->passes = std::move(report.passes);
        info->counts = std::move(report.counts);
    }
    return mesh;
}

}  // namespace

Mesh Device::extract(const VolumeView& volume, const ExtractOptions& options, ExtractInfo* info) {
    check_request(volume, options);
    return timed_extraction(*state_, volume, options, info, [&](backend::Report* report, std::vector<PlaneOffset>* planes) {
        return state_->backend->extract(volume, options.iso, options.method, report, planes, options.mesh_limit);
    });
}

ResidentVolume Device::upload(const VolumeView& volume) {
    ResidentVolume out;
    out.state_ = std::make_unique<ResidentVolume::State>();
    out.state_->owner = state_->backend.get();
    out.state_->resident = state_->backend->upload(volume, false);
    return out;
}

Mesh Device::extract(const ResidentVolume& volume, const ExtractOptions& options, ExtractInfo* info) {
    if (!volume.state_) throw Error("extract: the resident volume holds nothing (Device::upload makes one)");
    if (volume.state_->owner != state_->backend.get()) throw Error("extract: the resident volume was uploaded to another device");
    const backend::Resident& resident = *volume.state_->resident;
    check_options(options);
    if (options.mesh_limit)
        throw Error("extract: ExtractOptions::mesh_limit is not taken with a resident volume; extract its VolumeView to bound the mesh");
    return timed_extraction(*state_, resident.view(), options, info,
                            [&](backend::Report* report, std::vector<PlaneOffset>* planes) {
                                return state_->backend->extract(resident, options.iso, options.method, report, planes);
                            });
}

bool Device::smooths_on_device() const { return state_->backend->smooths(); }

namespace {

template <class State, class Smooth>
Mesh extract_and_smooth(State& s, const VolumeView& volume, const ExtractOptions& options, const Smooth& smooth,
                        const GridFaces* faces, ExtractInfo* info) {
    check_request(volume, options);
    if (options.drop_degenerate || options.plane_offsets)
        throw Error("extract_smoothed: not with drop_degenerate or plane_offsets");
    return timed_extraction(s, volume, options, info, [&](backend::Report*, std::vector<PlaneOffset>*) {
        return s.backend->extract_smoothed(volume, options.iso, options.method, smooth, faces);
    });
}

}  // namespace

Mesh Device::extract_smoothed(const VolumeView& volume, const ExtractOptions& options, const TaubinOptions& smooth,
                              const GridFaces* faces, ExtractInfo* info) {
    return extract_and_smooth(*state_, volume, options, smooth, faces, info);
}
Mesh Device::extract_smoothed(const VolumeView& volume, const ExtractOptions& options, const SincOptions& smooth,
                              const GridFaces* faces, ExtractInfo* info) {
    return extract_and_smooth(*state_, volume, options, smooth, faces, info);
}

std::map<std::int64_t, Mesh> Device::extract_labels(const VolumeView& volume, const LabelOptions& options, ExtractInfo* info) {
    const auto start = Clock::now();
    const backend::LabelRequest request = backend::label_request(volume, options);
    backend::Report report;
    std::vector<Mesh> meshes =
        state_->backend->extract_labels(volume, request.values, request.labels, options.shared_faces, info ? &report : nullptr);
    std::map<std::int64_t, Mesh> out;
    for (std::size_t l = 0; l < request.chosen.size(); ++l) {
        transform_mesh(meshes[l], volume.frame);
        if (options.inside == Inside::above) reverse_facing(meshes[l]);
        out.emplace(request.chosen[l], std::move(meshes[l]));
    }
    if (info) {
        *info = ExtractInfo{};
        info->device = state_->backend->label();
        info->fallback = state_->fallback;
        info->notes = state_->backend->notes();
        info->setup_seconds = state_->setup_seconds;
        info->seconds = seconds_since(start);
        info->passes = std::move(report.passes);
        info->counts = {{"labels", request.chosen.size()}};
        info->counts.insert(info->counts.end(), report.counts.begin(), report.counts.end());
    }
    return out;
}

Mesh extract(const VolumeView& volume, const ExtractOptions& options, ExtractInfo* info) {
    check_request(volume, options);  // before a Vulkan context is made for nothing
    Device device(options.device);
    return device.extract(volume, options, info);
}

double tetrahedral_volume(const VolumeView& volume, float iso, Method method) {
    return reference::tetrahedral_volume(volume, iso, method);
}

// The method's kind, as the generator derived it (src/tables/methods.txt).
bool cuts_tetrahedra(Method method) { return tables::kMethodKind.at(std::size_t(method)) == tables::CellKind::tetrahedra; }

}  // namespace vkiso
