// Shared by the volume fuzzers: once a whole read succeeds, a span of its
// planes read on its own (the path vkiso-mpi takes) must be exactly those
// planes, byte for byte, with the same spacing and origin; else abort, which
// libFuzzer reports as a bug.
#pragma once

#include <io/volume/volume_formats.hpp>

#include <cstdint>
#include <cstdlib>
#include <cstring>

namespace vkiso::fuzz {

template <typename Parse>
void check_planes(const io::VolumeFile& whole, std::uint8_t seed, Parse parse_planes) {
    const Volume& w = whole.volume;
    const std::size_t begin = seed % (w.nz + 1), end = begin + (seed / 16) % (w.nz - begin + 1);
    const io::PlaneSpan span{begin, end};
    const io::VolumeFile part = parse_planes(&span);
    const std::size_t plane = w.nx * w.ny * sample_size(w.type);
    const Volume& p = part.volume;
    if (p.nx != w.nx || p.ny != w.ny || p.nz != end - begin || p.type != w.type || p.spacing != w.spacing ||
        p.origin != w.origin || part.grid[2] != w.nz ||
        (p.nz && std::memcmp(p.data(), static_cast<const char*>(w.data()) + begin * plane, p.nz * plane) != 0))
        std::abort();
}

}  // namespace vkiso::fuzz
