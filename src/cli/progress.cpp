#include "progress.hpp"

#include <algorithm>
#include <cstdio>
#include <unistd.h>

namespace vkiso {

Progress::Progress(bool enabled, int fd, std::chrono::milliseconds delay)
    : fd_(fd), active_(enabled && ::isatty(fd) == 1), delay_(delay) {
    if (active_) thread_ = std::thread([this] { draw_loop(); });
}

Progress::~Progress() {
    if (!active_) return;
    {
        std::lock_guard lock(mutex_);
        stop_ = true;
    }
    wake_.notify_all();
    thread_.join();
    if (drawn_) {
        const char clear[] = "\r\033[K";
        [[maybe_unused]] const auto n = ::write(fd_, clear, sizeof clear - 1);
    }
}

void Progress::stage(const std::string& name) {
    std::lock_guard lock(mutex_);
    stage_ = name;
    fraction_ = -1.0;
}

void Progress::update(double fraction) { fraction_ = std::clamp(fraction, 0.0, 1.0); }

io::ProgressFn Progress::callback() {
    return [this](double f) { update(f); };
}

void Progress::draw_loop() {
    std::unique_lock lock(mutex_);
    while (!stop_) {
        wake_.wait_for(lock, std::chrono::milliseconds(100));
        if (stop_) break;
        const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
        if (seconds * 1000 >= double(delay_.count())) draw(seconds);
    }
}

// Called with mutex_ held.
void Progress::draw(double seconds) {
    char line[160];
    const double f = fraction_;
    int n;
    if (f >= 0) {
        constexpr int kWidth = 30;
        char bar[kWidth + 1];
        const int full = int(f * kWidth + 0.5);
        for (int i = 0; i < kWidth; ++i) bar[i] = i < full ? '#' : '-';
        bar[kWidth] = 0;
        n = std::snprintf(line, sizeof line, "\r\033[K%.60s [%s] %3d%%  %.1f s", stage_.c_str(), bar, int(f * 100),
                          seconds);
    } else {
        n = std::snprintf(line, sizeof line, "\r\033[K%.60s ...  %.1f s", stage_.c_str(), seconds);
    }
    if (n > 0) {
        [[maybe_unused]] const auto w = ::write(fd_, line, std::size_t(std::min<int>(n, sizeof line - 1)));
        drawn_ = true;
    }
}

}  // namespace vkiso
