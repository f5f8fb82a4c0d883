// The steps in vkiso extract's one fixed order (docs/postprocess.md):
// components, smoothing, decimation, render-ready order.
#include <vkiso/post.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>

namespace vkiso {

void validate(const PostOptions& o) {
    if (o.smooth > 0 && o.smooth_sinc > 0) throw Error("post: smooth and smooth_sinc are exclusive: give one");
    if (!(o.sinc_pass_band > 0 && o.sinc_pass_band < 2))
        throw Error("post: sinc_pass_band " + std::to_string(o.sinc_pass_band) + " is not in (0, 2)");
    if (!(o.decimate > 0 && o.decimate <= 1)) throw Error("post: decimate " + std::to_string(o.decimate) + " is not in (0, 1]");
    if (!(o.max_error >= 0 && std::isfinite(o.max_error)))
        throw Error("post: max_error " + std::to_string(o.max_error) + " is not a finite number >= 0");
    if (!(o.max_deviation == DecimateOptions::kMeanEdge || (o.max_deviation >= 0 && std::isfinite(o.max_deviation))))
        throw Error("post: max_deviation " + std::to_string(o.max_deviation) + " is not a finite number >= 0");
    if (!(o.unit_scale > 0 && std::isfinite(o.unit_scale)))
        throw Error("post: unit_scale " + std::to_string(o.unit_scale) + " is not a finite number > 0");
}

Mesh post_process(Mesh mesh, const PostOptions& o, const GridFaces* faces, PostInfo* info) {
    validate(o);
    const auto start = std::chrono::steady_clock::now();
    PostInfo result;
    // 1. Components.
    if (o.largest || o.min_component > 0 || o.fill_cavities) {
        auto count = [](const Mesh& m) {
            std::uint32_t n = 0;
            for (std::uint32_t l : component_labels(m)) n = std::max(n, l + 1);
            return std::size_t(n);
        };
        result.components_before = count(mesh);
        if (o.fill_cavities) mesh = fill_cavities(mesh);
        if (o.min_component > 0) mesh = drop_small_components(mesh, o.min_component);
        if (o.largest) mesh = keep_largest_component(mesh);
        result.components_after = count(mesh);
    }
    // 2. Smoothing.
    if (o.smooth > 0) smooth_taubin(mesh, TaubinOptions{o.smooth, 0.5, 0.1, o.threads}, faces);
    if (o.smooth_sinc > 0) smooth_windowed_sinc(mesh, SincOptions{o.smooth_sinc, o.sinc_pass_band, o.threads}, faces);
    // 3. Decimation.
    if (o.decimate < 1.0 || o.max_error > 0.0) {
        mesh = decimate(mesh, DecimateOptions{o.decimate, o.max_error, o.unit_scale, o.max_deviation, o.threads}, &result.decimation);
        result.decimated = true;
    }
    // 4. Render-ready order.
    if (o.optimize) {
        mesh = optimize_for_rendering(mesh, &result.optimization);
        result.optimized = true;
    }
    result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (info) *info = result;
    return mesh;
}

Mesh clean_smooth_decimate(Mesh mesh, const GridFaces* faces, double ratio) {
    PostOptions o;
    o.largest = true;
    o.smooth_sinc = 20;
    o.decimate = ratio;
    return post_process(std::move(mesh), o, faces);
}

}  // namespace vkiso
