// Output files are complete or absent: written beside the target under a
// temporary name (TARGET.tmp-PID), flushed, then renamed over it.
//
// The temporary file never outlives a failed or interrupted run: every error
// path removes it; SIGINT, SIGTERM and SIGHUP during a write unlink it and then
// take their previous action (the process still dies of the signal); SIGXFSZ
// (`ulimit -f`) is ignored while writing, so the write fails with EFBIG and
// the error path removes it. Only SIGKILL or a crash can leave one behind.
//
// An output path that is a symbolic link is written through: the link stays,
// and the file it finally points to is replaced (the temporary sits next to
// that file, so the rename stays on one file system).
//
// For tests only: VKISO_TEST_PAUSE_WRITE_MS=N pauses N ms once, after the
// first bytes are written, so a test can signal the process mid-write.
#pragma once

#include <filesystem>
#include <functional>
#include <memory>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

namespace vkiso::io {

// Calls write(stream) on a temporary file next to `path` (or its link
// target), then renames it there. On any failure (including an exception
// from `write`) the temporary file is removed and vkiso::Error names `path`
// and the reason ("File too large", "No space left on device", ...).
void write_atomically(const std::filesystem::path& path, const std::function<void(std::ostream&)>& write);

// The file `path` finally names, following symbolic links (relative ones from
// the link's own folder); `path` itself when it is no link. Errors name `path`.
std::filesystem::path link_target(const std::filesystem::path& path);

// write_atomically's protection for a writer that makes its temporary file
// itself (vkiso-mpi, through MPI-IO): while the guard lives, SIGINT, SIGTERM
// and SIGHUP unlink `tmp` before taking their previous action, and SIGXFSZ
// is ignored. Create it before the file exists.
class TemporaryGuard {
public:
    explicit TemporaryGuard(const std::string& tmp);
    ~TemporaryGuard();
    TemporaryGuard(const TemporaryGuard&) = delete;
    TemporaryGuard& operator=(const TemporaryGuard&) = delete;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

// A file of parts of an output (a streamed extraction's vertex and face
// records, joined into the output at the end: docs/streaming.md), made beside
// `near` (or its link's target) as ".NAME.TAG-PID" and removed when the
// SpillFile goes, and on SIGINT, SIGTERM and SIGHUP (TemporaryGuard). Writes
// go through a buffer of `buffer_bytes`; errors name the output `near`.
class SpillFile {
public:
    SpillFile(const std::filesystem::path& near, const std::string& tag, std::size_t buffer_bytes = std::size_t(1) << 20);
    ~SpillFile();
    SpillFile(const SpillFile&) = delete;
    SpillFile& operator=(const SpillFile&) = delete;
    void append(const void* data, std::size_t size);
    // Bytes appended so far.
    std::size_t size() const { return size_; }
    // Writes every byte appended, in order, to `out`, in pieces of the
    // buffer's size; `progress` hears the bytes copied after each.
    void copy_to(std::ostream& out, const std::function<void(std::size_t)>& progress = {});

private:
    void flush();
    std::filesystem::path near_, path_;
    std::unique_ptr<TemporaryGuard> guard_;
    int fd_ = -1;
    std::vector<char> buffer_;
    std::size_t used_ = 0, size_ = 0;
};

// Several files written all or none (a label map's surfaces, a time series'
// meshes): each is written by add() under a temporary name beside its
// target (".STEM.TAG-PID.EXT", in the target's format, a link's target as
// write_atomically finds it), and commit() renames them all into place.
// Until then, if anything throws, or a signal comes (TemporaryGuard), the
// temporaries are removed and no target is touched.
class PendingFiles {
public:
    explicit PendingFiles(std::string tag) : tag_(std::move(tag)) {}
    ~PendingFiles();
    PendingFiles(const PendingFiles&) = delete;
    PendingFiles& operator=(const PendingFiles&) = delete;

    // Calls write(temporary path) for the file `path`; the temporary is
    // removed if `write` throws.
    void add(const std::filesystem::path& path, const std::function<void(const std::filesystem::path&)>& write);
    // Renames every temporary onto its target. Throws vkiso::Error "cannot
    // write 'PATH': why" when one cannot be.
    void commit();

private:
    struct Entry {
        std::filesystem::path tmp, target;
        std::unique_ptr<TemporaryGuard> guard;
    };
    std::string tag_;
    std::vector<Entry> entries_;
};

}  // namespace vkiso::io
