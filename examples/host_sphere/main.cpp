// The smallest host-side use of vkiso: sample a sphere's signed distance on a
// grid, extract its iso-surface on "auto" (a GPU, else lavapipe, else the CPU)
// and print where it ran and what it made.
#include <vkiso/vkiso.hpp>

#include <cmath>
#include <cstdio>
#include <exception>

int main() {
    try {
        // 32^3 samples one unit apart, centred on the origin; the sphere has
        // radius 12, and its distance is negative inside.
        vkiso::Volume volume;
        volume.nx = volume.ny = volume.nz = 32;
        volume.origin = glm::vec3(-15.5f);
        volume.samples.resize(volume.size());
        for (std::size_t k = 0; k < volume.nz; ++k) {
            for (std::size_t j = 0; j < volume.ny; ++j) {
                for (std::size_t i = 0; i < volume.nx; ++i) {
                    const glm::vec3 p = volume.origin + volume.spacing * glm::vec3(i, j, k);
                    volume.samples[volume.index(i, j, k)] = std::sqrt(p.x * p.x + p.y * p.y + p.z * p.z) - 12.0f;
                }
            }
        }

        vkiso::ExtractOptions options;  // Marching Cubes at iso 0
        options.device = "auto";
        vkiso::ExtractInfo info;
        const vkiso::Mesh mesh = vkiso::extract(volume, options, &info);

        std::printf("device %s\n", info.device.c_str());
        if (!info.fallback.empty()) std::printf("fallback %s\n", info.fallback.c_str());
        std::printf("vertices %zu\ntriangles %zu\n", mesh.vertex_count(), mesh.triangle_count());
        return 0;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "host_sphere: %s\n", e.what());
        return 1;
    }
}
