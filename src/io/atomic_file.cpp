#include "atomic_file.hpp"

#include <vkiso/vkiso.hpp>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <climits>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <memory>
#include <mutex>
#include <streambuf>
#include <string>
#include <time.h>
#include <unistd.h>

namespace vkiso::io {

namespace {

// --- removing the temporary files when a signal ends the process ------------
//
// The handler may only make async-signal-safe calls, so the paths live in
// fixed buffers that it reads through lock-free atomics, and it calls only
// unlink, sigaction and raise.

static_assert(std::atomic<int>::is_always_lock_free);

constexpr int kSignals[] = {SIGINT, SIGTERM, SIGHUP};
constexpr int kSlots = 16;  // concurrent writes beyond this are not protected

struct Slot {
    std::atomic<int> state{0};  // 0 free, 1 being filled, 2 armed
    char path[PATH_MAX];
};
Slot g_slots[kSlots];

std::mutex g_mutex;  // guards what follows (never taken in the handler)
int g_writers = 0;
struct sigaction g_previous[std::size(kSignals)], g_previous_xfsz;
bool g_installed[std::size(kSignals)];

extern "C" void remove_temporaries_and_reraise(int sig) {
    for (Slot& s : g_slots)
        if (s.state.load() == 2) ::unlink(s.path);
    for (std::size_t i = 0; i < std::size(kSignals); ++i)
        if (kSignals[i] == sig) ::sigaction(sig, &g_previous[i], nullptr);
    ::raise(sig);  // delivered once this handler returns, with the previous action
}

// Registers `tmp` for removal on a signal while it exists; the first writer
// installs the handlers, the last restores what was there before.
class SignalGuard {
public:
    explicit SignalGuard(const std::string& tmp) {
        if (tmp.size() < PATH_MAX)
            for (int i = 0; i < kSlots; ++i) {
                int expected = 0;
                if (g_slots[i].state.compare_exchange_strong(expected, 1)) {
                    std::memcpy(g_slots[i].path, tmp.c_str(), tmp.size() + 1);
                    g_slots[i].state.store(2);
                    slot_ = i;
                    break;
                }
            }
        const std::lock_guard lock(g_mutex);
        if (g_writers++ > 0) return;
        for (std::size_t i = 0; i < std::size(kSignals); ++i) {
            ::sigaction(kSignals[i], nullptr, &g_previous[i]);
            // A signal the process ignores (nohup, a background job) stays ignored.
            g_installed[i] = g_previous[i].sa_handler != SIG_IGN;
            if (!g_installed[i]) continue;
            struct sigaction ours {};
            ours.sa_handler = remove_temporaries_and_reraise;
            sigfillset(&ours.sa_mask);
            ::sigaction(kSignals[i], &ours, nullptr);
        }
        struct sigaction ignore {};
        ignore.sa_handler = SIG_IGN;
        ::sigaction(SIGXFSZ, &ignore, &g_previous_xfsz);
    }

    ~SignalGuard() {
        {
            const std::lock_guard lock(g_mutex);
            if (--g_writers == 0) {
                for (std::size_t i = 0; i < std::size(kSignals); ++i) {
                    struct sigaction now {};
                    ::sigaction(kSignals[i], nullptr, &now);
                    // Restore only what is still ours: someone may have installed a handler since.
                    if (g_installed[i] && now.sa_handler == remove_temporaries_and_reraise)
                        ::sigaction(kSignals[i], &g_previous[i], nullptr);
                }
                ::sigaction(SIGXFSZ, &g_previous_xfsz, nullptr);
            }
        }
        if (slot_ >= 0) g_slots[slot_].state.store(0);
    }

