// A small fork-join helper: runs fn(begin, end) or fn(begin, end, worker)
// over [0, n) in chunks taken from a shared counter, on a pool's threads
// (the caller's among them, worker 0).
#pragma once

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <type_traits>
#include <vector>

#include <vkiso/vkiso.hpp>

namespace vkiso {

inline unsigned thread_count(unsigned requested) {
    if (requested) return requested;
    const unsigned n = std::thread::hardware_concurrency();
    return n ? n : 1;
}

// Workers beyond this many per hardware thread only cost memory and
// switching; a typo's count (30000) would exhaust what the system lets a
// process start.
inline constexpr unsigned kThreadsPerHardwareThread = 8;

// thread_count(requested) after checking it against the machine: throws
// vkiso::Error "WHO: NAME N: at most M on this machine (K hardware threads)".
// `name` is how the caller's input spells it ("--threads" on a command line).
inline unsigned checked_thread_count(unsigned requested, const std::string& who, const std::string& name = "threads") {
    const unsigned most = kThreadsPerHardwareThread * thread_count(0);
    if (requested > most)
        throw Error(who + ": " + name + " " + std::to_string(requested) + ": at most " + std::to_string(most) +
                    " on this machine (" + std::to_string(thread_count(0)) + " hardware threads)");
    return thread_count(requested);
}

// The error when the system refuses to start a thread (std::system_error, or
// std::bad_alloc for its stack).
inline Error thread_start_error(unsigned threads, const std::string& who, const std::exception& e) {
    return Error(who + ": cannot start " + std::to_string(threads) + " threads (" + e.what() + ")");
}

// Runs work() on `threads` threads, the caller's among them, and returns when
// every one has returned; work must not throw. The helpers wait until all
// have started: where the system refuses one, none runs work, and
// thread_start_error is thrown once the started ones have ended.
template <class Work>
void run_on_threads(unsigned threads, const std::string& who, const Work& work) {
    std::atomic<int> go{0};  // 0: wait, 1: run, -1: give up
    std::vector<std::thread> helpers;
    std::exception_ptr refused;
    try {
        helpers.reserve(threads > 0 ? threads - 1 : 0);
        for (unsigned t = 1; t < threads; ++t)
            helpers.emplace_back([&] {
                go.wait(0);
                if (go.load() == 1) work();
            });
    } catch (const std::exception&) {
        refused = std::current_exception();
    }
    go.store(refused ? -1 : 1);
    go.notify_all();
    if (!refused) work();
    for (std::thread& h : helpers) h.join();
    if (refused) {
        try {
            std::rethrow_exception(refused);
        } catch (const std::exception& e) {
            throw thread_start_error(threads, who, e);
        }
    }
}

// Threads kept for a run of passes: an extraction's passes, or all of a
// resident volume's extractions, wake them instead of each pass spawning
// its own (a spawn costs about 50-100 us, as much as a pass on a sparse
// surface at a new iso).
class Pool {
public:
    // Throws thread_start_error where the system refuses a thread.
    explicit Pool(unsigned threads) : threads_(threads ? threads : 1) {
        try {
            helpers_.reserve(threads_ - 1);
            for (unsigned t = 1; t < threads_; ++t) helpers_.emplace_back([this, t] { serve(t); });
        } catch (const std::exception& e) {
            stop();  // the destructor does not run for a constructor that throws
            throw thread_start_error(threads_, "cpu", e);
        }
    }
    ~Pool() { stop(); }
    Pool(const Pool&) = delete;
    Pool& operator=(const Pool&) = delete;

    unsigned size() const { return threads_; }

    // job(worker) for worker 0 .. workers - 1 (at most size()), the caller
    // being worker 0; returns when every one has returned. job must not throw.
    void run(unsigned workers, const std::function<void(unsigned)>& job) {
        workers = std::min(workers, threads_);
        if (workers <= 1) {
            job(0);
            return;
        }
        {
            const std::lock_guard<std::mutex> lock(mutex_);
            job_ = &job;
            workers_ = workers;
            pending_ = workers - 1;
            ++generation_;
        }
        wake_.notify_all();
        job(0);
        std::unique_lock<std::mutex> lock(mutex_);
        done_.wait(lock, [&] { return pending_ == 0; });
        job_ = nullptr;
    }

private:
    void stop() {
        {
            const std::lock_guard<std::mutex> lock(mutex_);
            stop_ = true;
        }
        wake_.notify_all();
        for (std::thread& h : helpers_) h.join();
    }

    void serve(unsigned t) {
        std::uint64_t seen = 0;
        for (;;) {
            const std::function<void(unsigned)>* job = nullptr;
            {
                std::unique_lock<std::mutex> lock(mutex_);
                wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
                if (stop_) return;
                seen = generation_;
                if (t >= workers_) continue;  // not needed this time
                job = job_;
            }
            (*job)(t);
            const std::lock_guard<std::mutex> lock(mutex_);
            if (--pending_ == 0) done_.notify_one();
        }
    }

    unsigned threads_;
    std::vector<std::thread> helpers_;
    std::mutex mutex_;
    std::condition_variable wake_, done_;
    const std::function<void(unsigned)>* job_ = nullptr;
    unsigned workers_ = 0, pending_ = 0;
    std::uint64_t generation_ = 0;
    bool stop_ = false;
};

template <class Fn>
void parallel_for(std::size_t n, std::size_t chunk, Pool& pool, Fn fn) {
    if (n == 0) return;
    chunk = std::max<std::size_t>(chunk, 1);
    const std::size_t chunks = (n + chunk - 1) / chunk;
    const unsigned workers = unsigned(std::min<std::size_t>(pool.size(), chunks));
    std::atomic<std::size_t> next{0};
    std::exception_ptr error;
    std::mutex error_mutex;
    const std::function<void(unsigned)> work = [&](unsigned worker) {
        try {
            for (std::size_t c; (c = next.fetch_add(1, std::memory_order_relaxed)) < chunks;) {
                if constexpr (std::is_invocable_v<Fn&, std::size_t, std::size_t, unsigned>)
                    fn(c * chunk, std::min(n, (c + 1) * chunk), worker);
                else
                    fn(c * chunk, std::min(n, (c + 1) * chunk));
            }
        } catch (...) {
            const std::lock_guard<std::mutex> lock(error_mutex);
            if (!error) error = std::current_exception();
            next.store(chunks);
        }
    };
    pool.run(workers, work);
    if (error) std::rethrow_exception(error);
}

}  // namespace vkiso
