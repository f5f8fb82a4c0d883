// What users do with a surface after extracting it (issue 30): connected
// components, smoothing, decimation and reordering for rendering, as
// functions on vkiso::Mesh. They live in the `vkiso_post` library, beside
// `vkiso` (which stays free of meshoptimizer); docs/postprocess.md says what
// each keeps and how it is measured.
//
// Every function is deterministic: the same mesh and options give the same
// bytes whatever the thread count. Failures throw vkiso::Error with a
// one-line message. Positions are read in the mesh's own coordinates (vkiso
// extract applies these steps on the grid's mesh, origin + spacing * index,
// before a file's rotation or flip).
#pragma once

#include <vkiso/vkiso.hpp>

#include <glm/vec3.hpp>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace vkiso {

// ---- Connected components ------------------------------------------------

// One connected component: triangles joined through shared vertex indices.
// Components are numbered by their first triangle (the lowest triangle
// index in each), so the order is the mesh's own.
struct Component {
    std::size_t first_triangle = 0;
    std::size_t triangles = 0;
    std::size_t vertices = 0;  // distinct vertex indices its triangles use
    double area = 0.0;         // in double, as measure's surface area
    // Closed: every edge in exactly two of its triangles.
    bool closed = false;
    // Signed volume by the divergence theorem (in double, about lo): positive
    // when the triangles face away from the region they bound (the shell of
    // an object below the iso as extracted; a cavity's wall gives a negative
    // figure). Meaningful only where `closed`.
    double volume = 0.0;
    glm::dvec3 lo{0.0}, hi{0.0};  // bounding box of its vertices
};

// The component of every triangle (labels.size() == triangle_count()),
// numbered as above. Linear in the mesh (union-find over vertices).
std::vector<std::uint32_t> component_labels(const Mesh& mesh);

// Every component, in order. Linear in the mesh.
std::vector<Component> components(const Mesh& mesh);

// The mesh with only the triangles for which keep[t] is non-zero; vertices no
// kept triangle uses are dropped, the others keep their order, and
// triangles keep theirs. keep.size() must be triangle_count().
Mesh keep_triangles(const Mesh& mesh, const std::vector<std::uint8_t>& keep);

// The largest component by area (the first of equal ones); an empty mesh stays empty.
Mesh keep_largest_component(const Mesh& mesh);

// Drops every component of fewer than min_triangles triangles.
Mesh drop_small_components(const Mesh& mesh, std::size_t min_triangles);

// Drops every component that lies inside a closed component (a cavity, or a
// speck inside a cavity): the point tested is the component's first
// triangle's first vertex, and "inside" is an odd number of crossings of a
// ray along +x (ties broken by a symbolic perturbation). Open components
// (cut by the grid box) enclose nothing here.
Mesh fill_cavities(const Mesh& mesh);

// ---- Smoothing -----------------------------------------------------------

// The grid's box: a vertex whose coordinate equals lo[a] or hi[a] (as float,
// exactly as the extractors place it) lies on that face of the grid and is
// moved only within it, smoothed along the other vertices of the same face
// (the cut surface's rim), so a cut surface stays cut where it was.
struct GridFaces {
    glm::dvec3 lo{0.0}, hi{0.0};
};
// The box of a volume's samples, as measure::grid_box: origin to origin +
// spacing * (n - 1), in float.
GridFaces grid_faces(const VolumeView& volume);

// Taubin's lambda|mu smoothing (Taubin 1995): each iteration is a step of
// lambda, then one of mu, along the umbrella Laplacian (mean of the
// neighbours minus the vertex). mu follows from the pass band:
// 1/lambda + 1/mu = pass_band.
struct TaubinOptions {
    unsigned iterations = 0;   // 0: nothing
    double lambda = 0.5;       // in (0, 1)
    double pass_band = 0.1;    // in (0, 1/lambda)
    unsigned threads = 0;      // 0: one per hardware thread; the bytes do not depend on it
};
// mu = 1 / (pass_band - 1 / lambda): -0.5263 for the defaults.
double taubin_mu(double lambda, double pass_band);

// Windowed-sinc smoothing (Taubin, Zhang, Golub 1996), as VTK's
// vtkWindowedSincPolyDataFilter with a Hamming window: a Chebyshev
// polynomial of degree `iterations` in the umbrella Laplacian, its
// coefficients from VTK's formulas (with its Newton search for the offset),
// then scaled to sum to 1 (the gain at frequency 0; VTK leaves it within
// about 1e-3 of 1, a uniform shrink), applied to coordinates about the
// bounding box's centre (VTK's NormalizeCoordinates).
struct SincOptions {
    unsigned iterations = 0;  // the polynomial's degree; 0: nothing
    double pass_band = 0.1;   // VTK's PassBand, in (0, 2)
    unsigned threads = 0;
};

// Both smooth the positions in place (in double, stored as float), keep
// vertices on the faces of `faces` (may be null: no face) on them, and then
// recompute the normals (recompute_normals). Throws Error for options out
// of range.
void smooth_taubin(Mesh& mesh, const TaubinOptions& options, const GridFaces* faces = nullptr);
void smooth_windowed_sinc(Mesh& mesh, const SincOptions& options, const GridFaces* faces = nullptr);

// Each vertex's normal from the surface: the sum of its triangles'
// cross products (area-weighted face normals, wound as the mesh is), made
// unit; zero where that sum is zero.
void recompute_normals(Mesh& mesh, unsigned threads = 0);