    SignalGuard(const SignalGuard&) = delete;
    SignalGuard& operator=(const SignalGuard&) = delete;

private:
    int slot_ = -1;
};

// --- writing -----------------------------------------------------------------

// An ostream buffer over a file descriptor that keeps the errno of a failed
// write, so the error can say why ("File too large"), which std::ofstream
// does not.
class FileBuf : public std::streambuf {
public:
    FileBuf(int fd, long pause_ms) : fd_(fd), pause_ms_(pause_ms) { setp(buf_, buf_ + sizeof buf_); }
    int error() const { return error_; }

protected:
    int_type overflow(int_type c) override {
        if (!drain()) return traits_type::eof();
        if (!traits_type::eq_int_type(c, traits_type::eof())) {
            *pptr() = traits_type::to_char_type(c);
            pbump(1);
        }
        return traits_type::not_eof(c);
    }
    int sync() override { return drain() ? 0 : -1; }
    // A block at least as large as the buffer goes to the file as it is,
    // after what is buffered: no copy through the buffer.
    std::streamsize xsputn(const char* s, std::streamsize n) override {
        if (n < std::streamsize(sizeof buf_)) return std::streambuf::xsputn(s, n);
        if (!drain() || !put(s, std::size_t(n))) return 0;
        return n;
    }

private:
    bool put(const char* p, std::size_t size) {
        for (const char* end = p + size; p < end;) {
            const ssize_t n = ::write(fd_, p, std::size_t(end - p));
            if (n < 0 && errno == EINTR) continue;
            if (n < 0) {
                error_ = errno;
                return false;
            }
            p += n;
        }
        if (pause_ms_ > 0 && size > 0) {
            // Tests only (VKISO_TEST_PAUSE_WRITE_MS): hold still mid-write, once.
            const timespec t{pause_ms_ / 1000, pause_ms_ % 1000 * 1000000};
            ::nanosleep(&t, nullptr);
            pause_ms_ = 0;
        }
        return true;
    }

    bool drain() {
        if (!put(pbase(), std::size_t(pptr() - pbase()))) return false;
        setp(buf_, buf_ + sizeof buf_);
        return true;
    }

    int fd_;
    long pause_ms_;
    int error_ = 0;
    char buf_[1 << 16];
};

}  // namespace

std::filesystem::path link_target(const std::filesystem::path& path) {
    std::filesystem::path target = path;
    std::error_code ec;
    for (int hops = 0; std::filesystem::is_symlink(std::filesystem::symlink_status(target, ec)); ++hops) {
        if (hops == 40) throw Error("cannot write '" + path.string() + "': too many levels of symbolic links");
        const std::filesystem::path next = std::filesystem::read_symlink(target, ec);
        if (ec) throw Error("cannot write '" + path.string() + "': " + ec.message());
        target = next.is_absolute() ? next : target.parent_path() / next;
    }
    return target;
}

struct TemporaryGuard::Impl {
    explicit Impl(const std::string& tmp) : guard(tmp) {}
    SignalGuard guard;
};
TemporaryGuard::TemporaryGuard(const std::string& tmp) : impl_(std::make_unique<Impl>(tmp)) {}
TemporaryGuard::~TemporaryGuard() = default;

void write_atomically(const std::filesystem::path& path, const std::function<void(std::ostream&)>& write) {
    const std::filesystem::path target = link_target(path);
    const std::string tmp = target.string() + ".tmp-" + std::to_string(::getpid());
    const SignalGuard guard(tmp);  // before the file exists, so no signal can leave it behind
    auto fail = [&](const std::string& why) {
        ::unlink(tmp.c_str());
        throw Error("cannot write '" + path.string() + "': " + why);
    };
    // O_NOFOLLOW: never write through a link planted at the temporary's name.
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC | O_NOFOLLOW, 0666);
    if (fd < 0) fail(std::strerror(errno));
    const char* pause = std::getenv("VKISO_TEST_PAUSE_WRITE_MS");
    FileBuf buf(fd, pause ? std::atol(pause) : 0);
    std::ostream out(&buf);
    std::string error;
    try {
        write(out);
        out.flush();
        if (!out) error = buf.error() ? std::strerror(buf.error()) : "write failed";
    } catch (const std::exception& e) {
        error = e.what();
    } catch (...) {
        ::close(fd);
        ::unlink(tmp.c_str());
        throw;
    }
    // close can report what write did not (a full disk over NFS, a quota).
    if (::close(fd) != 0 && error.empty()) error = std::strerror(errno);
    if (!error.empty()) fail(error);
    if (::rename(tmp.c_str(), target.c_str()) != 0) fail(std::strerror(errno));
}

