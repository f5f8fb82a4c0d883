// extract_piece: one box of a grid extracted on its own, as the share of the
// grid's mesh that its points own (issue 32: vkiso.dask on chunked arrays).
//
// Why it is exact: vkiso-mpi's argument (src/mpi/slabs.hpp) on every axis.
// The grid's mesh numbers vertices and triangles by owner point, x fastest,
// and a point's vertices are its cut slots in slot order. A box that holds
// kPieceMargin samples beyond its own points on each side classifies every
// point its own triangles name as the grid does, and the fast CPU path
// places it in the grid's coordinates (cpu::Block::first). So a vertex is
// named by (owner point, rank among its vertices) alike in every box that
// sees it: the key by which the pieces are joined.
#include <vkiso/vkiso.hpp>

#include <core/samples.hpp>
#include <cpu/cpu.hpp>

#include <glm/matrix.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <utility>

namespace vkiso {

namespace {

std::string range_text(std::size_t begin, std::size_t end) {
    return "[" + std::to_string(begin) + ", " + std::to_string(end) + ")";
}

// The checks of the request against the box: every one names the axis.
void check_request(const VolumeView& box, const PieceRequest& r) {
    const std::size_t n[3] = {box.nx, box.ny, box.nz};
    for (int a = 0; a < 3; ++a) {
        const std::string axis = std::string(" on ") + "xyz"[a];
        if (r.first[a] > r.grid[a] || n[a] > r.grid[a] - r.first[a])
            throw Error("extract_piece: the box's samples " + range_text(r.first[a], r.first[a] + n[a]) + axis +
                        " reach past the grid's " + std::to_string(r.grid[a]));
        if (!(r.own_begin[a] < r.own_end[a] && r.own_end[a] <= r.grid[a]))
            throw Error("extract_piece: the own points " + range_text(r.own_begin[a], r.own_end[a]) + axis +
                        " are empty or reach past the grid's " + std::to_string(r.grid[a]));
        const std::size_t lo = r.own_begin[a] > kPieceMargin ? r.own_begin[a] - kPieceMargin : 0;
        const std::size_t hi = std::min(r.grid[a], r.own_end[a] + kPieceMargin);
        if (r.first[a] > lo || r.first[a] + n[a] < hi)
            throw Error("extract_piece: the box holds samples " + range_text(r.first[a], r.first[a] + n[a]) + axis +
                        "; points " + range_text(r.own_begin[a], r.own_end[a]) + " need samples " + range_text(lo, hi));
    }
    const double points = double(r.grid[0]) * double(r.grid[1]) * double(r.grid[2]);
    if (!(points * double(kKeyStride) < 0x1p63))
        throw Error("extract_piece: the grid has too many points for 63-bit vertex keys");
}

// The first sample of `box` that VolumeView::validate refuses, named by its
// grid index (the box's own index would mislead), or nothing.
void throw_bad_sample(const VolumeView& box, const PieceRequest& r) {
    if (box.type != SampleType::f32) return;  // integers are always within bounds
    const float* s = static_cast<const float*>(box.data);
    for (std::size_t q = 0; q < box.size(); ++q) {
        const float v = s[q];
        if (std::abs(v) <= kMaxSample) continue;
        const std::string at = "volume: sample (" + std::to_string(r.first[0] + q % box.nx) + ", " +
                               std::to_string(r.first[1] + q / box.nx % box.ny) + ", " +
                               std::to_string(r.first[2] + q / (box.nx * box.ny)) + ") is ";
        if (!std::isfinite(v)) throw Error(at + (std::isnan(v) ? "NaN" : "infinite") + "; samples must be finite");
        throw Error(at + std::to_string(v) + "; samples are limited to +-2^124 so sums of 8 stay finite");
    }
}

}  // namespace

MeshPiece extract_piece(const VolumeView& box, const PieceRequest& request, const ExtractOptions& options) {
    if (options.drop_degenerate || options.plane_offsets)
        throw Error("extract_piece: not with drop_degenerate or plane_offsets (they renumber or describe the whole mesh)");
    // The grid's shape checks (coordinate bounds, frame) on a view of its
    // shape; its data pointer is never read.
    VolumeView grid = box;
    grid.nx = request.grid[0], grid.ny = request.grid[1], grid.nz = request.grid[2];
    grid.first_plane = 0;
    grid.validate_shape();
    check_request(box, request);

    VolumeView view = box;  // on the grid: the frame comes after, as in extract()
    view.first_plane = 0;
    view.frame = glm::dmat4(1.0);
    cpu::Block block;
    block.first = glm::ivec3(int(request.first[0]), int(request.first[1]), int(request.first[2]));
    Mesh mesh;
    try {
        mesh = cpu::extract_block(view, options.iso, options.method, request.threads, block);
    } catch (const Error&) {
        throw_bad_sample(view, request);
        throw;
    }

    // Box index -> grid index of each owner point; whether it is an own one.
    const std::size_t nx = box.nx, ny = box.ny;
    const auto own_point = [&](std::uint32_t p, std::uint64_t& grid_index) {
        const std::size_t i = p % nx + request.first[0], j = p / nx % ny + request.first[1], k = p / (nx * ny) + request.first[2];
        grid_index = i + request.grid[0] * (j + request.grid[1] * k);
        return i >= request.own_begin[0] && i < request.own_end[0] && j >= request.own_begin[1] && j < request.own_end[1] &&
               k >= request.own_begin[2] && k < request.own_end[2];
    };

    // Every vertex's key; the own ones kept in order, renumbered.
    const std::size_t vertices = mesh.vertex_count();
    std::vector<std::uint64_t> keys(vertices);
    std::vector<std::uint32_t> renumber(vertices, UINT32_MAX);
    MeshPiece piece;
    std::uint64_t rank = 0;
    for (std::size_t v = 0; v < vertices; ++v) {
        std::uint64_t point;
        const bool own = own_point(block.vertex_points[v], point);
        rank = v > 0 && block.vertex_points[v] == block.vertex_points[v - 1] ? rank + 1 : 0;
        keys[v] = point * kKeyStride + rank;
        if (!own) continue;
        renumber[v] = std::uint32_t(piece.mesh.positions.size());
        piece.mesh.positions.push_back(mesh.positions[v]);
        piece.mesh.normals.push_back(mesh.normals[v]);
        piece.vertex_keys.push_back(keys[v]);
    }
    for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
        std::uint64_t point;
        if (!own_point(block.triangle_points[t], point)) continue;
        piece.triangle_points.push_back(point);
        for (int c = 0; c < 3; ++c) {
            const std::uint32_t v = mesh.indices[3 * t + std::size_t(c)];
            piece.corners.push_back(renumber[v] != UINT32_MAX ? renumber[v] : keys[v] | kForeignCorner);
        }
    }
    piece.lo = block.lo;
    piece.hi = block.hi;

    // extract()'s last steps, on the piece's vertices and corners: the
    // frame (reversing the winding where it mirrors), then the facing.
    const auto reverse_winding = [&] {
        for (std::size_t t = 0; t + 2 < piece.corners.size(); t += 3) std::swap(piece.corners[t + 1], piece.corners[t + 2]);
    };
    transform_mesh(piece.mesh, box.frame);  // (no indices: the corners' winding is reversed below)
    if (glm::determinant(glm::dmat3(box.frame)) < 0) reverse_winding();
    if (options.inside == Inside::above) {
        reverse_facing(piece.mesh);
        reverse_winding();
    }
    return piece;
}

}  // namespace vkiso