// ---- Decimation (meshoptimizer's meshopt_simplify) -------------------------

struct DecimateOptions {
    // max_deviation's default: the input's mean edge length (about 0.7 of the
    // grid spacing for an extracted mesh).
    static constexpr double kMeanEdge = -1.0;

    double ratio = 1.0;      // the triangles to aim for, as a fraction in (0, 1] of the input's
    double max_error = 0.0;  // the largest error allowed, in the mesh's units; 0: no limit
    // The scale from the mesh's units to the units max_error, max_deviation
    // and the reported error are in (vkiso extract: the frame's largest stretch).
    double unit_scale = 1.0;
    // The farthest any input vertex may end from the result, in max_error's
    // units; kMeanEdge: the input's mean edge length; 0: no bound (meshopt's
    // error alone decides).
    double max_deviation = kMeanEdge;
    unsigned threads = 0;  // for the pieces and the distance checks; the result is the same for any count
};
struct DecimateInfo {
    std::size_t triangles_before = 0, triangles_after = 0;
    // meshoptimizer's error reached, in max_error's units: the root of a weighted mean of squared
    // distances to the planes merged into a vertex (an RMS-like figure, not a Hausdorff bound).
    double error = 0.0;
    double relative_error = 0.0;  // the same, relative to the mesh's extent (meshopt's own figure)
    // The bound held, in max_error's units (0: none), whether every input
    // vertex ended within it, and what holding it took: the simplifications
    // run and the input vertices kept in place.
    double max_deviation = 0.0;
    bool deviation_met = true;
    unsigned passes = 1;
    std::size_t locked_vertices = 0;
    // The pieces simplified apart before the whole (1: the whole at once).
    unsigned pieces = 1;
};
// The simplified mesh: meshopt_simplify with meshopt_SimplifyLockBorder
// (vertices on an open edge, for an extracted mesh its rim on the grid box,
// never move), stopping at ratio * triangles or at max_error, whichever comes
// first. With a deviation bound, the input's vertices that end farther than
// it from the result are kept in place, with their neighbours, and the input
// simplified again, until none does (at most 16 times; deviation_met says
// whether it held). A mesh of 131,072 triangles or more decimated to a
// ratio is simplified in pieces on `threads` threads, then as a whole; the
// result depends on the mesh and options alone, never on the thread count. Kept vertices keep their position, normal and order;
// unused ones go. Throws Error for ratio outside (0, 1], or max_error or
// max_deviation negative (but kMeanEdge) or not finite.
Mesh decimate(const Mesh& mesh, const DecimateOptions& options, DecimateInfo* info = nullptr);

// ---- Render-ready order -----------------------------------------------------

// meshopt_analyzeVertexCache with a 16-entry FIFO (no warps, no primitive
// groups): ACMR (vertices transformed per triangle) and ATVR (per vertex).
struct VertexCacheFigures {
    double acmr = 0.0, atvr = 0.0;
};
VertexCacheFigures vertex_cache_figures(const Mesh& mesh);

struct OptimizeInfo {
    VertexCacheFigures before, after;
};
// Triangles reordered for the vertex cache (meshopt_optimizeVertexCache),
// then vertices for fetch (meshopt_optimizeVertexFetch: in order of first
// use). The same triangles, the same vertices, another order.
Mesh optimize_for_rendering(const Mesh& mesh, OptimizeInfo* info = nullptr);

// ---- All of it, in the one fixed order ---------------------------------------

// What vkiso extract's flags ask for (docs/postprocess.md). The order is
// fixed: components (largest, min_component, fill_cavities), smoothing
// (Taubin or windowed sinc, not both), decimation, optimize.
struct PostOptions {
    bool largest = false;
    std::size_t min_component = 0;  // 0: keep every size
    bool fill_cavities = false;
    unsigned smooth = 0;       // Taubin iterations
    unsigned smooth_sinc = 0;  // windowed-sinc iterations
    double sinc_pass_band = 0.1;
    double decimate = 1.0;     // ratio; 1: no decimation unless max_error is given
    double max_error = 0.0;    // 0: none
    double max_deviation = DecimateOptions::kMeanEdge;  // DecimateOptions::max_deviation
    double unit_scale = 1.0;   // DecimateOptions::unit_scale
    bool optimize = false;
    unsigned threads = 0;

    bool any() const {
        return largest || min_component > 0 || fill_cavities || smooth > 0 || smooth_sinc > 0 || decimate < 1.0 ||
               max_error > 0.0 || optimize;
    }
};
struct PostInfo {
    std::size_t components_before = 0, components_after = 0;  // counted only when a component step ran
    bool decimated = false;
    DecimateInfo decimation;
    bool optimized = false;
    OptimizeInfo optimization;
    double seconds = 0.0;
};
// Checks `options` and throws Error naming the field and what is wrong.
void validate(const PostOptions& options);
// Applies the steps `options` asks for, in the fixed order.
Mesh post_process(Mesh mesh, const PostOptions& options, const GridFaces* faces = nullptr, PostInfo* info = nullptr);

// nii2mesh's default in one call: the largest component, 20 windowed-sinc
// iterations, decimation to `ratio` (nii2mesh: 0.25).
Mesh clean_smooth_decimate(Mesh mesh, const GridFaces* faces = nullptr, double ratio = 0.25);

}  // namespace vkiso