PendingFiles::~PendingFiles() {
    std::error_code ignored;
    for (const Entry& e : entries_) std::filesystem::remove(e.tmp, ignored);
}

void PendingFiles::add(const std::filesystem::path& path, const std::function<void(const std::filesystem::path&)>& write) {
    const std::filesystem::path target = link_target(path);  // a link stays, as the writers keep it
    // Appended, not "." + string: GCC 12's -O3 warns falsely (-Wrestrict) on that (GCC bug 105651).
    std::string name = ".";
    name += target.stem().string() + "." + tag_ + "-" + std::to_string(::getpid()) + target.extension().string();
    const std::filesystem::path tmp = target.parent_path() / name;
    entries_.push_back({tmp, target, std::make_unique<TemporaryGuard>(tmp.string())});
    write(tmp);  // on a throw, the destructor removes what it left
}

void PendingFiles::commit() {
    for (std::size_t i = 0; i < entries_.size(); ++i) {
        std::error_code ec;
        std::filesystem::rename(entries_[i].tmp, entries_[i].target, ec);
        if (ec) throw Error("cannot write '" + entries_[i].target.string() + "': " + ec.message());
        entries_[i].tmp.clear();  // in place: nothing to remove
    }
    entries_.clear();
}

SpillFile::SpillFile(const std::filesystem::path& near, const std::string& tag, std::size_t buffer_bytes)
    : near_(near), buffer_(std::max<std::size_t>(buffer_bytes, 4096)) {
    const std::filesystem::path target = link_target(near);
    std::string name = ".";  // appended: see PendingFiles::add
    name += target.filename().string() + "." + tag + "-" + std::to_string(::getpid());
    path_ = target.parent_path() / name;
    guard_ = std::make_unique<TemporaryGuard>(path_.string());  // before the file exists
    fd_ = ::open(path_.c_str(), O_RDWR | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
    if (fd_ < 0) throw Error("cannot write '" + near_.string() + "': " + path_.string() + ": " + std::strerror(errno));
}

SpillFile::~SpillFile() {
    if (fd_ >= 0) ::close(fd_);
    ::unlink(path_.c_str());
}

void SpillFile::flush() {
    for (std::size_t at = 0; at < used_;) {
        const ssize_t n = ::write(fd_, buffer_.data() + at, used_ - at);
        if (n < 0 && errno == EINTR) continue;
        if (n < 0) throw Error("cannot write '" + near_.string() + "': " + std::strerror(errno));
        at += std::size_t(n);
    }
    used_ = 0;
}

void SpillFile::append(const void* data, std::size_t size) {
    const auto* from = static_cast<const char*>(data);
    size_ += size;
    while (size > 0) {
        const std::size_t n = std::min(size, buffer_.size() - used_);
        std::memcpy(buffer_.data() + used_, from, n);
        used_ += n, from += n, size -= n;
        if (used_ == buffer_.size()) flush();
    }
}

void SpillFile::copy_to(std::ostream& out, const std::function<void(std::size_t)>& progress) {
    flush();
    std::size_t done = 0;
    while (done < size_) {
        const ssize_t n = ::pread(fd_, buffer_.data(), std::min(buffer_.size(), size_ - done), off_t(done));
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) throw Error("cannot write '" + near_.string() + "': reading back " + path_.string() + ": " +
                                (n < 0 ? std::strerror(errno) : "shorter than written"));
        out.write(buffer_.data(), n);
        done += std::size_t(n);
        if (progress) progress(done);
    }
}

}  // namespace vkiso::io
