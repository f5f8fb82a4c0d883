// Times the GPU's passes by name: a pair of timestamps around what a pass
// records, taken from a pool that each submission starts afresh, and added
// to the PassReport's entry of that name once the submission is done. The
// host's own stages (the copies of samples and of the mesh) are added by
// name too, so a new pass is timed by naming it where it is recorded.
#pragma once

#include "vulkan.hpp"

#include <vkiso/gpu.hpp>

#include <string>
#include <vector>

namespace vkiso::gpu {

// `seconds` added to the entry `name` of report.passes, appended where
// there is none yet.
void add_seconds(PassReport& report, const std::string& name, double seconds);
// `n` added to the entry `name` of report.counts, likewise.
void add_count(PassReport& report, const std::string& name, std::uint64_t n);

class PassTimer {
public:
    explicit PassTimer(const Context& context);
    // Times into `report` from now on; nullptr times nothing and records
    // no commands (record() into the caller's command buffer, upload()).
    void attach(PassReport* report) { report_ = report; }
    bool attached() const { return report_ != nullptr; }
    // At the start of a submission: its queries reset.
    void start(VkCommandBuffer cmd);
    // The commands `record` records, timed as pass `name`: a timestamp
    // before them (top of pipe) and one after the compute shaders.
    template <class Record>
    void time(VkCommandBuffer cmd, const char* name, Record record) {
        begin(cmd, name);
        record();
        end(cmd);
    }
    // Once the submission is done: the time of each pass timed in it added
    // to its name.
    void collect();
    // Host time, added to `name` at once.
    void add(const char* name, double seconds) {
        if (report_) add_seconds(*report_, name, seconds);
    }

private:
    void begin(VkCommandBuffer cmd, const char* name);
    void end(VkCommandBuffer cmd);
    // Pairs of queries a submission may take (8 passes are timed in one today).
    static constexpr std::uint32_t kPairs = 16;

    VkDevice device_ = VK_NULL_HANDLE;
    double period_s_ = 0;
    QueryPool pool_;  // none where the queue writes no timestamps
    PassReport* report_ = nullptr;
    std::vector<const char*> names_;  // of the submission's pairs, in order
};

}  // namespace vkiso::gpu
