// Times io::read_volume_file (the reader and the volume's validation, the
// page cache warm) on each path given: the best and the median of --runs
// reads after two unmeasured ones. bench/tiff_vs_nifti.sh runs it on ch2
// written as NIfTI and as TIFF (issue 28's target: TIFF at most 1.5x NIfTI).
#include <io/volume/volume_readers.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

int main(int argc, char** argv) {
    int runs = 15, first = 1;
    if (argc > 2 && std::strcmp(argv[1], "--runs") == 0) runs = std::max(1, std::atoi(argv[2])), first = 3;
    if (first >= argc) {
        std::fprintf(stderr, "usage: %s [--runs N] VOLUME...\n", argv[0]);
        return 2;
    }
    try {
        for (int a = first; a < argc; ++a) {
            std::vector<double> seconds;
            std::size_t samples = 0;
            for (int r = 0; r < runs + 2; ++r) {
                const auto start = std::chrono::steady_clock::now();
                const auto f = vkiso::io::read_volume_file(argv[a]);
                const auto end = std::chrono::steady_clock::now();
                samples = f.volume.size();
                if (r >= 2) seconds.push_back(std::chrono::duration<double>(end - start).count());
            }
            std::sort(seconds.begin(), seconds.end());
            std::printf("%-40s %zu samples  best %.2f ms  median %.2f ms\n", argv[a], samples, seconds[0] * 1e3,
                        seconds[seconds.size() / 2] * 1e3);
        }
    } catch (const vkiso::Error& e) {
        std::fprintf(stderr, "read_bench: %s\n", e.what());
        return 1;
    }
}
