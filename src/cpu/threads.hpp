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
#include <thread>
#include <type_traits>
#include <vector>

namespace vkiso::cpu {

inline unsigned thread_count(unsigned requested) {
    if (requested) return requested;
    const unsigned n = std::thread::hardware_concurrency();
    return n ? n : 1;
}

// Threads kept for a run of passes: an extraction's passes, or all of a
// resident volume's extractions, wake them instead of each pass spawning
// its own (a spawn costs about 50-100 us, as much as a pass on a sparse
// surface at a new iso).
class Pool {
public:
    explicit Pool(unsigned threads) : threads_(threads ? threads : 1) {
        helpers_.reserve(threads_ - 1);
        for (unsigned t = 1; t < threads_; ++t) helpers_.emplace_back([this, t] { serve(t); });
    }
    ~Pool() {
        {
            const std::lock_guard<std::mutex> lock(mutex_);
            stop_ = true;
        }
        wake_.notify_all();
        for (std::thread& h : helpers_) h.join();
    }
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

}  // namespace vkiso::cpu
