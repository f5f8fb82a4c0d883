// A small fork-join helper: runs fn(begin, end) or fn(begin, end, worker)
// over [0, n) in chunks taken from a shared counter, on `threads` threads
// (the caller's among them, worker 0).
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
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

template <class Fn>
void parallel_for(std::size_t n, std::size_t chunk, unsigned threads, Fn fn) {
    if (n == 0) return;
    chunk = std::max<std::size_t>(chunk, 1);
    const std::size_t chunks = (n + chunk - 1) / chunk;
    const unsigned workers = unsigned(std::min<std::size_t>(threads, chunks));
    std::atomic<std::size_t> next{0};
    std::exception_ptr error;
    std::mutex error_mutex;
    auto work = [&](unsigned worker) {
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
    std::vector<std::thread> pool;
    pool.reserve(workers ? workers - 1 : 0);
    for (unsigned t = 1; t < workers; ++t) pool.emplace_back(work, t);
    work(0);
    for (std::thread& t : pool) t.join();
    if (error) std::rethrow_exception(error);
}

}  // namespace vkiso::cpu
