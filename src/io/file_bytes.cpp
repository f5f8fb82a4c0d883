#include "file_bytes.hpp"

#include <core/sizes.hpp>
#include <vkiso/vkiso.hpp>

#include <zlib.h>

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>
#include <utility>
#include <vector>

namespace vkiso::io {

namespace {

// Only regular files: a FIFO or a device could block or never end.
void require_regular_file(const std::filesystem::path& path) {
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec)) throw Error("cannot read '" + path.string() + "': it is a directory");
    if (std::filesystem::exists(path, ec) && !std::filesystem::is_regular_file(path, ec))
        throw Error("cannot read '" + path.string() + "': not a regular file");
}

}  // namespace

std::string read_file(const std::filesystem::path& path) {
    require_regular_file(path);
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error("cannot read '" + path.string() + "': " + std::strerror(errno));
    std::string bytes;
    in.seekg(0, std::ios::end);
    const std::streamoff size = in.tellg();
    if (size < 0) throw Error("cannot read '" + path.string() + "': cannot tell its size");
    require_memory(std::size_t(size), path.string(), "reading the file");
    bytes.resize(std::size_t(size));
    in.seekg(0);
    in.read(bytes.data(), size);
    if (in.gcount() != size) throw Error("cannot read '" + path.string() + "': read failed");
    return bytes;
}

MappedFile::MappedFile(const std::filesystem::path& path) : path_(path.string()) {
    require_regular_file(path);
    fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd_ < 0) throw Error("cannot read '" + path_ + "': " + std::strerror(errno));
    const auto fail = [&](int err) {
        if (data_) ::munmap(const_cast<char*>(data_), size_);
        ::close(fd_);
        throw Error("cannot read '" + path_ + "': " + std::strerror(err));
    };
    struct stat st {};
    if (::fstat(fd_, &st) != 0) fail(errno);
    size_ = std::size_t(st.st_size);
    mtime_ns_ = (long long)(st.st_mtim.tv_sec) * 1000000000LL + st.st_mtim.tv_nsec;
    if (size_ == 0) return;  // mmap refuses an empty length; an empty file is an empty view
    void* p = ::mmap(nullptr, size_, PROT_READ, MAP_PRIVATE, fd_, 0);
    if (p == MAP_FAILED) fail(errno);
    data_ = static_cast<const char*>(p);
    // The head in memory of its own, over the mapping's first pages, so that
    // parsing a header never touches a page the file could take away.
    const auto page = std::size_t(::sysconf(_SC_PAGESIZE));
    head_ = std::min(size_, kHeadBytes);
    const std::size_t head_pages = (head_ + page - 1) / page * page;
    void* head = ::mmap(p, head_pages, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS | MAP_FIXED, -1, 0);
    if (head == MAP_FAILED) fail(errno);
    try {
        read_at(0, head, head_, path_);
    } catch (...) {
        ::munmap(p, size_);
        ::close(fd_);
        throw;
    }
    if (::mprotect(head, head_pages, PROT_READ) != 0) fail(errno);
}

MappedFile::~MappedFile() {
    if (data_) ::munmap(const_cast<char*>(data_), size_);
    if (fd_ >= 0) ::close(fd_);
}

void MappedFile::release(std::string_view part) const {
    if (!data_) return;
    // Not the head: its pages are anonymous, and would come back as zeros.
    const auto first = std::max(reinterpret_cast<std::uintptr_t>(part.data()), reinterpret_cast<std::uintptr_t>(data_ + head_));
    const auto last = std::min(reinterpret_cast<std::uintptr_t>(part.data()) + part.size(),
                               reinterpret_cast<std::uintptr_t>(data_) + size_);
    const auto page = std::uintptr_t(::sysconf(_SC_PAGESIZE));
    const std::uintptr_t begin = (first + page - 1) / page * page, end = last / page * page;
    // A read-only private mapping: dropping its pages loses nothing. A hint,
    // so its result does not matter.
    if (end > begin) (void)::madvise(reinterpret_cast<void*>(begin), end - begin, MADV_DONTNEED);
}

void MappedFile::will_need(std::string_view part) const {
    if (!data_ || part.empty()) return;
    const auto at = reinterpret_cast<std::uintptr_t>(part.data()), begin = reinterpret_cast<std::uintptr_t>(data_);
    if (at < begin || at - begin >= size_) return;
    const std::size_t offset = at - begin, size = std::min(part.size(), size_ - offset);
    (void)::posix_fadvise(fd_, off_t(offset), off_t(size), POSIX_FADV_WILLNEED);
}

bool MappedFile::holds(std::string_view part) const {
    if (part.empty()) return true;
    const auto at = reinterpret_cast<std::uintptr_t>(part.data()), begin = reinterpret_cast<std::uintptr_t>(data_);
    return data_ && at >= begin && at - begin <= size_ && part.size() <= size_ - (at - begin);
}

