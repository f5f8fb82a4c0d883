#include "volume_stats.hpp"

#include <core/samples.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace vkiso::io {

namespace {

constexpr int kBins = 256;

// Otsu (1979), "A threshold selection method from gray-level histograms".
template <class T>
double otsu(const T* s, std::size_t size, float lo, float hi) {
    if (!(hi > lo)) return lo;
    const double width = (double(hi) - double(lo)) / kBins;
    std::vector<double> count(kBins), sum(kBins);
    std::vector<float> bin_min(kBins, std::numeric_limits<float>::infinity()),
        bin_max(kBins, -std::numeric_limits<float>::infinity());
    for (std::size_t q = 0; q < size; ++q) {
        const float v = float(s[q]);
        const int b = std::min(kBins - 1, int((double(v) - lo) / width));
        count[b] += 1;
        sum[b] += v;
        bin_min[b] = std::min(bin_min[b], v);
        bin_max[b] = std::max(bin_max[b], v);
    }
    const double n = double(size);
    double total = 0;
    for (double x : sum) total += x;
    double w0 = 0, s0 = 0, best = -1;
    int split = 0;  // class 0 is bins [0, split]
    for (int k = 0; k + 1 < kBins; ++k) {
        w0 += count[k];
        s0 += sum[k];
        if (w0 == 0 || w0 == n) continue;
        const double m0 = s0 / w0, m1 = (total - s0) / (n - w0);
        const double between = w0 * (n - w0) * (m0 - m1) * (m0 - m1);
        if (between > best) best = between, split = k;
    }
    float below = -std::numeric_limits<float>::infinity(), above = std::numeric_limits<float>::infinity();
    for (int k = 0; k <= split; ++k) below = std::max(below, bin_max[k]);
    for (int k = split + 1; k < kBins; ++k) above = std::min(above, bin_min[k]);
    return 0.5 * (double(below) + double(above));
}

// The statistics of `n` samples of any type, each read as its float value
// (exact), so every type gives what its float copy would.
template <class T>
VolumeStats stats_of(const T* s, std::size_t n) {
    VolumeStats st;
    const auto [lo, hi] = std::minmax_element(s, s + n);
    st.min = float(*lo);
    st.max = float(*hi);
    double sum = 0;
    for (std::size_t q = 0; q < n; ++q) sum += float(s[q]);
    st.mean = sum / double(n);

    std::vector<T> sorted(s, s + n);  // in the samples' own type
    // Increasing levels: each nth_element only needs the part above the last.
    std::size_t done = 0;
    for (std::size_t q = 0; q < kQuantileLevels.size(); ++q) {
        const double h = double(n - 1) * kQuantileLevels[q];
        const std::size_t i = std::size_t(std::floor(h));
        std::nth_element(sorted.begin() + std::ptrdiff_t(done), sorted.begin() + std::ptrdiff_t(i), sorted.end());
        const double a = float(sorted[i]);
        const double b = i + 1 < n ? float(*std::min_element(sorted.begin() + std::ptrdiff_t(i) + 1, sorted.end())) : a;
        st.quantiles[q] = a + (h - double(i)) * (b - a);
        done = i;
    }
    st.otsu = otsu(s, n, st.min, st.max);
    return st;
}

}  // namespace

VolumeStats volume_stats(const VolumeView& volume) {
    if (!volume.data || volume.size() == 0) throw Error("volume_stats: the volume has no samples");
    return visit_sample_type(volume.type, [&](auto tag) {
        return stats_of(static_cast<const decltype(tag)*>(volume.data), volume.size());
    });
}

}  // namespace vkiso::io
