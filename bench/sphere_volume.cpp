// Writes a sparse u8 sphere as a headerless raw file, a plane at a time, for
// the streamed-extraction figures in docs/performance.md: 0 outside, 255
// inside, a ramp of a few samples across the surface (radius 0.4 of the
// shortest side), as tests/stream_extract_test.cpp makes it.
//
//   c++ -O2 -o sphere_volume bench/sphere_volume.cpp
//   ./sphere_volume NX NY NZ OUT.raw
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

int main(int argc, char** argv) {
    if (argc != 5) {
        std::fprintf(stderr, "usage: sphere_volume NX NY NZ OUT.raw\n");
        return 2;
    }
    const long nx = std::atol(argv[1]), ny = std::atol(argv[2]), nz = std::atol(argv[3]);
    std::FILE* out = std::fopen(argv[4], "wb");
    if (!out || nx < 2 || ny < 2 || nz < 2) return 1;
    const double cx = 0.5 * double(nx) + 0.3, cy = 0.5 * double(ny), cz = 0.5 * double(nz) - 0.2;
    const double r = 0.4 * double(std::min({nx, ny, nz}));
    std::vector<unsigned char> plane(std::size_t(nx * ny));
    for (long k = 0; k < nz; ++k) {
        for (long j = 0; j < ny; ++j)
            for (long i = 0; i < nx; ++i) {
                const double d = std::sqrt((double(i) - cx) * (double(i) - cx) + (double(j) - cy) * (double(j) - cy) +
                                           (double(k) - cz) * (double(k) - cz));
                const double v = 128.0 + (r - d) * 40.0;
                plane[std::size_t(i + nx * j)] = static_cast<unsigned char>(v < 0 ? 0 : v > 255 ? 255 : v);
            }
        if (std::fwrite(plane.data(), 1, plane.size(), out) != plane.size()) return 1;
    }
    return std::fclose(out) == 0 ? 0 : 1;
}
