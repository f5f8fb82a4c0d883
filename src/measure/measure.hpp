// Measurements of a mesh (SPEC §5), as the paper makes them (its §3 and §4.2):
// surface area, enclosed volume, the position error P_ERR, Hausdorff and RMS
// distance the way Metro computes them, and triangle and vertex counts.
//
// Every function here is pure: it reads its arguments and returns figures.
// Failures throw vkiso::Error with a one-line message.
#pragma once

#include <vkiso/vkiso.hpp>

#include <glm/vec3.hpp>

#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

namespace vkiso::measure {

// The sum of the triangles' areas, in double.
double surface_area(const Mesh& mesh);

}  // namespace vkiso::measure

namespace vkiso::measure {

// The volume a closed mesh bounds (divergence theorem), in double: positive
// when the triangles face away from the region, as for the paper's objects.
double enclosed_volume(const Mesh& mesh);

// The side of the iso-value a closed, consistently oriented vkiso mesh
// encloses, with no grid box to close the other. Its triangles face away from
// { value < iso }, so the signed volume (enclosed_volume(mesh)) is the
// winding number's integral: where the region far from the mesh is above the
// iso, the winding number is 1 below it and 0 elsewhere; where that region is
// below (a bright object: a scan's head), it is -1 above and 0 elsewhere. The
// sign says which, exactly; the magnitude is the enclosed side's volume.
struct EnclosedSide {
    bool above_iso = false;  // the side enclosed: above the iso (true) or below it
    double volume = 0.0;     // its volume, >= 0
};
EnclosedSide enclosed_side(const Mesh& mesh);

// An axis-aligned box in world units: the grid a mesh was extracted from.
struct Box {
    glm::dvec3 lo{0.0}, hi{0.0};
};

// The box of a volume's samples: origin to origin + spacing * (n - 1).
Box grid_box(const VolumeView& volume);

// The volume of the region the mesh bounds inside `box`, where the mesh may be
// open along the box's faces (a surface that leaves the grid, such as the
// sombrero). The region is the side the triangles face away from: for vkiso's
// meshes, value < iso, the paper objects' inside. Where the surface leaves the
// box, the region is closed by the parts of the box faces it touches (the
// loops of open edges are closed on the box faces). Which parts those are is
// read from the open edges' direction; the one thing the edges cannot tell is
// whether the box corner `box.hi` itself is in the region, so the caller says.
// Throws vkiso::Error when the mesh is open anywhere but on the box's faces
// (a hole). Linear time; memory only for the edges on the box's faces (the
// rest is checked by an antisymmetric hash sum, see volume.cpp).
double enclosed_volume(const Mesh& mesh, const Box& box, bool hi_corner_inside);

// surface_area(mesh) and enclosed_volume(mesh, box, hi_corner_inside), the
// same doubles, in one linear pass over the triangles (what `vkiso extract`
// prints). Throws as enclosed_volume does.
struct SurfaceFigures {
    double area = 0.0;
    double volume = 0.0;
};
SurfaceFigures surface_figures(const Mesh& mesh, const Box& box, bool hi_corner_inside);

// surface_figures over a mesh that comes in pieces, in triangle order (a
// streamed extraction, docs/streaming.md): the same doubles, bit for bit, as
// surface_figures of the whole mesh, with memory only for the edges on the
// box's faces. A hole is reported without naming its edge.
class SurfaceFiguresStream {
public:
    explicit SurfaceFiguresStream(const Box& box) : box_(box) {}
    // Triangles `indices` (ids into `positions`) of the whole mesh, in order;
    // a vertex's id in the whole mesh is its id here plus `shift` (mod 2^32).
    void add(const std::vector<glm::vec3>& positions, const std::uint32_t* indices, std::size_t triangles,
             std::uint32_t shift);
    SurfaceFigures finish(bool hi_corner_inside);

private:
    struct BoxEdge {
        std::uint64_t edge;
        bool down;
        glm::dvec3 lo, hi;  // the positions of the edge's lower and upper ids
    };
    Box box_;
    double surface_ = 0.0, six_v_ = 0.0;
    std::uint64_t off_box_ = 0;
    std::vector<BoxEdge> boxed_;
};

// enclosed_volume(mesh, grid_box(volume), value at the last sample < iso):
// the volume of { value < iso } as the mesh bounds it, for a mesh extracted
// from `volume` at `iso`.
double enclosed_volume(const Mesh& mesh, const VolumeView& volume, float iso);

// How the mesh's edges are shared, counted over distinct undirected edges (a
// triangle's repeated index, an edge from a vertex to itself, is no edge). A
// closed 2-manifold mesh has every edge in exactly two triangles; a
// consistently oriented one runs them in opposite directions. Linear time and
// memory (a bucket per vertex). Throws vkiso::Error for an index out of range.
struct EdgeCounts {
    std::size_t edges = 0;        // distinct undirected edges
    std::size_t boundary = 0;     // in one triangle: where the mesh is open
    std::size_t nonmanifold = 0;  // in three or more triangles
    std::size_t misoriented = 0;  // in two triangles that run it the same way
    bool closed() const { return boundary == 0 && nonmanifold == 0; }
};
EdgeCounts edge_counts(const Mesh& mesh);

// The volume of the grid box.
double box_volume(const Box& box);

}  // namespace vkiso::measure

