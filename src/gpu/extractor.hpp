// The engine behind gpu::Extractor (vkiso/gpu.hpp, which lists its passes
// and their contracts): the reference's two passes, run per slab of
// z-planes over only the parts of the grid that can hold surface.
//
// Every pass after COMPACT is sized on the device (indirect dispatches); of
// the search only the number of active spans (which sizes the per-point
// buffers) and the counts at plane boundaries come back to the host, once a
// slab each, and the mesh comes back in parts (kMeshPartBytes). Pipelines
// are made when first needed; buffers are reused across extractions.
#pragma once

#include "vulkan.hpp"
#include "context.hpp"
#include "pass.hpp"
#include "pass_timer.hpp"
#include "pipeline_cache.hpp"
#include "resident_volume.hpp"
#include "scan.hpp"
#include "slab_plan.hpp"
#include "slab_texels.hpp"
#include "smooth.hpp"
#include "staged_upload.hpp"

#include <vkiso/spirv.hpp>

#include <vkiso/gpu.hpp>

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace vkiso::gpu {

// How an Engine runs where the device's defaults are not wanted (for tests
// and for timing both ways); gpu::Extractor fills it from the environment
// (options_from_environment), so the engine itself reads no global state.
struct EngineOptions {
    // Read samples through uniform texel buffers where they fit (true) or
    // always through storage buffers (false); unset: the device's default
    // (default_texel_reads in extractor.cpp). VKISO_TEXEL_READS=1 or 0.
    std::optional<bool> texel_reads;
    // CLASSIFY's and GENERATE's workgroup width, a power of two from 2 to
    // VKISO_SEGMENT; 0: the device's (point_lanes in extractor.cpp).
    // VKISO_POINT_LANES=N.
    std::uint32_t point_lanes = 0;
};

// VKISO_TEXEL_READS and VKISO_POINT_LANES as EngineOptions. Throws
// vkiso::Error naming the variable when VKISO_POINT_LANES is not a power
// of two from 2 to VKISO_SEGMENT.
EngineOptions options_from_environment();

class Engine {
public:
    // The members gpu::Extractor forwards to do what its header says.
    explicit Engine(Context& context, const EngineOptions& options = {});
    Engine(Context& context, const std::filesystem::path& pipeline_cache, const EngineOptions& options = {});
    ~Engine();
    Engine(const Engine&) = delete;
    Engine& operator=(const Engine&) = delete;
    Mesh extract(const VolumeView& volume, float iso, Method method, PassReport* report = nullptr,
                 std::vector<PlaneOffset>* planes = nullptr, std::uint64_t mesh_limit = 0);
    ResidentVolume upload(const VolumeView& volume);
    Mesh extract(const ResidentVolume& volume, float iso, Method method, PassReport* report = nullptr,
                 std::vector<PlaneOffset>* planes = nullptr);
    void record(VkCommandBuffer cmd, const ResidentVolume& volume, float iso, Method method, const DrawTarget& target);
    // A label map's surface of one label (shaders/labels.glsl): the same
    // mesh as reference::extract_labels gives it, before any frame.
    struct LabelCut {
        float label;
        bool shared_faces;  // LabelOptions::shared_faces
    };
    Mesh extract_label(const VolumeView& volume, const LabelCut& cut, PassReport* report = nullptr);
    Mesh extract_label(const ResidentVolume& volume, const LabelCut& cut, PassReport* report = nullptr);
    // A status word copied back to the host (submits and waits).
    DrawStatus read_status(const BufferRange& status);
    // SMOOTH (smooth.hpp) after record(), its Smoother made on first use.
    void smooth(VkCommandBuffer cmd, const DrawTarget& target, const TaubinOptions& options, const GridFaces* faces);
    void smooth(VkCommandBuffer cmd, const DrawTarget& target, const SincOptions& options, const GridFaces* faces);
    // A target's mesh copied back to the host (submits and waits).
    Mesh read_mesh(const DrawTarget& target);

    // The test hooks (gpu/testing.hpp).
    // Caps the points in one slab's extended planes (for tests of slabbing on
    // small volumes); 0 restores the device's own limit.
    void set_max_slab_points(std::size_t points) { max_slab_points_ = points; }
    // Caps the bytes one storage binding may cover, as a device with a
    // smaller maxStorageBufferRange would (for tests); 0 restores the device's.
    void set_binding_limit(std::size_t bytes) { binding_cap_ = bytes; }
    // Caps the mesh bytes one part of GENERATE writes (for tests of parts
    // on small meshes); 0 restores kMeshPartBytes.
    void set_mesh_part_bytes(std::size_t bytes) { mesh_part_cap_ = bytes; }
    void set_upload_piece_bytes(std::size_t bytes) { upload_.set_piece_bytes(bytes); }
    // Reads samples from texel buffers where they fit (true, the default on
    // a CPU device) or always from storage buffers (false, the default on
    // the others; for tests, as a device with small texel buffers would).
    // Resident volumes keep what they were made with.
    void set_texel_samples(bool texels) {
        texel_samples_ = texels;
        scan_.set_texels(texels);
    }
    bool reads_texels(SampleType type) const { return texel_samples_ && texel_types_[std::size_t(type)]; }

    // GENERATE runs over a slab's own planes in parts of about this much
    // mesh (more where one plane has more), each copied into the host's
    // mesh before the next: the device holds a part, not a second mesh.
    static constexpr std::size_t kMeshPartBytes = std::size_t(4) << 20;
    // extract() takes slabs of as many z-planes as keep the cut masks and
    // scanned counts of their active points within this, or a quarter of
    // the input's bytes where that is more, as far as the slabs before
    // measured them (planes_within; record() takes one slab).
    static constexpr std::size_t kSlabWorkingBytes = std::size_t(16) << 20;

    // Builds the pipelines an extraction of `type` samples with `method`
    // needs now, rather than during it.
    void prepare(Method method, SampleType type = SampleType::f32);
    // The pipelines built so far.
    std::size_t pipelines_built() const;
    const PipelineCache& pipeline_cache() const { return *cache_; }
    Context& context() const { return context_; }

    // What bounds a slab on this device (slab_plan.hpp).
    SlabLimits slab_limits() const;

private:
    // Where a slab's samples come from: the host's array, uploaded per slab,
    // or a resident volume's chunks.
    struct Source {
        int type = VKISO_SAMPLE_F32;  // VKISO_SAMPLE_*
        const unsigned char* host = nullptr;
        const ResidentData* resident = nullptr;
    };
    struct Grid {
        std::uint64_t nx, ny, nz;
        glm::vec3 spacing, origin;
        std::uint64_t first_plane;  // VolumeView::first_plane
    };
    // The passes' times a report gives, in the order they run (PassReport).
    static constexpr const char* kReportedPasses[] = {"upload", "ranges", "select", "classify", "scan", "generate", "readback"};

    // run(): an extraction read back to the host, in slabs of z-planes,
    // each in stages: PLAN its planes, SEARCH for the spans that may hold
    // surface, COUNT what each of their points owns, then GENERATE and
    // READ the mesh part by part. A slab whose surface turns out denser
    // than planned, or that runs out of device memory, comes back as such
    // (SlabOutcome) and is planned again.
    struct Extraction;  // what one extraction keeps from slab to slab
    struct Slab;        // one attempt at a slab
    struct MeshPart;    // whole own planes of a slab's mesh
    struct SlabOutcome {
        enum Kind { done, denser, out_of_device_memory } kind;
        std::uint64_t planes = 0;        // denser: the planes the slab should own
        std::uint64_t active_spans = 0;  // done: the slab's
        std::string error;               // out_of_device_memory: the allocation that failed
    };
    // With `label`, of a label map's label at iso 0.5 of its indicator, method mc.
    Mesh run(const Source& source, const Grid& grid, float iso, Method method, PassReport* report,
             std::vector<PlaneOffset>* planes, const LabelCut* label = nullptr, std::uint64_t mesh_limit = 0);
    Extraction begin_extraction(const Source& source, const Grid& grid, float iso, Method method, const LabelCut* label);
    SlabPlanes plan_slab(Extraction& x, std::uint64_t k0);
    SlabOutcome extract_slab(Extraction& x, const SlabPlanes& sp);
    void prepare_slab(Extraction& x, const SlabPlanes& sp, Slab& slab);
    void bind_slab(const Slab& slab);
    void search(Extraction& x, Slab& slab);
    std::uint64_t replanned(const Extraction& x, const Slab& slab) const;
    void count(Extraction& x, Slab& slab);
    void record_counts(VkCommandBuffer cmd, Extraction& x, const Slab& slab);
    void read_plane_counts(Extraction& x, Slab& slab);
    std::vector<MeshPart> plan_parts(const Extraction& x, const Slab& slab) const;
    void ready_outputs(Extraction& x, const Slab& slab, std::span<const MeshPart> parts);
    void generate_part(Extraction& x, const Slab& slab, const MeshPart& part);
    void read_part(Extraction& x, const MeshPart& part);
    // A submission of what `record` records after the submission barrier,
    // waited for, and its passes' times collected.
    template <class Record>
    void submit(Record record);
    // The push constants every slab of `grid` shares, at an iso already read
    // as the reference reads it, for `method`.
    static PointPass grid_pass(const Grid& grid, float iso, Method method);
    static const ResidentData& resident_data(const ResidentVolume& volume);
    // The search's per-brick, per-segment and per-span buffers for the slab
    // `pc` describes, and the bricks' scan readied.
    void ensure_select_buffers(const PointPass& pc);
    // The per-point buffers (point words, the surface list) for the points
    // of `batches` batches, their totals, and the batches' scan readied
    // over them.
    void ensure_point_buffers(std::uint64_t batches, FirstTouch touch);

    // The stages' commands, which run() and record() share (the timer
    // records nothing where it is not attached).
    // SEARCH: SELECT, the bricks' SCAN and COMPACT (RANGES first where `ranges`).
    void record_search(VkCommandBuffer cmd, const PointPass& pc, SampleRead read, bool ranges);
    // COUNT: CLASSIFY, the batches' SCAN and TOTALS.
    void record_count(VkCommandBuffer cmd, const PointPass& pc, Pass& classify, SampleRead read);
    // GENERATE.
    void record_generate(VkCommandBuffer cmd, const PointPass& pc, Pass& generate, SampleRead read, Groups groups);
    // RANGES, NEIGHBOURHOOD and BRICKS over pc's sample planes, into the
    // buffers bindings_ holds.
    void record_ranges(VkCommandBuffer cmd, const PointPass& pc, SampleRead read);
    // Puts the buffers the passes bind into bindings_, by binding id: the
    // samples' storage buffer and their texel views where the passes read
    // those (else views of the tables, valid where never read), the
    // engine's own; `out`, where given, in place of the vertices, indices,
    // draw and status buffers.
    void bind_points(const Buffer& samples, const SlabTexels& texels, const Buffer& ranges, const Buffer& neighbourhood,
                     const DrawTarget* out = nullptr);
    // A slab's texel views: of the first `bytes` of `samples` (of VKISO_SAMPLE_*
    // `type`), of `segments` ranges with their span codes and of
    // `neighbourhoods` (its segments' and bricks'); empty where the
    // device cannot read them so (its formats, or more elements than
    // maxTexelBufferElements).
    SlabTexels slab_texels(const Buffer& samples, int type, std::uint64_t bytes, const Buffer& ranges,
                           const Buffer& neighbourhood, std::uint64_t segments, std::uint64_t neighbourhoods) const;
    void ensure(Buffer& buffer, VkDeviceSize bytes, VkBufferUsageFlags usage = 0, MemoryUse use = MemoryUse::working,
                FirstTouch touch = FirstTouch::dense);
    void release_slab_buffers();
    std::size_t binding_limit() const;
    // Whether the passes over a slab of `ext_segments` segments read texels:
    // where its samples are texels and its per-point buffers fit views too.
    bool reads_point_texels(const SlabTexels& texels, std::uint64_t ext_segments) const;
    std::size_t mesh_part_bytes() const { return mesh_part_cap_ ? mesh_part_cap_ : kMeshPartBytes; }
    // Host data into a working buffer: a memcpy where it is mapped, else
    // through StagedUpload, ahead of cmd, with a barrier in cmd after it.
    void record_upload(VkCommandBuffer cmd, const Buffer& dst, const void* src, VkDeviceSize bytes);

    Context& context_;
    std::unique_ptr<PipelineCache> cache_;
    std::size_t max_slab_points_ = 0, binding_cap_ = 0, mesh_part_cap_ = 0;
    bool texel_samples_ = false;  // default_texel_reads; before the passes and the scan, which it configures
    std::uint32_t point_lanes_;   // CLASSIFY's and GENERATE's workgroup width (point_lanes), before the passes
    std::array<bool, VKISO_SAMPLE_TYPES> texel_types_{};  // the device reads samples of this type as texels

    // Every pass but the scan's, each made from its shader and binding what
    // that declares (pass.hpp) from bindings_, by the ids of config.h.
    // Declared before the buffers, so destroyed after them.
    Passes passes_{context_, *cache_};
    Pass& ranges_pass_ = passes_.add(spirv::ranges);
    Pass& neighbourhood_pass_ = passes_.add(spirv::neighbourhood);
    Pass& bricks_pass_ = passes_.add(spirv::bricks);
    Pass& select_pass_ = passes_.add(spirv::select);
    Pass& compact_pass_ = passes_.add(spirv::compact, point_lanes_);
    Pass& totals_pass_ = passes_.add(spirv::totals);
    std::array<Pass*, kMethodCount> classify_pass_{}, generate_pass_{};  // by Method
    Pass& classify_labels_pass_ = passes_.add(spirv::classify_labels, point_lanes_);
    Pass& generate_labels_pass_ = passes_.add(spirv::generate_labels, point_lanes_);
    Bindings bindings_;
    Scan scan_;                                // instance 0: bricks, 1: points
    PassTimer timer_;  // the passes' timestamps, where run() asks for a report

    Buffer tables_, indirect_, status_, work_, segment_work_;
    Buffer samples_, ranges_, neighbourhood_, active_, segment_rank_, list_, point_words_, batch_prefix_, surface_, totals_,
        vertices_, indices_;
    StagedUpload upload_{context_};  // where working memory is not mapped
    Buffer readback_;                // staging, where working memory is not mapped
    BufferView tables_view_;  // after the buffer it views
    // Bound where the passes read storage buffers and their shaders name the
    // texel bindings too (the choice is a specialization constant): views of tables_.
    SlabTexels unread_texels_;
    PointTexels unread_point_texels_;
    PointTexels point_texels_;  // of the per-point buffers bound now (after them, so destroyed first)
    std::unique_ptr<Smoother> smoother_;  // made by the first smooth()
};

}  // namespace vkiso::gpu
