// The machine's load average, which every benchmark prints before and after
// its run: a peer that uses every core (Flying Edges) slows more than vkiso
// on a loaded machine, which flatters the ratios, so a run taken above a
// load of 1.5 is flagged.
#pragma once

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>

namespace vkiso::cli {

inline constexpr double kLoadedAbove = 1.5;

// The one-minute load average (/proc/loadavg); NaN where it cannot be read.
inline double load_average() {
    std::ifstream in("/proc/loadavg");
    double one = NAN;
    if (!(in >> one)) return NAN;
    return one;
}

struct LoadAverage {
    double before = NAN, after = NAN;
    bool loaded() const { return before > kLoadedAbove || after > kLoadedAbove; }
    nlohmann::json json() const {
        auto num = [](double v) { return std::isnan(v) ? nlohmann::json(nullptr) : nlohmann::json(v); };
        return {{"before", num(before)}, {"after", num(after)}, {"loaded", loaded()}, {"threshold", kLoadedAbove}};
    }
    std::string line() const {
        char buf[160];
        std::snprintf(buf, sizeof buf, "load average before %.2f, after %.2f%s", before, after,
                      loaded() ? " (above 1.5: a loaded machine; the ratios to multi-threaded peers are flattered)" : "");
        return buf;
    }
};

}  // namespace vkiso::cli
