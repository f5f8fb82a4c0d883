// The Vulkan compute extractor: the reference's two passes, run per slab of
// z-planes as CLASSIFY -> SCAN -> GENERATE (shaders/*.comp). Pipelines and
// buffers are made once and reused across extractions.
#pragma once

#include "buffer.hpp"
#include "context.hpp"
#include "pipeline_cache.hpp"
#include "resident_volume.hpp"
#include "slab_plan.hpp"

#include <vkiso/vkiso.hpp>

#include <array>
#include <cstddef>
#include <filesystem>
#include <memory>
#include <vector>

namespace vkiso::gpu {

struct PointPass;  // shaders/config.h

// Where the time went, summed over slabs. GPU times come from timestamp
// queries (zero where the queue has none).
struct PassTimes {
    double upload_s = 0;    // copying samples into the slab buffer (host)
    double classify_s = 0;  // GPU
    double scan_s = 0;      // GPU
    double generate_s = 0;  // GPU
    double readback_s = 0;  // copying the mesh out (host)
    double total_s = 0;     // wall time of extract()
    std::size_t slabs = 0;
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
    // lavapipe. Validates the volume first. Volumes larger than one storage
    // binding are processed in slabs; the result is the same.
    Mesh extract(const VolumeView& volume, float iso, Method method, PassTimes* times = nullptr);

    // Uploads `volume` (validated first) for extractions that do not move its
    // samples again. Throws vkiso::Error when the device cannot hold it.
    ResidentVolume upload(const VolumeView& volume);
    // Extracts from a resident volume: the same mesh as extract(Volume) at
    // that iso-value and method, with no upload.
    Mesh extract(const ResidentVolume& volume, float iso, Method method, PassTimes* times = nullptr);

    // Caps the points in one slab's extended planes (for tests of slabbing on
    // small volumes); 0 restores the device's own limit.
    void set_max_slab_points(std::size_t points) { max_slab_points_ = points; }
    // Caps the bytes one storage binding may cover, as a device with a
    // smaller maxStorageBufferRange would (for tests); 0 restores the device's.
    void set_binding_limit(std::size_t bytes) { binding_cap_ = bytes; }

    // Builds `method`'s pipelines now rather than at its first extraction.
    void prepare(Method method) {
        point_pipeline(method, false);
        point_pipeline(method, true);
    }
    // The pipelines built so far: the scan's two, and two per method used.
    std::size_t pipelines_built() const;
    const PipelineCache& pipeline_cache() const { return *cache_; }

    // What bounds a slab on this device (slab_plan.hpp).
    SlabLimits slab_limits() const;

private:
    // Where a slab's samples come from: uploaded from the host per slab, or
    // already resident.
    struct Source {
        const VolumeView* host = nullptr;
        const ResidentVolume* resident = nullptr;
    };
    Mesh run(const Source& source, std::uint64_t nx, std::uint64_t ny, std::uint64_t nz, glm::vec3 spacing,
             glm::vec3 origin, float iso, Method method, PassTimes* times);
    void create_pipelines();
    void release();
    void release_slab_buffers();
    VkPipeline point_pipeline(Method m, bool generate);
    void ensure(Buffer& buffer, VkDeviceSize bytes, VkBufferUsageFlags usage = 0, MemoryUse use = MemoryUse::working);
    void bind_point_buffers(const Buffer& samples);
    void record_point_pass(VkCommandBuffer cmd, VkPipeline pipeline, const Buffer& samples, const PointPass& pc,
                           std::uint64_t planes);
    void record_scan(VkCommandBuffer cmd, std::uint32_t count);
    std::size_t binding_limit() const;
    // Host data into a working buffer: a memcpy where it is mapped, else a
    // copy from the upload staging buffer recorded into cmd.
    void record_upload(VkCommandBuffer cmd, const Buffer& dst, const void* src, VkDeviceSize bytes);
    // Samples [first, first + count) of `volume`, as float (copy_as_float),
    // into a working buffer, as record_upload.
    void record_sample_upload(VkCommandBuffer cmd, const Buffer& dst, const VolumeView& volume, std::size_t first,
                              std::size_t count);

    Context& context_;
    std::unique_ptr<PipelineCache> cache_;
    std::size_t max_slab_points_ = 0, binding_cap_ = 0;

    VkDescriptorSetLayout point_layout_ = VK_NULL_HANDLE, scan_layout_ = VK_NULL_HANDLE;
    VkPipelineLayout point_pipeline_layout_ = VK_NULL_HANDLE, scan_pipeline_layout_ = VK_NULL_HANDLE;
    std::array<VkPipeline, 4> classify_{}, generate_{};
    VkPipeline scan_blocks_ = VK_NULL_HANDLE, scan_add_ = VK_NULL_HANDLE;
    VkDescriptorPool pool_ = VK_NULL_HANDLE;
    VkDescriptorSet point_set_ = VK_NULL_HANDLE;
    static constexpr int kMaxScanLevels = 4;
    std::array<VkDescriptorSet, kMaxScanLevels> scan_sets_{};
    VkQueryPool timestamps_ = VK_NULL_HANDLE;

    Buffer samples_, cut_, prefix_, vertices_, indices_, indirect_, tables_;
    Buffer upload_, readback_;  // staging, where working memory is not mapped
    std::array<Buffer, kMaxScanLevels> sums_;
};

}  // namespace vkiso::gpu
