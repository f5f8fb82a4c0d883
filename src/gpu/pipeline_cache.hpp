// A Vulkan pipeline cache kept on disk, so a fresh process skips compiling
// what an earlier one compiled, where the driver honours caches. The file is
// per device and driver version; one whose header names another device or
// driver is ignored, never handed to the driver.
//
// A cache is only a cache: nothing about its file fails an extraction. The
// directory may be shared or world-writable, so the file is read only when
// it is, opened without following a link, a regular file of this user's with
// one link and at most kMaxCacheBytes; anything else (a FIFO, a directory, a
// link to /dev/zero, a huge sparse file) is skipped, and note() says why.
// It is written to a fresh temporary file (mkstemp) renamed over the path,
// and not at all where RLIMIT_FSIZE (`ulimit -f`) would stop the write:
// exceeding it raises SIGXFSZ, whose default action kills the process.
#pragma once

#include "context.hpp"

#include <cstddef>
#include <filesystem>
#include <string>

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
    // Why a file that exists was not read ("pipeline cache PATH skipped: it
    // is a FIFO"), for the caller to show; empty when it was read, or absent.
    const std::string& note() const { return note_; }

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
    std::string note_;
};

// The largest cache file read: vkiso's few dozen pipelines take a few MiB on
// the drivers that store code.
inline constexpr std::size_t kMaxCacheBytes = std::size_t(64) << 20;

}  // namespace vkiso::gpu
