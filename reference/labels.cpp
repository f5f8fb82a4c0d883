#include "labels.hpp"

#include "walk.hpp"

#include <core/samples.hpp>
#include <tables/label_cells.hpp>

namespace vkiso::reference {

namespace {

Mesh extract_label(const VolumeView& volume, float label, bool shared_faces) {
    Volume indicator;
    indicator.nx = volume.nx;
    indicator.ny = volume.ny;
    indicator.nz = volume.nz;
    indicator.spacing = volume.spacing;
    indicator.origin = volume.origin;
    indicator.samples.resize(volume.size());
    for (std::size_t p = 0; p < volume.size(); ++p) indicator.samples[p] = read_sample(volume, p) == label ? 1.0f : 0.0f;
    VolumeView view = indicator.unchecked_view();
    view.first_plane = volume.first_plane;
    const Lattice lattice(view, 0.5f);
    Walk walk(lattice, tables::kMcSlots);
    Mesh mesh;
    for (int k = 0; k < walk.nz(); ++k)  // PASS 1: vertices
        for (int j = 0; j < walk.ny(); ++j)
            for (int i = 0; i < walk.nx(); ++i) walk.emit_vertices(i, j, k, mesh);
    for (int k = 0; k + 1 < walk.nz(); ++k)  // PASS 2: triangles
        for (int j = 0; j + 1 < walk.ny(); ++j)
            for (int i = 0; i + 1 < walk.nx(); ++i) {
                float v[8];
                for (int c = 0; c < 8; ++c)
                    v[c] = read_sample(volume, volume.index(std::size_t(i + (c & 1)), std::size_t(j + (c >> 1 & 1)),
                                                            std::size_t(k + (c >> 2 & 1))));
                const label_cells::Triangles t = label_cells::triangles(label_cells::decide(v, label, shared_faces));
                for (int e = 0; e < 3 * t.count; ++e)
                    mesh.indices.push_back(walk.vertex(i, j, k, tables::kMcCubeEdges[t.edges[std::size_t(e)]]));
            }
    return mesh;
}

}  // namespace

std::vector<Mesh> extract_labels(const VolumeView& volume, std::span<const float> labels, bool shared_faces) {
    std::vector<Mesh> meshes;
    meshes.reserve(labels.size());
    for (const float label : labels) meshes.push_back(extract_label(volume, label, shared_faces));
    return meshes;
}

}  // namespace vkiso::reference
