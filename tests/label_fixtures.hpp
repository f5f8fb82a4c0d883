// Label maps the label tests share (labels_test.cpp, gpu_labels_test.cpp):
// small u8 maps with every kind of cell discrete Marching Cubes meets.
#pragma once

#include <vkiso/vkiso.hpp>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <random>
#include <vector>

namespace vkiso {
namespace {

// A u8 label map of nx x ny x nz samples, sample (i, j, k) being f(i, j, k).
template <class F>
Volume label_map(std::size_t nx, std::size_t ny, std::size_t nz, F f) {
    Volume v = Volume::of_type(SampleType::u8, nx, ny, nz);
    for (std::size_t k = 0; k < nz; ++k)
        for (std::size_t j = 0; j < ny; ++j)
            for (std::size_t i = 0; i < nx; ++i) v.typed[v.index(i, j, k)] = std::byte(f(int(i), int(j), int(k)));
    return v;
}

// Two boxes side by side (labels 1 and 2, touching along x = 8), with a
// border of background.
Volume two_boxes() {
    return label_map(16, 12, 12, [](int i, int j, int k) {
        if (j < 2 || j > 9 || k < 2 || k > 9 || i < 2 || i > 13) return 0;
        return i < 8 ? 1 : 2;
    });
}

// Three labels meeting along a line (the z axis through the middle): three
// wedges of a cylinder.
Volume three_wedges() {
    return label_map(20, 20, 14, [](int i, int j, int k) {
        const double x = i - 9.5, y = j - 9.5;
        if (k < 2 || k > 11 || x * x + y * y > 64) return 0;
        const double a = std::atan2(y, x);
        return a < -1.0 ? 3 : a < 1.2 ? 5 : 7;
    });
}

// Random labels 1-4 on 20^3 inside a border of background: every kind of cell.
Volume random_labels(std::uint32_t seed, int count = 4) {
    std::mt19937 rng(seed);
    std::uniform_int_distribution<int> u(1, count);
    return label_map(20, 20, 20, [&](int i, int j, int k) {
        return i == 0 || j == 0 || k == 0 || i == 19 || j == 19 || k == 19 ? 0 : u(rng);
    });
}

std::vector<float> values_of(const VolumeView& v) {
    std::vector<float> out;
    for (const std::int64_t l : labels_present(v)) out.push_back(float(l));
    return out;
}

}  // namespace
}  // namespace vkiso
