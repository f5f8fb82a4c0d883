// Fields that tell a device that keeps fp32 denormals from one that flushes
// them (SPEC §3): denormal samples, and normal samples so close to the
// smallest normal float that their sums and differences are denormal.
#pragma once

#include <vkiso/vkiso.hpp>

#include <bit>
#include <cstdint>
#include <random>

namespace vkiso::test {

inline Volume denormal_field(std::size_t nx, std::size_t ny, std::size_t nz, std::uint32_t seed) {
    Volume v;
    v.nx = nx;
    v.ny = ny;
    v.nz = nz;
    v.samples.assign(v.size(), 1.0f);  // a border outside iso 0 keeps the surface closed
    std::mt19937 rng(seed);
    std::uniform_int_distribution<std::uint32_t> mantissa(1, (1u << 23) - 1), kind(0, 9), sign(0, 1);
    for (std::size_t k = 1; k + 1 < nz; ++k)
        for (std::size_t j = 1; j + 1 < ny; ++j)
            for (std::size_t i = 1; i + 1 < nx; ++i) {
                const std::uint32_t s = sign(rng) << 31, c = kind(rng);
                std::uint32_t bits;
                if (c < 4) bits = mantissa(rng);                       // a denormal
                else if (c < 8) bits = (1u << 23) | mantissa(rng);      // just above the smallest normal
                else if (c < 9) bits = 0;                               // a zero
                else bits = std::bit_cast<std::uint32_t>(1.0f);         // clearly outside
                v.samples[v.index(i, j, k)] = std::bit_cast<float>(s | bits);
            }
    return v;
}

}  // namespace vkiso::test
