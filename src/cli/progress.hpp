// A progress line on a terminal for work that takes a while (SPEC §7 asks
// every command's stderr to hold only its error line otherwise): it draws only
// when its file descriptor is a terminal and the work has run past a delay,
// so quick commands, pipes and logs never see it.
#pragma once

#include <io/progress_fn.hpp>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <string>
#include <thread>

namespace vkiso {

class Progress {
public:
    // Draws on `fd` (stderr by default) when `enabled` and isatty(fd), once the
    // work has run for `delay`, redrawing every tenth of a second.
    explicit Progress(bool enabled, int fd = 2, std::chrono::milliseconds delay = std::chrono::milliseconds(1000));
    // Erases the line if it was drawn.
    ~Progress();
    Progress(const Progress&) = delete;
    Progress& operator=(const Progress&) = delete;

    // Starts a named stage ("reading ch2.nii.gz", "extracting"); its fraction
    // is unknown until update() says it.
    void stage(const std::string& name);
    // The current stage's fraction done, in [0, 1]; any thread may call it.
    void update(double fraction);
    // update() as a callback for the readers; valid while *this lives.
    io::ProgressFn callback();
    // True when this Progress would draw at all (enabled and a terminal).
    bool active() const { return active_; }

private:
    void draw_loop();
    void draw(double seconds);

    const int fd_;
    const bool active_;
    const std::chrono::milliseconds delay_;
    const std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
    std::mutex mutex_;
    std::condition_variable wake_;
    bool stop_ = false;
    bool drawn_ = false;
    std::string stage_;
    std::atomic<double> fraction_{-1.0};  // -1: unknown
    std::thread thread_;
};

}  // namespace vkiso
