// Bytes in, for the volume and the mesh readers: whole files and gzip/zlib
// streams.
#pragma once

#include "progress_fn.hpp"

#include <functional>
#include <memory>
#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>

namespace vkiso::io {

// The whole file; throws vkiso::Error "cannot read 'PATH': why", or names
// PATH when the file is larger than the memory it may use.
std::string read_file(const std::filesystem::path& path);

// A regular file's bytes as a read-only view, for readers that touch only
// part of them (a rank reads just its planes, vkiso-mpi). A mapped page whose
// file has shrunk under it faults (SIGBUS) when touched, which no caller can
// catch, so the view's bytes are touched only where that cannot happen:
// - its first kHeadBytes (the headers) are read into memory when opened;
// - the rest, mapped, is for finding offsets and for header text that runs
//   beyond kHeadBytes: samples and compressed streams are copied out with
//   read() or copy(), which use pread and check that the file is still the
//   one opened.
class MappedFile {
public:
    static constexpr std::size_t kHeadBytes = std::size_t(1) << 20;

    // Throws vkiso::Error "cannot read 'PATH': why", as read_file does.
    explicit MappedFile(const std::filesystem::path& path);
    ~MappedFile();
    MappedFile(MappedFile&& other) noexcept;
    MappedFile& operator=(MappedFile&&) = delete;
    MappedFile(const MappedFile&) = delete;
    MappedFile& operator=(const MappedFile&) = delete;
    std::string_view bytes() const { return {data_, size_}; }
    // Copies `part`, a piece of bytes(), to `dest` from the file itself.
    // Throws vkiso::Error "NAME: the file changed while being read ..." when
    // the file is shorter than when opened, or was written since (its size
    // or modification time differ).
    void read(std::string_view part, void* dest, const std::string& name) const;
    std::string copy(std::string_view part, const std::string& name) const;
    // Asks the kernel to start reading `part` (clipped to the file) into its
    // page cache now, in the background (POSIX_FADV_WILLNEED): a reader that
    // knows what it reads next overlaps that read with its work. A hint.
    void will_need(std::string_view part) const;
    // Whether `part` lies within bytes().
    bool holds(std::string_view part) const;
    // Hands back the whole pages of `part` (clipped to the file) once a
    // reader has copied them out: they leave the process's resident memory
    // (a later read maps them again from the file), so a volume read from a
    // file is held once, not as the file and the volume both.
    void release(std::string_view part) const;

private:
    void read_at(std::size_t offset, void* dest, std::size_t size, const std::string& name) const;
    std::string changed(const std::string& name) const;  // "NAME: the file changed while being read"

    const char* data_ = nullptr;
    std::size_t size_ = 0;
    std::size_t head_ = 0;  // the first head_ bytes of the view are in memory, not mapped
    int fd_ = -1;
    long long mtime_ns_ = 0;  // when opened
    std::string path_;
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

// A gzip or zlib stream inflated forward, a piece at a time, as the caller
// asks (a streamed extraction: docs/streaming.md): the file is read with
// read in pieces of 1 MiB, so neither the compressed nor the inflated stream
// is ever held whole. Several gzip members in a row are one stream, as for
// inflate(). Errors are inflate()'s, naming `name`.
class InflateReader {
public:
    InflateReader(const std::filesystem::path& path, std::string name);
    ~InflateReader();
    InflateReader(const InflateReader&) = delete;
    InflateReader& operator=(const InflateReader&) = delete;
    // Inflates up to `size` bytes into `dest` (null: thrown away); fewer only
    // where the stream ends. Returns how many.
    std::size_t read(void* dest, std::size_t size);
    // Bytes inflated so far.
    std::size_t position() const { return out_; }

private:
    bool refill();  // more compressed bytes; false at the file's end
    struct Impl;
    std::unique_ptr<Impl> impl_;
    std::string name_;
    std::size_t out_ = 0;
};

}  // namespace vkiso::io
