// How vkiso-mpi cuts a grid into slabs of z-planes, one per rank, and puts
// the ranks' meshes back together as the one-machine mesh. No MPI here: the
// tests run the whole decomposition in one process (tests/mpi_slabs_test.cpp).
//
// Why it is exact. Vertices are numbered by owner point and triangles by
// owner point, x fastest and z slowest (SPEC §3), so the points of planes
// [k0, k1) own one run of each. A slab that holds the sample planes
// kSlabMargin around its own planes classifies every point it refers to as
// the whole grid does (a point reads samples at most two planes away, and
// its triangles refer to vertices of points one plane away), and places
// them in the grid's coordinates (VolumeView::first_plane). So within the
// slab's mesh, a vertex's id minus the slab's first own vertex is its grid
// id minus the grid's first vertex of plane k0: one offset renumbers all.
#pragma once

#include <vkiso/vkiso.hpp>

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace vkiso::mpi {

// Sample planes held beyond a slab's own planes on each side.
inline constexpr std::size_t kSlabMargin = 4;

// Planes [begin, end) of the grid's z-axis.
struct PlaneRange {
    std::size_t begin = 0, end = 0;
    std::size_t size() const { return end - begin; }
    bool operator==(const PlaneRange&) const = default;
};

// Planes `planes` of a volume held whole, copied as a volume of their own
// (spacing and origin the grid's; VolumeView::first_plane places it).
Volume copy_planes(const Volume& v, PlaneRange planes);

// The sample planes a slab needs to extract its `own` planes exactly.
PlaneRange sample_planes(PlaneRange own, std::size_t nz);

// Cuts [0, nz) into `ranks` consecutive ranges whose summed `work` (one
// value >= 0 a plane) is as even as whole planes allow; ranks beyond the
// planes get empty ranges at the end. Deterministic: every rank computes
// the same split from the same work.
std::vector<PlaneRange> split_planes(std::span<const double> work, std::size_t ranks);

// An estimate of the work of extracting plane k's points, for split_planes:
// a constant for reading and classifying its samples, plus its cells that
// straddle the iso (found from the min/max of each row of cells). `slab`
// holds planes [first_plane, first_plane + nz) of the grid; the result has
// one value for each plane of `own` (which must lie inside it, and not
// reach the slab's last plane unless that is the grid's).
std::vector<double> plane_work(const VolumeView& slab, float iso, PlaneRange own, std::size_t grid_nz);

// A slab's own share of its mesh: the vertices its own planes own and
// their triangles, whose indices are relative to the first own vertex
// (modulo 2^32: a vertex of the plane below is "negative"), so adding the
// grid's first vertex of plane `own.begin` makes them the grid's.
struct Piece {
    std::vector<glm::vec3> positions, normals;
    std::vector<std::uint32_t> indices;
    std::size_t vertex_count() const { return positions.size(); }
    std::size_t triangle_count() const { return indices.size() / 3; }
};

// Cuts the piece out of `mesh`, the mesh of a slab of planes starting at
// `first_plane`, with its plane offsets.
Piece own_piece(Mesh mesh, std::span<const PlaneOffset> offsets, std::size_t first_plane, PlaneRange own);

// The pieces of every slab, in order, as one mesh (what the ranks write to
// their places in one file): indices made the grid's by the vertices of the
// pieces before.
Mesh join_pieces(std::span<const Piece> pieces);

}  // namespace vkiso::mpi
