// The public classes of vkiso/gpu.hpp: thin owners of the Engine and of
// device memory, so the public header needs nothing from src/.
#include "extractor.hpp"

#include <config.h>

#include <cstdlib>
#include <string>
#include <string_view>

namespace vkiso::gpu {

// The environment is read here, where the public API makes an engine, and
// nowhere inside it.
EngineOptions options_from_environment() {
    EngineOptions options;
    if (const char* v = std::getenv("VKISO_TEXEL_READS"); v && *v) options.texel_reads = std::string_view(v) != "0";
    if (const char* v = std::getenv("VKISO_POINT_LANES"); v && *v) {
        const std::string s(v);
        const unsigned long n = s.find_first_not_of("0123456789") == std::string::npos && s.size() < 4 ? std::stoul(s) : 0;
        if (n < 2 || n > VKISO_SEGMENT || (n & (n - 1)) != 0)
            throw Error("VKISO_POINT_LANES='" + s + "': expected a power of two from 2 to " + std::to_string(VKISO_SEGMENT));
        options.point_lanes = std::uint32_t(n);
    }
    return options;
}

ResidentVolume::ResidentVolume() = default;
ResidentVolume::~ResidentVolume() = default;
ResidentVolume::ResidentVolume(ResidentVolume&&) noexcept = default;
ResidentVolume& ResidentVolume::operator=(ResidentVolume&&) noexcept = default;

std::size_t ResidentVolume::chunk_count() const { return data_ ? data_->chunks.size() : 0; }

std::uint64_t ResidentVolume::device_bytes() const {
    std::uint64_t bytes = 0;
    if (data_)
        for (const auto& c : data_->chunks) bytes += c.samples.size() + c.ranges.size() + c.neighbourhood.size();
    return bytes;
}

struct DrawBuffers::Owned {
    Buffer vertices, indices, draw, status;
};

DrawBuffers::DrawBuffers() = default;
DrawBuffers::~DrawBuffers() = default;
DrawBuffers::DrawBuffers(DrawBuffers&&) noexcept = default;
DrawBuffers& DrawBuffers::operator=(DrawBuffers&&) noexcept = default;

Extractor::Extractor(Context& context) : engine_(std::make_unique<Engine>(context, options_from_environment())) {}
Extractor::Extractor(Context& context, const std::filesystem::path& pipeline_cache)
    : engine_(std::make_unique<Engine>(context, pipeline_cache, options_from_environment())) {}
Extractor::~Extractor() = default;

Mesh Extractor::extract(const VolumeView& volume, float iso, Method method, PassReport* report,
                        std::vector<PlaneOffset>* planes, std::uint64_t mesh_limit) {
    return engine_->extract(volume, iso, method, report, planes, mesh_limit);
}
ResidentVolume Extractor::upload(const VolumeView& volume) { return engine_->upload(volume); }
Mesh Extractor::extract(const ResidentVolume& volume, float iso, Method method, PassReport* report,
                        std::vector<PlaneOffset>* planes) {
    return engine_->extract(volume, iso, method, report, planes);
}
Mesh Extractor::extract_label(const VolumeView& volume, float label, bool shared_faces, PassReport* report) {
    return engine_->extract_label(volume, {label, shared_faces}, report);
}
Mesh Extractor::extract_label(const ResidentVolume& volume, float label, bool shared_faces, PassReport* report) {
    return engine_->extract_label(volume, {label, shared_faces}, report);
}
void Extractor::record(VkCommandBuffer cmd, const ResidentVolume& volume, float iso, Method method, const DrawTarget& target) {
    engine_->record(cmd, volume, iso, method, target);
}
DrawStatus Extractor::read_status(const DrawTarget& target) { return engine_->read_status(target.status); }
void Extractor::smooth(VkCommandBuffer cmd, const DrawTarget& target, const TaubinOptions& options, const GridFaces* faces) {
    engine_->smooth(cmd, target, options, faces);
}
Mesh Extractor::read_mesh(const DrawTarget& target) { return engine_->read_mesh(target); }

void Extractor::smooth(VkCommandBuffer cmd, const DrawTarget& target, const SincOptions& options, const GridFaces* faces) {
    engine_->smooth(cmd, target, options, faces);
}

namespace {

// record() into buffers sized to the mesh, smooth, read back.
template <class Options>
Mesh extract_then_smooth(Extractor& extractor, Context& context, const ResidentVolume& volume, float iso, Method method,
                         const Options& options, const GridFaces* faces) {
    // A first recording into the smallest buffers counts the mesh (its status
    // says what it needs); the second writes it into buffers of that size.
    DrawBuffers probe = extractor.allocate(1, 1, 0);
    context.submit_and_wait([&](VkCommandBuffer cmd) { extractor.record(cmd, volume, iso, method, probe.target()); });
    const DrawStatus need = extractor.read_status(probe.target());
    DrawBuffers out = extractor.allocate(need.vertices, need.triangles, 0);
    context.submit_and_wait([&](VkCommandBuffer cmd) {
        extractor.record(cmd, volume, iso, method, out.target());
        extractor.smooth(cmd, out.target(), options, faces);
    });
    return extractor.read_mesh(out.target());
}

}  // namespace

Mesh Extractor::extract_smoothed(const ResidentVolume& volume, float iso, Method method, const TaubinOptions& options,
                                 const GridFaces* faces) {
    return extract_then_smooth(*this, engine_->context(), volume, iso, method, options, faces);
}
Mesh Extractor::extract_smoothed(const ResidentVolume& volume, float iso, Method method, const SincOptions& options,
                                 const GridFaces* faces) {
    return extract_then_smooth(*this, engine_->context(), volume, iso, method, options, faces);
}

DrawBuffers Extractor::allocate(std::uint64_t vertices, std::uint64_t triangles, VkBufferUsageFlags usage) {
    Context& context = engine_->context();
    const VkBufferUsageFlags base = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT | usage;
    // At least one of each, so every binding has a buffer.
    const VkDeviceSize vertex_bytes = std::max<std::uint64_t>(vertices, 1) * 6 * sizeof(float);
    const VkDeviceSize index_bytes = std::max<std::uint64_t>(triangles, 1) * 3 * sizeof(std::uint32_t);
    DrawBuffers out;
    out.owned_ = std::make_unique<DrawBuffers::Owned>();
    auto& o = *out.owned_;
    o.vertices = Buffer(context, vertex_bytes, base);
    o.indices = Buffer(context, index_bytes, base);
    o.draw = Buffer(context, sizeof(VkDrawIndexedIndirectCommand), base);
    o.status = Buffer(context, sizeof(DrawStatus), base);
    out.target_ = {{o.vertices.handle(), 0, vertex_bytes},
                   {o.indices.handle(), 0, index_bytes},
                   {o.draw.handle(), 0, sizeof(VkDrawIndexedIndirectCommand)},
                   {o.status.handle(), 0, sizeof(DrawStatus)}};
    return out;
}

void Extractor::prepare(Method method, SampleType type) { engine_->prepare(method, type); }
std::size_t Extractor::pipelines_built() const { return engine_->pipelines_built(); }
bool Extractor::pipeline_cache_loaded() const { return engine_->pipeline_cache().loaded(); }
const std::string& Extractor::pipeline_cache_note() const { return engine_->pipeline_cache().note(); }
void Extractor::set_texel_samples(bool texels) { engine_->set_texel_samples(texels); }
bool Extractor::reads_texels(SampleType type) const { return engine_->reads_texels(type); }

}  // namespace vkiso::gpu
