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

    // What each x-row of the box is to the grid: its points' grid index
    // base, its own row (or -1) and whether it lies on the own box's faces.
    const std::size_t nx = box.nx, rows = box.ny * box.nz;
    const std::size_t own_ny = request.own_end[1] - request.own_begin[1];
    const std::size_t own_rows = own_ny * (request.own_end[2] - request.own_begin[2]);
    std::vector<std::uint64_t> row_base(rows);
    std::vector<std::int64_t> own_row(rows, -1);
    std::vector<std::uint8_t> face_row(rows, 0);
    for (std::size_t r = 0; r < rows; ++r) {
        const std::size_t j = r % box.ny + request.first[1], k = r / box.ny + request.first[2];
        row_base[r] = request.grid[0] * (j + request.grid[1] * k) + request.first[0];
        if (j < request.own_begin[1] || j >= request.own_end[1] || k < request.own_begin[2] || k >= request.own_end[2])
            continue;
        own_row[r] = std::int64_t((j - request.own_begin[1]) + own_ny * (k - request.own_begin[2]));
        face_row[r] = j == request.own_begin[1] || j + 1 == request.own_end[1] || k == request.own_begin[2] ||
                      k + 1 == request.own_end[2];
    }
    const std::size_t own_x0 = request.own_begin[0] - request.first[0], own_x1 = request.own_end[0] - request.first[0];
    // A box point p's row and x, from one division where p changes.
    struct Place {
        std::uint32_t point = UINT32_MAX;
        std::size_t row = 0, x = 0;
        std::int64_t own = -1;  // its own row, or -1 where p is not an own point
    };
    const auto place = [&](Place& at, std::uint32_t p) {
        if (p == at.point) return;
        at.point = p;
        at.row = p / nx;
        at.x = p - at.row * nx;
        at.own = at.x >= own_x0 && at.x < own_x1 ? own_row[at.row] : -1;
    };

    // The own vertices moved to the front in order, each vertex's new index
    // (own) or its rank among its point's vertices (foreign, for its key).
    // In place: the mesh's own arrays, no fresh pages.
    constexpr std::uint32_t kForeign = std::uint32_t(1) << 31;
    const std::size_t vertices = mesh.vertex_count();
    MeshPiece piece;
    piece.vertex_rows.assign(own_rows, 0);
    piece.triangle_rows.assign(own_rows, 0);
    std::vector<std::uint32_t> to(vertices);
    std::uint32_t kept = 0, rank = 0;
    std::vector<std::pair<std::uint64_t, std::uint32_t>> face;  // (key, own index)
    Place at;
    for (std::size_t v = 0; v < vertices; ++v) {
        const std::uint32_t p = block.vertex_points[v];
        rank = v > 0 && p == block.vertex_points[v - 1] ? rank + 1 : 0;
        place(at, p);
        if (at.own < 0) {
            to[v] = kForeign | rank;
            continue;
        }
        if (kept == kForeign) throw Error("extract_piece: a box of more than 2^31 vertices");
        mesh.positions[kept] = mesh.positions[v];
        mesh.normals[kept] = mesh.normals[v];
        ++piece.vertex_rows[std::size_t(at.own)];
        if (face_row[at.row] || at.x == own_x0 || at.x + 1 == own_x1)
            face.emplace_back((row_base[at.row] + at.x) * kKeyStride + rank, kept);
        to[v] = kept++;
    }
    mesh.positions.resize(kept);
    mesh.normals.resize(kept);

    // The own triangles moved to the front likewise; a foreign corner's key
    // noted with where it goes, and numbered once all are known.
    const auto key_of = [&](std::uint32_t v) {
        Place q;
        place(q, block.vertex_points[v]);
        return (row_base[q.row] + q.x) * kKeyStride + (to[v] & ~kForeign);
    };
    std::vector<std::pair<std::uint64_t, std::size_t>> foreign;  // (key, corner)
    std::size_t own_triangles = 0;
    at = Place{};
    for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
        place(at, block.triangle_points[t]);
        if (at.own < 0) continue;
        ++piece.triangle_rows[std::size_t(at.own)];
        for (std::size_t c = 0; c < 3; ++c) {
            const std::uint32_t v = mesh.indices[3 * t + c];
            const std::size_t corner = 3 * own_triangles + c;
            if (to[v] & kForeign) foreign.emplace_back(key_of(v), corner);
            else mesh.indices[corner] = to[v];
        }
        ++own_triangles;
    }
    mesh.indices.resize(3 * own_triangles);
    std::sort(foreign.begin(), foreign.end());
    for (const auto& [key, corner] : foreign) {
        if (piece.foreign_keys.empty() || piece.foreign_keys.back() != key) piece.foreign_keys.push_back(key);
        mesh.indices[corner] = kept + std::uint32_t(piece.foreign_keys.size() - 1);
    }
    std::sort(face.begin(), face.end());
    piece.face_keys.reserve(face.size());
    piece.face_vertices.reserve(face.size());
    for (const auto& [key, v] : face) {
        piece.face_keys.push_back(key);
        piece.face_vertices.push_back(v);
    }
    piece.mesh = std::move(mesh);
    piece.lo = block.lo;
    piece.hi = block.hi;

    // extract()'s last steps: the frame, then the facing (the corners'
    // codes are swapped as indices would be).
    transform_mesh(piece.mesh, box.frame);
    if (options.inside == Inside::above) reverse_facing(piece.mesh);
    return piece;
}

}  // namespace vkiso
