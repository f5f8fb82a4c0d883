#include "pipeline_cache.hpp"

#include "vk_check.hpp"

#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string_view>
#include <unistd.h>
#include <vector>

namespace vkiso::gpu {

namespace {

// The header every driver writes first (VkPipelineCacheHeaderVersionOne).
bool header_matches(const std::vector<char>& data, const VkPhysicalDeviceProperties& p) {
    VkPipelineCacheHeaderVersionOne h;
    if (data.size() < sizeof h) return false;
    std::memcpy(&h, data.data(), sizeof h);
    return h.headerSize >= sizeof h && h.headerVersion == VK_PIPELINE_CACHE_HEADER_VERSION_ONE &&
           h.vendorID == p.vendorID && h.deviceID == p.deviceID &&
           std::memcmp(h.pipelineCacheUUID, p.pipelineCacheUUID, VK_UUID_SIZE) == 0;
}

}  // namespace

std::filesystem::path PipelineCache::default_path(const Context& context) {
    std::filesystem::path dir;
    if (const char* v = std::getenv("VKISO_PIPELINE_CACHE"); v && *v) {
        if (std::string_view(v) == "0" || std::string_view(v) == "off") return {};
        dir = v;
    } else if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg) {
        dir = std::filesystem::path(xdg) / "vkiso";
    } else if (const char* home = std::getenv("HOME"); home && *home) {
        dir = std::filesystem::path(home) / ".cache" / "vkiso";
    } else {
        return {};
    }
    VkPhysicalDeviceProperties p;
    vkGetPhysicalDeviceProperties(context.physical_device(), &p);
    std::string uuid;
    for (std::uint8_t b : p.pipelineCacheUUID) uuid += "0123456789abcdef"[b >> 4], uuid += "0123456789abcdef"[b & 15];
    return dir / ("pipelines-" + std::to_string(p.vendorID) + "-" + std::to_string(p.deviceID) + "-" +
                  std::to_string(p.driverVersion) + "-" + uuid + ".bin");
}

PipelineCache::PipelineCache(Context& context, std::filesystem::path path) : context_(context), path_(std::move(path)) {
    std::vector<char> data;
    if (!path_.empty()) {
        std::ifstream in(path_, std::ios::binary);
        if (in) data.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
        VkPhysicalDeviceProperties p;
        vkGetPhysicalDeviceProperties(context.physical_device(), &p);
        if (!header_matches(data, p)) data.clear();
    }
    loaded_ = !data.empty();
    loaded_bytes_ = data.size();
    auto ci = vk_struct<VkPipelineCacheCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_CACHE_CREATE_INFO);
    ci.initialDataSize = data.size();
    ci.pInitialData = data.empty() ? nullptr : data.data();
    VKISO_VK_CHECK(vkCreatePipelineCache(context.device(), &ci, nullptr, &cache_));
}

PipelineCache::~PipelineCache() {
    const VkDevice device = context_.device();
    std::size_t size = 0;
    std::vector<char> data;
    if (!path_.empty() && vkGetPipelineCacheData(device, cache_, &size, nullptr) == VK_SUCCESS && size > loaded_bytes_) {
        data.resize(size);
        if (vkGetPipelineCacheData(device, cache_, &size, data.data()) != VK_SUCCESS) data.clear();
        data.resize(size);
    }
    vkDestroyPipelineCache(device, cache_, nullptr);
    if (data.empty()) return;
    std::error_code ec;
    std::filesystem::create_directories(path_.parent_path(), ec);
    const auto tmp = path_.string() + ".tmp-" + std::to_string(::getpid());
    {
        std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
        out.write(data.data(), std::streamsize(data.size()));
        if (!out.flush()) {
            out.close();
            std::filesystem::remove(tmp, ec);
            return;
        }
    }
    std::filesystem::rename(tmp, path_, ec);
    if (ec) std::filesystem::remove(tmp, ec);
}

}  // namespace vkiso::gpu
