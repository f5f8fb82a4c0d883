#include "pipeline_cache.hpp"

#include "vulkan.hpp"

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <string_view>
#include <sys/resource.h>
#include <sys/stat.h>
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

// What a file that is not a regular one is, for the note.
std::string file_kind(mode_t mode) {
    if (S_ISDIR(mode)) return "a directory";
    if (S_ISFIFO(mode)) return "a FIFO";
    if (S_ISCHR(mode)) return "a character device";
    if (S_ISBLK(mode)) return "a block device";
    if (S_ISSOCK(mode)) return "a socket";
    return "not a regular file";
}

struct Fd {
    int fd = -1;
    ~Fd() {
        if (fd >= 0) ::close(fd);
    }
};

// The cache file at `path`, or nothing; `why` says why an existing file was
// not read (an absent one is the first run, and says nothing).
std::vector<char> read_cache(const std::filesystem::path& path, std::string& why) {
    // O_NOFOLLOW: a link (another user's, in a shared directory) is not
    // followed; O_NONBLOCK: opening a FIFO does not wait for a writer.
    const Fd file{::open(path.c_str(), O_RDONLY | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC | O_NOCTTY)};
    if (file.fd < 0) {
        if (errno != ENOENT) why = errno == ELOOP ? "it is a symbolic link" : std::strerror(errno);
        return {};
    }
    struct stat st {};
    if (::fstat(file.fd, &st) != 0) {
        why = std::strerror(errno);
        return {};
    }
    if (!S_ISREG(st.st_mode)) why = "it is " + file_kind(st.st_mode);
    else if (st.st_uid != ::geteuid()) why = "it belongs to another user (uid " + std::to_string(st.st_uid) + ")";
    else if (st.st_nlink != 1) why = "it has " + std::to_string(st.st_nlink) + " hard links";
    else if (std::uint64_t(st.st_size) > kMaxCacheBytes)
        why = "it holds " + std::to_string(st.st_size) + " bytes, more than the " + std::to_string(kMaxCacheBytes) +
              " a cache may";
    if (!why.empty()) return {};
    std::vector<char> data(std::size_t(st.st_size));
    for (std::size_t got = 0; got < data.size();) {
        const ssize_t n = ::read(file.fd, data.data() + got, data.size() - got);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) {
            why = n < 0 ? std::strerror(errno) : "it shrank while it was read";
            return {};
        }
        got += std::size_t(n);
    }
    return data;
}

// Writes `data` to a fresh temporary file beside `path` and renames it over
// `path` (replacing a link there, never writing through it). Any failure
// leaves nothing behind and is ignored.
void write_cache(const std::filesystem::path& path, const std::vector<char>& data) {
    // Past the file-size limit a write raises SIGXFSZ, whose default action
    // kills the process: a write that would pass it is not begun.
    rlimit fsize{};
    if (::getrlimit(RLIMIT_FSIZE, &fsize) == 0 && fsize.rlim_cur != RLIM_INFINITY && data.size() > fsize.rlim_cur)
        return;
    std::error_code ec;
    if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path(), ec);
    std::string tmp = path.string() + ".tmp-XXXXXX";
    // mkostemp creates the file (O_EXCL, mode 0600): nothing planted at its name is opened.
    const Fd file{::mkostemp(tmp.data(), O_CLOEXEC)};
    if (file.fd < 0) return;
    bool ok = true;
    for (std::size_t put = 0; ok && put < data.size();) {
        const ssize_t n = ::write(file.fd, data.data() + put, data.size() - put);
        if (n < 0 && errno == EINTR) continue;
        ok = n > 0;
        if (ok) put += std::size_t(n);
    }
    // Synced before the rename, so a crash leaves the old file or the whole new one.
    ok = ok && ::fsync(file.fd) == 0 && ::rename(tmp.c_str(), path.c_str()) == 0;
    if (!ok) ::unlink(tmp.c_str());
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
        std::string why;
        data = read_cache(path_, why);
        VkPhysicalDeviceProperties p;
        vkGetPhysicalDeviceProperties(context.physical_device(), &p);
        if (why.empty() && !data.empty() && !header_matches(data, p)) why = "it holds no cache of this device and driver";
        if (!why.empty()) {
            data.clear();
            note_ = "pipeline cache " + path_.string() + " skipped: " + why;
        }
    }
    loaded_ = !data.empty();
    loaded_bytes_ = data.size();
    auto ci = vk_struct<VkPipelineCacheCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_CACHE_CREATE_INFO);
    ci.initialDataSize = data.size();
    ci.pInitialData = data.empty() ? nullptr : data.data();
    if (!data.empty() && vkCreatePipelineCache(context.device(), &ci, nullptr, &cache_) != VK_SUCCESS) {
        // The driver refused what it once wrote: start empty.
        note_ = "pipeline cache " + path_.string() + " skipped: the driver refused its content";
        loaded_ = false;
        loaded_bytes_ = 0;
        ci.initialDataSize = 0;
        ci.pInitialData = nullptr;
        cache_ = VK_NULL_HANDLE;
    }
    if (cache_ == VK_NULL_HANDLE) VKISO_VK_CHECK(vkCreatePipelineCache(context.device(), &ci, nullptr, &cache_));
}

PipelineCache::~PipelineCache() {
    const VkDevice device = context_.device();
    std::size_t size = 0;
    std::vector<char> data;
    try {  // a destructor: nothing may escape, and a cache is only a cache
        if (!path_.empty() && vkGetPipelineCacheData(device, cache_, &size, nullptr) == VK_SUCCESS &&
            size > loaded_bytes_ && size <= kMaxCacheBytes) {
            data.resize(size);
            if (vkGetPipelineCacheData(device, cache_, &size, data.data()) != VK_SUCCESS) data.clear();
            data.resize(size);
        }
    } catch (...) {
        data.clear();
    }
    vkDestroyPipelineCache(device, cache_, nullptr);
    try {
        if (!data.empty()) write_cache(path_, data);
    } catch (...) {
    }
}

}  // namespace vkiso::gpu
