#include "pass_timer.hpp"

#include "vulkan.hpp"

#include <algorithm>

namespace vkiso::gpu {

namespace {

template <class Entries, class Value>
void add_to(Entries& entries, const std::string& name, Value v) {
    const auto e = std::find_if(entries.begin(), entries.end(), [&](const auto& p) { return p.first == name; });
    if (e == entries.end()) entries.emplace_back(name, v);
    else e->second += v;
}

template <class Value>
Value value_of(const std::vector<std::pair<std::string, Value>>& entries, std::string_view name) {
    const auto e = std::find_if(entries.begin(), entries.end(), [&](const auto& p) { return p.first == name; });
    return e == entries.end() ? Value(0) : e->second;
}

}  // namespace

double PassReport::seconds(std::string_view name) const { return value_of(passes, name); }
std::uint64_t PassReport::count(std::string_view name) const { return value_of(counts, name); }

void add_seconds(PassReport& report, const std::string& name, double seconds) { add_to(report.passes, name, seconds); }
void add_count(PassReport& report, const std::string& name, std::uint64_t n) { add_to(report.counts, name, n); }

PassTimer::PassTimer(const Context& context) : device_(context.device()), period_s_(context.timestamp_period_ns() * 1e-9) {
    if (!context.has_timestamps()) return;
    auto qci = vk_struct<VkQueryPoolCreateInfo>(VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO);
    qci.queryType = VK_QUERY_TYPE_TIMESTAMP;
    qci.queryCount = 2 * kPairs;
    VkQueryPool pool = VK_NULL_HANDLE;
    VKISO_VK_CHECK(vkCreateQueryPool(device_, &qci, nullptr, &pool));
    pool_ = {device_, pool};
}

void PassTimer::start(VkCommandBuffer cmd) {
    names_.clear();
    if (report_ && pool_) vkCmdResetQueryPool(cmd, pool_.get(), 0, 2 * kPairs);
}

void PassTimer::begin(VkCommandBuffer cmd, const char* name) {
    if (!report_ || !pool_) return;
    if (names_.size() == kPairs) throw Error("internal: more than " + std::to_string(kPairs) + " passes timed in one submission");
    vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, pool_.get(), std::uint32_t(2 * names_.size()));
    names_.push_back(name);
}

void PassTimer::end(VkCommandBuffer cmd) {
    if (!report_ || !pool_) return;
    vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, pool_.get(), std::uint32_t(2 * names_.size() - 1));
}

void PassTimer::collect() {
    if (!report_ || !pool_ || names_.empty()) return;
    std::uint64_t ts[2 * kPairs];
    const std::uint32_t queries = std::uint32_t(2 * names_.size());
    VKISO_VK_CHECK(vkGetQueryPoolResults(device_, pool_.get(), 0, queries, queries * sizeof ts[0], ts, sizeof ts[0],
                                         VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT));
    for (std::size_t i = 0; i < names_.size(); ++i) add_seconds(*report_, names_[i], double(ts[2 * i + 1] - ts[2 * i]) * period_s_);
    names_.clear();
}

}  // namespace vkiso::gpu
