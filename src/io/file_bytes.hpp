// Bytes in: whole files, gzip/zlib streams, and the size checks every reader
// makes before it trusts a header's dimensions.
#pragma once

#include "stored_type.hpp"

#include <array>
#include <functional>
#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>

namespace vkiso::io {

// The whole file; throws vkiso::Error "cannot read 'PATH': why", or names
// PATH when the file is larger than the memory it may use.
std::string read_file(const std::filesystem::path& path);

// True when `bytes` starts with the gzip magic (1f 8b).
bool is_gzip(std::string_view bytes);

// Inflates a gzip or zlib stream (several gzip members in a row are one
// stream), stopping once `limit` bytes are out. Returns fewer than `limit`
// bytes only when the stream ended. A corrupt or truncated stream throws
// vkiso::Error naming `name`. Output grows as it comes, so a header that
// claims far more than the stream holds costs no memory up front.
std::string inflate(std::string_view compressed, std::size_t limit, const std::string& name,
                    const ProgressFn& progress = {});

// Receives inflated bytes as they come, in order.
using InflateSink = std::function<void(const char* data, std::size_t size)>;
// Inflates as inflate does, handing the output to `sink` in pieces of at most
// 256 KiB instead of keeping it; returns how many bytes it handed on.
std::size_t inflate_to(std::string_view compressed, std::size_t limit, const std::string& name, const InflateSink& sink,
                       const ProgressFn& progress = {});

// The number of samples nx*ny*nz and their size in bytes, checked: throws
// vkiso::Error naming `name` when an axis is under 2 or over kMaxAxisSamples,
// the product overflows, or the stored bytes and the float volume together
// would not fit in memory (core/sizes.hpp: physical memory or RLIMIT_AS);
// `scale` says whether they are kept or converted to float (kept_type).
struct Extent {
    std::size_t count = 0;  // samples
    std::size_t bytes = 0;  // stored bytes, count * sample_size
};
Extent checked_extent(const std::array<std::size_t, 3>& dims, StoredType type, const std::string& name,
                      Scale scale = {});

// Throws vkiso::Error naming `name` unless `available` equals `needed`
// (a header that disagrees with the data is refused both ways).
void require_data_size(std::size_t available, std::size_t needed, const std::string& name);

}  // namespace vkiso::io
