// Bytes in, for the volume and the mesh readers: whole files and gzip/zlib
// streams.
#pragma once

#include "progress_fn.hpp"

#include <functional>
#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>

namespace vkiso::io {

// The whole file; throws vkiso::Error "cannot read 'PATH': why", or names
// PATH when the file is larger than the memory it may use.
std::string read_file(const std::filesystem::path& path);

// A regular file's bytes mapped read-only: only the pages a reader touches
// are read from the disk, so a rank reads just its planes (vkiso-mpi). The
// file must not shrink while mapped (a read past its end would fault).
class MappedFile {
public:
    // Throws vkiso::Error "cannot read 'PATH': why", as read_file does.
    explicit MappedFile(const std::filesystem::path& path);
    ~MappedFile();
    MappedFile(MappedFile&& other) noexcept;
    MappedFile& operator=(MappedFile&&) = delete;
    MappedFile(const MappedFile&) = delete;
    MappedFile& operator=(const MappedFile&) = delete;
    std::string_view bytes() const { return {data_, size_}; }
    // Hands back the whole pages of `part` (clipped to the file) once a
    // reader has copied them out: they leave the process's resident memory
    // (a later read maps them again from the file), so a volume read from a
    // file is held once, not as the file and the volume both.
    void release(std::string_view part) const;

private:
    const char* data_ = nullptr;
    std::size_t size_ = 0;
};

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

}  // namespace vkiso::io