std::string MappedFile::changed(const std::string& name) const {
    return name == path_ ? name + ": the file changed while being read"
                         : name + ": its data file '" + path_ + "' changed while being read";
}

void MappedFile::read_at(std::size_t offset, void* dest, std::size_t size, const std::string& name) const {
    auto* out = static_cast<char*>(dest);
    while (size > 0) {
        const ssize_t n = ::pread(fd_, out, std::min<std::size_t>(size, std::size_t(1) << 30), off_t(offset));
        if (n < 0 && errno == EINTR) continue;
        if (n < 0) throw Error(name + ": cannot read '" + path_ + "': " + std::strerror(errno));
        if (n == 0)
            throw Error(changed(name) + " (it had " + std::to_string(size_) + " bytes when opened; byte " +
                        std::to_string(offset) + " is gone)");
        out += n, offset += std::size_t(n), size -= std::size_t(n);
    }
}

void MappedFile::read(std::string_view part, void* dest, const std::string& name) const {
    if (!holds(part)) throw Error(name + ": a read outside '" + path_ + "'");  // a reader's bug, not the file's
    if (part.empty()) return;
    read_at(std::size_t(part.data() - data_), dest, part.size(), name);
    // The bytes read are the file's as opened only if nothing wrote to it since.
    struct stat st {};
    if (::fstat(fd_, &st) != 0) throw Error(name + ": cannot read '" + path_ + "': " + std::strerror(errno));
    const long long mtime = (long long)(st.st_mtim.tv_sec) * 1000000000LL + st.st_mtim.tv_nsec;
    if (std::size_t(st.st_size) != size_ || mtime != mtime_ns_)
        throw Error(changed(name) + " (it had " + std::to_string(size_) + " bytes when opened, now " +
                    std::to_string(st.st_size) + (mtime != mtime_ns_ ? ", and was written to)" : ")"));
}

std::string MappedFile::copy(std::string_view part, const std::string& name) const {
    require_memory(part.size(), name, "reading the file");
    std::string out(part.size(), '\0');
    read(part, out.data(), name);
    return out;
}

MappedFile::MappedFile(MappedFile&& other) noexcept
    : data_(std::exchange(other.data_, nullptr)), size_(std::exchange(other.size_, 0)),
      head_(std::exchange(other.head_, 0)), fd_(std::exchange(other.fd_, -1)), mtime_ns_(other.mtime_ns_),
      path_(std::move(other.path_)) {}

bool is_gzip(std::string_view bytes) {
    return bytes.size() >= 2 && static_cast<unsigned char>(bytes[0]) == 0x1f && static_cast<unsigned char>(bytes[1]) == 0x8b;
}

std::size_t inflate_to(std::string_view compressed, std::size_t limit, const std::string& name, const InflateSink& sink,
                       const ProgressFn& progress) {
    z_stream z{};
    // 15 + 32: a zlib or a gzip header, detected from the stream itself.
    if (inflateInit2(&z, 15 + 32) != Z_OK) throw Error(name + ": cannot start zlib");
    struct End {
        z_stream* z;
        ~End() { inflateEnd(z); }
    } end{&z};
    // Inflated a piece at a time into a small buffer, handed on as it comes.
    std::vector<unsigned char> piece(std::min<std::size_t>(limit, std::size_t(1) << 18));
    std::size_t out = 0, in_pos = 0;
    bool stream_end = false;
    while (out < limit) {
        if (stream_end) {
            // Another gzip member may follow (as `cat a.gz b.gz` makes); else done.
            while (in_pos < compressed.size() && compressed[in_pos] == 0) ++in_pos;  // padding some tools add
            if (!is_gzip(compressed.substr(in_pos))) break;
            inflateReset(&z);
            stream_end = false;
        }
        const std::size_t grow = std::min(limit - out, piece.size());
        const std::size_t in_chunk = std::min<std::size_t>(compressed.size() - in_pos, UINT_MAX);
        z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(compressed.data() + in_pos));
        z.avail_in = static_cast<uInt>(in_chunk);
        z.next_out = piece.data();
        z.avail_out = static_cast<uInt>(grow);
        const uInt avail_out_before = z.avail_out;
        const int rc = ::inflate(&z, Z_NO_FLUSH);
        in_pos += in_chunk - z.avail_in;
        const std::size_t got = avail_out_before - z.avail_out;
        if (got) sink(reinterpret_cast<const char*>(piece.data()), got);
        out += got;
        if (rc == Z_STREAM_END) {
            stream_end = true;
        } else if (rc == Z_DATA_ERROR || rc == Z_NEED_DICT) {
            throw Error(name + ": corrupt compressed data (" + (z.msg ? z.msg : "zlib data error") + ")");
        } else if (rc == Z_MEM_ERROR) {
            throw Error(name + ": out of memory while decompressing");
        } else if (rc == Z_BUF_ERROR || (rc == Z_OK && in_pos == compressed.size() && z.avail_out != 0)) {
            // No progress possible: the input ran out before the stream's end.
            throw Error(name + ": compressed data is truncated");
        }
        if (progress && limit != 0) progress(double(out) / double(limit));
    }
    return out;
}

