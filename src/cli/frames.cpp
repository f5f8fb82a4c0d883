// vkiso extract FILE --volume all: a time series' volumes, one mesh each,
// through one device (issue 28, docs/formats.md "Time series").
#include "frames.hpp"

#include "json_out.hpp"
#include "progress.hpp"

#include <io/atomic_file.hpp>
#include <io/mesh/mesh_writers.hpp>
#include <io/volume/volume_readers.hpp>
#include <measure/measure.hpp>

#include <glm/matrix.hpp>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>

namespace vkiso::cli {

namespace {

using Clock = std::chrono::steady_clock;

std::string with_volume(std::string out, std::size_t t) {
    const std::string field = "{t}", index = std::to_string(t);
    for (std::size_t p = 0; (p = out.find(field, p)) != std::string::npos; p += index.size()) out.replace(p, field.size(), index);
    return out;
}

// One volume's mesh, as `extract` makes it of a 3-D file holding that
// volume: extracted on the grid, measured there, then mapped into the
// output space and faced out of the object.
struct FrameMesh {
    Mesh mesh;
    double area = 0, below = 0, above = 0;
    ExtractInfo info;
    std::array<std::size_t, 3> grid{};
};

FrameMesh extract_frame(Device& device, Volume volume, const ExtractOptions& options, Inside inside) {
    FrameMesh f;
    VolumeView grid_view = volume;
    grid_view.frame = glm::dmat4(1.0);
    f.mesh = device.extract(grid_view, options, &f.info);
    f.grid = {volume.nx, volume.ny, volume.nz};
    const measure::Box box = measure::grid_box(volume);
    const bool hi_corner_below = volume.at(f.grid[0] - 1, f.grid[1] - 1, f.grid[2] - 1) < options.iso;
    const glm::dmat4 world = volume.frame;
    volume = Volume{};
    const measure::SurfaceFigures figures = measure::surface_figures(f.mesh, box, hi_corner_below);
    const double det = std::abs(glm::determinant(glm::dmat3(world)));
    transform_mesh(f.mesh, world);
    if (inside == Inside::above) reverse_facing(f.mesh);
    f.area = world != glm::dmat4(1.0) ? measure::surface_area(f.mesh) : figures.area;
    f.below = figures.volume * det;
    f.above = measure::box_volume(box) * det - f.below;
    return f;
}

}  // namespace

void run_extract_frames(const FramesExtract& a) {
    const auto start = Clock::now();
    const io::RawOptions raw = a.raw.parse();
    const io::RawOptions* raw_ptr = io::given(raw);
    const io::VolumeFile header = io::read_volume_planes(a.file, raw_ptr, {}, a.raw.series);
    const std::size_t frames = header.frames;
    if (frames > 1 && !a.out.empty() && a.out.find("{t}") == std::string::npos)
        throw Error("-o '" + a.out + "': " + a.file + " holds " + std::to_string(frames) +
                    " volumes; --volume all needs {t} in the file name (the volume's index), e.g. 'frame-{t}.ply'");
    auto progress = std::make_unique<Progress>(!a.quiet);
    progress->stage("setting up " + a.options.device);
    Device device(a.options.device);  // one context and one set of pipelines for every volume
    device.prepare(a.options.method, header.volume.type);
    const io::MeshFileNotes notes{a.space.note(true)};
    io::PendingFiles files("volume");
    nlohmann::json volumes = nlohmann::json::array();
    std::string device_name, fallback;
    std::vector<std::string> lines;
    nlohmann::json frame = frame_json(header, a.space);
    for (std::size_t t = 0; t < frames; ++t) {
        const std::string of = " (volume " + std::to_string(t + 1) + " of " + std::to_string(frames) + ")";
        progress->stage("reading " + std::filesystem::path(a.file).filename().string() + of);
        io::VolumeFile file = io::read_volume_file(a.file, raw_ptr, progress->callback(), a.raw.series, t);
        place_in_space(file.volume, &file.world, a.space);
        progress->stage("extracting" + of);
        FrameMesh f = extract_frame(device, std::move(file.volume), a.options, a.inside);
        if (device_name.empty()) device_name = f.info.device, fallback = f.info.fallback;
        for (const std::string& note : f.info.notes) std::fprintf(stderr, "vkiso: note: volume %zu: %s\n", t, note.c_str());
        const std::string out = a.out.empty() ? std::string() : with_volume(a.out, t);
        if (!out.empty()) {
            progress->stage("writing " + out);
            files.add(out, [&](const std::filesystem::path& tmp) { io::write_mesh(f.mesh, tmp, {}, notes); });
        }
        volumes.push_back({{"volume", t},
                           {"grid", f.grid},
                           {"triangles", f.mesh.triangle_count()},
                           {"vertices", f.mesh.vertex_count()},
                           {"area", f.area},
                           {"volume_below_iso", f.below},
                           {"volume_above_iso", f.above},
                           {"seconds", f.info.seconds},
                           {"output", out}});
        char line[512];
        std::snprintf(line, sizeof line,
                      "%s %s volume %zu on %zux%zux%zu (%s): %zu triangles, %zu vertices, area %.4f, volume below "
                      "iso %.4f, above %.4f, %.3f s%s%s",
                      a.method.c_str(), a.file.c_str(), t, f.grid[0], f.grid[1], f.grid[2], f.info.device.c_str(),
                      f.mesh.triangle_count(), f.mesh.vertex_count(), f.area, f.below, f.above, f.info.seconds,
                      out.empty() ? "" : " -> ", out.c_str());
        lines.emplace_back(line);
    }
    progress->stage("renaming into place");
    files.commit();
    progress.reset();
    if (!fallback.empty()) std::fprintf(stderr, "vkiso: no usable Vulkan device (%s); falling back to cpu\n", fallback.c_str());
    if (a.json) {
        nlohmann::json j = {{"input", a.file},
                            {"method", a.method},
                            {"iso", a.options.iso},
                            {"device", device_name},
                            {"frames", frames},
                            {"volumes", volumes},
                            {"output", a.out},
                            {"frame", frame},
                            {"space", notes.space},
                            {"inside", inside_name(a.inside)},
                            {"seconds", std::chrono::duration<double>(Clock::now() - start).count()}};
        if (!fallback.empty()) j["device_fallback"] = fallback;
        print_json(j);
        return;
    }
    for (const std::string& line : lines) std::printf("%s\n", line.c_str());
}

}  // namespace vkiso::cli
