// After extracting (docs/postprocess.md): a noisy sphere's surface on the
// CPU, then its largest component, 10 Taubin iterations, decimation to a
// quarter and a render-ready order, in vkiso's one fixed order.
#include <vkiso/post.hpp>
#include <vkiso/vkiso.hpp>

#include <cmath>
#include <cstdio>
#include <exception>

int main() {
    try {
        // 40^3 samples, a sphere of radius 14 with ripples, and a speck beside it.
        vkiso::Volume volume;
        volume.nx = volume.ny = volume.nz = 40;
        volume.samples.resize(volume.size());
        for (std::size_t k = 0; k < volume.nz; ++k)
            for (std::size_t j = 0; j < volume.ny; ++j)
                for (std::size_t i = 0; i < volume.nx; ++i) {
                    const glm::vec3 p = glm::vec3(i, j, k) - glm::vec3(18.0f);
                    const float sphere = std::sqrt(glm::dot(p, p)) - 14.0f + 0.3f * std::sin(2.0f * p.x) * std::sin(2.0f * p.y);
                    const glm::vec3 q = glm::vec3(i, j, k) - glm::vec3(36.0f);
                    const float speck = std::sqrt(glm::dot(q, q)) - 1.5f;
                    volume.samples[volume.index(i, j, k)] = std::min(sphere, speck);
                }
        vkiso::ExtractOptions options;
        options.device = "cpu";
        const vkiso::Mesh mesh = vkiso::extract(volume, options);

        vkiso::PostOptions post;
        post.largest = true;
        post.smooth = 10;
        post.decimate = 0.25;
        post.optimize = true;
        const vkiso::GridFaces faces = vkiso::grid_faces(volume);
        vkiso::PostInfo info;
        const vkiso::Mesh out = vkiso::post_process(mesh, post, &faces, &info);

        std::printf("device cpu\ncomponents %zu -> %zu\n", info.components_before, info.components_after);
        std::printf("decimation error %.4f\nACMR %.3f -> %.3f\n", info.decimation.error, info.optimization.before.acmr,
                    info.optimization.after.acmr);
        std::printf("vertices %zu\ntriangles %zu\n", out.vertex_count(), out.triangle_count());
        return info.components_after == 1 && out.triangle_count() <= mesh.triangle_count() / 4 ? 0 : 1;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "post_sphere: %s\n", e.what());
        return 1;
    }
}