namespace vkiso::measure {

// Distance from a point (world units) to an object's surface.
using DistanceFn = std::function<double(const glm::dvec3&)>;

// The paper's position error: P_ERR = sum_i |objDist(T_i)| / n over the
// triangles' centres of gravity T_i. 0 for a mesh with no triangles.
double position_error(const Mesh& mesh, const DistanceFn& distance);

}  // namespace vkiso::measure

namespace vkiso::measure {

// How Metro samples a mesh (Cignoni, Rocchini, Scopigno 1998; vcglib
// apps/metro): every referenced vertex, then points spread evenly along every
// edge (sqrt(density) per unit length), then "similar triangles" points inside
// every face (density per unit area), the fractional remainders carried from
// one edge or face to the next so the totals hit the target.
struct Sampling {
    // Samples per unit area. 0 means Metro's default: a target of 10 samples
    // per face of the larger of the two meshes compared.
    double samples_per_area = 0.0;
    // Worker threads; 0 means one per hardware thread. The figures do not
    // depend on it.
    unsigned threads = 0;
    // Asked about every 20 ms, on the calling thread only, whether to stop
    // (Python's Ctrl-C): true makes compare() stop its workers and throw
    // Cancelled. Empty: never asked. It must not throw.
    std::function<bool()> cancelled = {};
};

// What compare() throws when Sampling::cancelled said to stop.
struct Cancelled : Error {
    Cancelled() : Error("compare: cancelled") {}
};

// One direction of a comparison: distances from the samples of one mesh to
// the other surface.
struct OneSided {
    double max = 0.0;   // Hausdorff distance d_H(S, S')
    double mean = 0.0;  // sum x / n
    double rms = 0.0;   // sqrt(sum x^2 / n) (the paper prints sqrt(sum x^2) / n, which is no RMS)
    std::size_t samples = 0, vertex_samples = 0, edge_samples = 0, face_samples = 0;
    double samples_per_area = 0.0;  // the density actually used on the faces
};

// Metro's comparison of two meshes: forward a -> b, backward b -> a and the
// symmetrical Hausdorff distance max(forward.max, backward.max).
struct Comparison {
    OneSided forward, backward;
    double hausdorff = 0.0;
};

// Compares two meshes with exact point-to-triangle distances found through a
// bounding-volume hierarchy. Throws vkiso::Error when either mesh has no
// triangles.
Comparison compare(const Mesh& a, const Mesh& b, const Sampling& sampling = {});

// Distances from Metro's samples of `mesh` to a surface given by its distance
// function (the analytic object). `samples_per_area` 0 means Metro's default,
// 10 samples per triangle of `mesh`.
OneSided distance_to(const Mesh& mesh, const DistanceFn& distance, double samples_per_area = 0.0,
                     unsigned threads = 0);

}  // namespace vkiso::measure

namespace vkiso::measure {

// Triangle and vertex counts, as extracted and without the degenerate part
// (SPEC §1: samples equal to the iso make zero-area triangles that stay by
// default): the triangles of non-zero area, and the distinct positions of the
// vertices they use. drop_degenerate() removes most zero-area triangles, not
// all (those whose collapse would break the manifold stay), so these are not
// its counts.
struct Counts {
    std::size_t triangles = 0, vertices = 0;
    std::size_t triangles_nondegenerate = 0, vertices_nondegenerate = 0;
};
Counts counts(const Mesh& mesh);

// Whether triangle t has zero area: its corners' cross product, in double
// from the float positions, is exactly zero (two corners coincide, or all
// three lie on a line of the lattice).
bool zero_area(const Mesh& mesh, std::size_t t);

}  // namespace vkiso::measure
