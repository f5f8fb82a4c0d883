// The Vulkan compute extractor: the reference's two passes, run per slab of
// z-planes over only the parts of the grid that can hold surface.
//
//   RANGES   min/max of each segment of samples, and NEIGHBOURHOOD: of what
//            each segment's points read (both once per volume)
//   SELECT   segments whose neighbourhood straddles the iso-value
//   SCAN     their ranks, and COMPACT: the list of active segments, in order
//   CLASSIFY what each point of an active segment owns
//   SCAN     where it writes, and TOTALS: the counts at plane boundaries
//   GENERATE the writing
//
// Every pass after COMPACT is sized on the device (indirect dispatches), so
// only the counts at plane boundaries come back to the host, once a slab.
// Pipelines are made when first needed; buffers are reused across
// extractions.
#pragma once

#include "buffer.hpp"
#include "context.hpp"
#include "pass.hpp"
#include "pipeline_cache.hpp"
#include "resident_volume.hpp"
#include "scan.hpp"
#include "slab_plan.hpp"

#include <vkiso/vkiso.hpp>

#include <array>
#include <cstddef>
#include <filesystem>
#include <memory>
#include <vector>

namespace vkiso::gpu {

// Where the time went, summed over slabs. GPU times come from timestamp
// queries (zero where the queue has none).
struct PassTimes {
    double upload_s = 0;    // copying samples into the slab buffer (host)
    double ranges_s = 0;    // GPU: the min/max structure (zero on a resident volume)
    double select_s = 0;    // GPU: select, its scan and compact
    double classify_s = 0;  // GPU
    double scan_s = 0;      // GPU: the points' scan and the totals
    double generate_s = 0;  // GPU
    double readback_s = 0;  // copying the mesh out (host)
    double total_s = 0;     // wall time of extract()
    std::size_t slabs = 0;
    std::uint64_t active_points = 0;  // points of active segments, summed over slabs
};

class Extractor {
public:
    // Pipelines are built when a method is first used, through a pipeline
    // cache kept at `pipeline_cache` (PipelineCache::default_path unless
    // given; an empty path keeps it in memory).
    explicit Extractor(Context& context);
    Extractor(Context& context, const std::filesystem::path& pipeline_cache);
    ~Extractor();
    Extractor(const Extractor&) = delete;
    Extractor& operator=(const Extractor&) = delete;

    // Extracts like reference::extract, with the same output bytes on
    // lavapipe. Validates the volume first. Samples go to the device in
    // their own type (a u8 volume moves a quarter of the bytes of its floats)
    // and are converted where the shaders read them. Volumes larger than one storage
    // binding are processed in slabs; the result is the same.
    Mesh extract(const VolumeView& volume, float iso, Method method, PassTimes* times = nullptr);

    // Uploads `volume` (validated first) and builds its min/max structure,
    // for extractions that do not move its samples again. Throws
    // vkiso::Error when the device cannot hold it.
    ResidentVolume upload(const VolumeView& volume);
    // Extracts from a resident volume: the same mesh as extract(Volume) at
    // that iso-value and method, with no upload and no RANGES pass.
    Mesh extract(const ResidentVolume& volume, float iso, Method method, PassTimes* times = nullptr);

    // Caps the points in one slab's extended planes (for tests of slabbing on
    // small volumes); 0 restores the device's own limit.
    void set_max_slab_points(std::size_t points) { max_slab_points_ = points; }
    // Caps the bytes one storage binding may cover, as a device with a
    // smaller maxStorageBufferRange would (for tests); 0 restores the device's.
    void set_binding_limit(std::size_t bytes) { binding_cap_ = bytes; }

    // Builds the pipelines an extraction of `type` samples with `method`
    // needs now, rather than during it.
    void prepare(Method method, SampleType type = SampleType::f32);
    // The pipelines built so far.
    std::size_t pipelines_built() const;
    const PipelineCache& pipeline_cache() const { return *cache_; }

    // What bounds a slab on this device (slab_plan.hpp).
    SlabLimits slab_limits() const;

private:
    // Where a slab's samples come from: the host's array, uploaded per slab,
    // or a resident volume's chunks.
    struct Source {
        int type = VKISO_SAMPLE_F32;  // VKISO_SAMPLE_*
        const unsigned char* host = nullptr;
        const ResidentVolume* resident = nullptr;
    };
    struct Grid {
        std::uint64_t nx, ny, nz;
        glm::vec3 spacing, origin;
    };
    Mesh run(const Source& source, const Grid& grid, float iso, Method method, PassTimes* times);
    // RANGES and NEIGHBOURHOOD over pc's sample planes, into the buffers
    // bind_points bound.
    void record_ranges(VkCommandBuffer cmd, const PointPass& pc, int type);
    void bind_points(const Buffer& samples, const Buffer& ranges, const Buffer& neighbourhood);
    void ensure(Buffer& buffer, VkDeviceSize bytes, VkBufferUsageFlags usage = 0, MemoryUse use = MemoryUse::working);
    void release_slab_buffers();
    std::size_t binding_limit() const;
    // Host data into a working buffer: a memcpy where it is mapped, else a
    // copy from the upload staging buffer recorded into cmd.
    void record_upload(VkCommandBuffer cmd, const Buffer& dst, const void* src, VkDeviceSize bytes);

    Context& context_;
    std::unique_ptr<PipelineCache> cache_;
    std::size_t max_slab_points_ = 0, binding_cap_ = 0;

    // Declared before the passes that use them, so destroyed after.
    PassLayout layout_;
    Pass ranges_pass_, neighbourhood_pass_, select_pass_, compact_pass_, totals_pass_;
    std::array<Pass, 4> classify_pass_, generate_pass_;  // by Method
    Scan scan_;                                // instance 0: segments, 1: points
    QueryPool timestamps_;

    Buffer tables_, indirect_, work_, segment_work_;
    Buffer samples_, ranges_, neighbourhood_, active_, list_, cut_, prefix_, totals_, vertices_, indices_;
    Buffer upload_, readback_;  // staging, where working memory is not mapped
};

}  // namespace vkiso::gpu
