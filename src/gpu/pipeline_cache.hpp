// A Vulkan pipeline cache kept on disk, so a fresh process skips compiling
// what an earlier one compiled, where the driver honours caches. The file is
// per device and driver version; one whose header names another device or
// driver is ignored, never handed to the driver.
#pragma once

#include "context.hpp"

#include <filesystem>

namespace vkiso::gpu {

class PipelineCache {
public:
    // Reads `path` if it holds this device's cache; an empty path keeps the
    // cache in memory only.
    PipelineCache(Context& context, std::filesystem::path path);
    // Writes the cache back (atomically: a temporary file, renamed) when it
    // grew; failures to write are ignored, a cache is only a cache.
    ~PipelineCache();
    PipelineCache(const PipelineCache&) = delete;
    PipelineCache& operator=(const PipelineCache&) = delete;

    VkPipelineCache handle() const { return cache_; }
    const std::filesystem::path& path() const { return path_; }
    // Whether the file held a cache for this device when it was opened.
    bool loaded() const { return loaded_; }

    // Where vkiso keeps caches: $VKISO_PIPELINE_CACHE names a directory ("0"
    // or "off": none), else $XDG_CACHE_HOME/vkiso, else ~/.cache/vkiso. The
    // file name carries the device's vendor, device id, driver version and
    // pipelineCacheUUID.
    static std::filesystem::path default_path(const Context& context);

private:
    Context& context_;
    std::filesystem::path path_;
    VkPipelineCache cache_ = VK_NULL_HANDLE;
    std::size_t loaded_bytes_ = 0;
    bool loaded_ = false;
};

}  // namespace vkiso::gpu