std::string inflate(std::string_view compressed, std::size_t limit, const std::string& name,
                    const ProgressFn& progress) {
    std::string out;
    inflate_to(compressed, limit, name, [&](const char* data, std::size_t size) { out.append(data, size); }, progress);
    return out;
}

struct InflateReader::Impl {
    z_stream z{};
    int fd = -1;
    std::vector<unsigned char> in = std::vector<unsigned char>(std::size_t(1) << 20);
    std::size_t in_pos = 0, in_end = 0;  // the unread compressed bytes are in[in_pos, in_end)
    bool file_end = false, stream_end = false, done = false;
    ~Impl() {
        inflateEnd(&z);
        if (fd >= 0) ::close(fd);
    }
};

InflateReader::InflateReader(const std::filesystem::path& path, std::string name)
    : impl_(std::make_unique<Impl>()), name_(std::move(name)) {
    require_regular_file(path);
    impl_->fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (impl_->fd < 0) throw Error("cannot read '" + path.string() + "': " + std::strerror(errno));
    // 15 + 32: a zlib or a gzip header, detected from the stream itself.
    if (inflateInit2(&impl_->z, 15 + 32) != Z_OK) throw Error(name_ + ": cannot start zlib");
#if defined(POSIX_FADV_SEQUENTIAL)
    (void)::posix_fadvise(impl_->fd, 0, 0, POSIX_FADV_SEQUENTIAL);
#endif
}

InflateReader::~InflateReader() = default;

bool InflateReader::refill() {
    Impl& s = *impl_;
    if (s.in_pos < s.in_end) {
        std::memmove(s.in.data(), s.in.data() + s.in_pos, s.in_end - s.in_pos);
        s.in_end -= s.in_pos;
    } else {
        s.in_end = 0;
    }
    s.in_pos = 0;
    if (s.file_end) return false;
    for (;;) {
        const ssize_t n = ::read(s.fd, s.in.data() + s.in_end, s.in.size() - s.in_end);
        if (n < 0 && errno == EINTR) continue;
        if (n < 0) throw Error(name_ + ": cannot read: " + std::strerror(errno));
        if (n == 0) s.file_end = true;
        s.in_end += std::size_t(n);
        return n > 0;
    }
}

std::size_t InflateReader::read(void* dest, std::size_t size) {
    Impl& s = *impl_;
    std::vector<unsigned char> sink(dest ? 0 : std::min<std::size_t>(size, std::size_t(1) << 18));
    std::size_t got_total = 0;
    while (got_total < size && !s.done) {
        if (s.stream_end) {
            // Another gzip member may follow (as `cat a.gz b.gz` makes); else done.
            for (;;) {
                while (s.in_pos < s.in_end && s.in[s.in_pos] == 0) ++s.in_pos;  // padding some tools add
                if (s.in_end - s.in_pos >= 2 || !refill()) break;
            }
            if (s.in_end - s.in_pos < 2 || s.in[s.in_pos] != 0x1f || s.in[s.in_pos + 1] != 0x8b) {
                s.done = true;
                break;
            }
            inflateReset(&s.z);
            s.stream_end = false;
        }
        if (s.in_pos == s.in_end) refill();
        const std::size_t want = std::min<std::size_t>(size - got_total, dest ? UINT_MAX : sink.size());
        s.z.next_in = s.in.data() + s.in_pos;
        s.z.avail_in = static_cast<uInt>(s.in_end - s.in_pos);
        s.z.next_out = dest ? static_cast<Bytef*>(dest) + got_total : sink.data();
        s.z.avail_out = static_cast<uInt>(want);
        const int rc = ::inflate(&s.z, Z_NO_FLUSH);
        const std::size_t used = (s.in_end - s.in_pos) - s.z.avail_in;
        s.in_pos += used;
        const std::size_t got = want - s.z.avail_out;
        got_total += got;
        if (rc == Z_STREAM_END) {
            s.stream_end = true;
        } else if (rc == Z_DATA_ERROR || rc == Z_NEED_DICT) {
            throw Error(name_ + ": corrupt compressed data (" + (s.z.msg ? s.z.msg : "zlib data error") + ")");
        } else if (rc == Z_MEM_ERROR) {
            throw Error(name_ + ": out of memory while decompressing");
        } else if (rc == Z_BUF_ERROR || (rc == Z_OK && got == 0 && used == 0)) {
            // No progress: the input ran out before the stream's end.
            if (s.in_pos == s.in_end && !refill()) throw Error(name_ + ": compressed data is truncated");
        }
    }
    out_ += got_total;
    return got_total;
}

}  // namespace vkiso::io
