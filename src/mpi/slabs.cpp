#include "slabs.hpp"

#include <core/samples.hpp>

#include <algorithm>
#include <cstring>
#include <string>
#include <utility>

namespace vkiso::mpi {

Volume copy_planes(const Volume& v, PlaneRange planes) {
    Volume s = Volume::of_type(v.type, v.nx, v.ny, planes.size());
    s.spacing = v.spacing;
    s.origin = v.origin;
    s.frame = v.frame;
    const std::size_t plane_bytes = v.nx * v.ny * sample_size(v.type);
    std::memcpy(s.data(), static_cast<const unsigned char*>(v.data()) + planes.begin * plane_bytes, planes.size() * plane_bytes);
    return s;
}

PlaneRange sample_planes(PlaneRange own, std::size_t nz) {
    return {own.begin > kSlabMargin ? own.begin - kSlabMargin : 0, std::min(nz, own.end + kSlabMargin)};
}

std::vector<PlaneRange> split_planes(std::span<const double> work, std::size_t ranks) {
    const std::size_t nz = work.size();
    std::vector<double> before(nz + 1, 0.0);  // work of the planes before k
    for (std::size_t k = 0; k < nz; ++k) before[k + 1] = before[k] + std::max(0.0, work[k]);
    const double total = before[nz];
    std::vector<std::size_t> cut(ranks + 1, nz);
    cut[0] = 0;
    for (std::size_t r = 1; r < ranks; ++r) {
        // Without work to go by, as many planes each.
        if (!(total > 0)) {
            cut[r] = std::max(cut[r - 1], nz * r / ranks);
            continue;
        }
        const double target = total * double(r) / double(ranks);
        std::size_t k = std::size_t(std::lower_bound(before.begin() + std::ptrdiff_t(cut[r - 1]), before.end(), target) -
                                    before.begin());
        if (k > cut[r - 1] && k <= nz && target - before[k - 1] < before[k] - target) --k;  // the nearer boundary
        cut[r] = std::min(k, nz);
    }
    std::vector<PlaneRange> ranges(ranks);
    for (std::size_t r = 0; r < ranks; ++r) ranges[r] = {cut[r], std::max(cut[r], cut[r + 1])};
    return ranges;
}

std::vector<double> plane_work(const VolumeView& slab, float iso, PlaneRange own, std::size_t grid_nz) {
    const std::size_t nx = slab.nx, ny = slab.ny, plane = nx * ny;
    if (own.begin < slab.first_plane || own.end > slab.first_plane + slab.nz)
        throw Error("plane_work: planes [" + std::to_string(own.begin) + ", " + std::to_string(own.end) +
                    ") are not all in the slab");
    std::vector<double> work(own.size(), 0.0);
    for (std::size_t k = own.begin; k < own.end; ++k) {
        // Reading and classifying a plane costs about a tenth of writing
        // the mesh of a plane that is all surface.
        double w = 0.1 * double(plane);
        if (k + 1 < grid_nz) {
            if (k + 1 >= slab.first_plane + slab.nz) throw Error("plane_work: the slab lacks the plane above its last own plane");
            const std::size_t z = k - slab.first_plane;
            for (std::size_t j = 0; j + 1 < ny; ++j) {
                // The row of cells (j, k): the min and max of its 4 rows of samples.
                float row_lo = read_sample(slab, slab.index(0, j, z)), row_hi = row_lo;
                for (std::size_t dz = 0; dz < 2; ++dz)
                    for (std::size_t dy = 0; dy < 2; ++dy)
                        for (std::size_t i = 0; i < nx; ++i) {
                            const float s = read_sample(slab, slab.index(i, j + dy, z + dz));
                            row_lo = std::min(row_lo, s);
                            row_hi = std::max(row_hi, s);
                        }
                if (row_lo < iso && iso <= row_hi) w += double(nx);
            }
        }
        work[k - own.begin] = w;
    }
    return work;
}

Piece own_piece(Mesh mesh, std::span<const PlaneOffset> offsets, std::size_t first_plane, PlaneRange own) {
    if (own.size() == 0) return {};
    if (own.begin < first_plane || own.end - first_plane >= offsets.size())
        throw Error("own_piece: planes [" + std::to_string(own.begin) + ", " + std::to_string(own.end) +
                    ") are not all in the slab's mesh");
    const PlaneOffset first = offsets[own.begin - first_plane], last = offsets[own.end - first_plane];
    // In place: the slab's arrays trimmed to the own runs, with no second copy.
    const auto keep = [](auto& from, auto& to, std::size_t begin, std::size_t end) {
        to = std::move(from);
        to.erase(to.begin() + std::ptrdiff_t(end), to.end());
        to.erase(to.begin(), to.begin() + std::ptrdiff_t(begin));
    };
    Piece p;
    keep(mesh.positions, p.positions, first.vertices, last.vertices);
    keep(mesh.normals, p.normals, first.vertices, last.vertices);
    keep(mesh.indices, p.indices, 3 * first.triangles, 3 * last.triangles);
    // Unsigned arithmetic wraps: a vertex of the plane below becomes a
    // "negative" id that the grid's first vertex of own.begin puts right.
    for (std::uint32_t& i : p.indices) i -= std::uint32_t(first.vertices);
    return p;
}

Mesh join_pieces(std::span<const Piece> pieces) {
    Mesh mesh;
    for (const Piece& p : pieces) {
        const auto base = std::uint32_t(mesh.positions.size());
        mesh.positions.insert(mesh.positions.end(), p.positions.begin(), p.positions.end());
        mesh.normals.insert(mesh.normals.end(), p.normals.begin(), p.normals.end());
        for (const std::uint32_t i : p.indices) mesh.indices.push_back(i + base);
    }
    return mesh;
}

}  // namespace vkiso::mpi
