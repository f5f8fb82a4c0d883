// vkiso — iso-surface extraction on regular grids (SPEC.md is the contract).
//
// The data's way: file, object or the caller's array -> Volume or VolumeView
// (samples in their own type, checked once) ->
// extract -> Mesh (welded, indexed) -> writer, measure or renderer.
//
// Errors: every function here reports failure by throwing vkiso::Error with a
// one-line message that names the input and what is wrong.
#pragma once

#include <vkiso/methods.hpp>

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include <array>
#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace vkiso {

struct Error : std::runtime_error {
    using std::runtime_error::runtime_error;
};

// What a volume may hold; VolumeView::validate refuses anything beyond. Each bound
// keeps every float the extractors compute (reference/lattice.cpp, mirrored by
// the shaders) finite, so finite input never gives a non-finite vertex.
//
// |sample| <= 2^124: a CCL centre sums 8 samples (8 * 2^124 = 2^127 < FLT_MAX).
inline constexpr float kMaxSample = 0x1p124f;
// (max sample - min sample) / spacing <= 2^60 on every axis: a normal's length
// squares interpolated gradients (3 * (3 * 2^60)^2 < FLT_MAX).
inline constexpr double kMaxGradient = 0x1p60;
// |origin| + spacing * (n - 1) <= 2^60 on every axis: positions, differences
// of two (2^61) and squared distances (3 * 2^122) stay finite in float.
inline constexpr double kMaxCoordinate = 0x1p60;
// At most 2^23 samples per axis: doubled lattice coordinates (2i, and 2i + 1
// for centres) stay exact in a float and in an int.
inline constexpr std::size_t kMaxAxisSamples = std::size_t(1) << 23;

// The type of a volume's samples in memory. Each converts to float exactly
// (integers of at most 16 bits, floats as they are), and every extractor
// reads a sample as that float, with denormals flushed (SPEC §1).
// Files may store other types (u32, i32, f64, scaled samples): the readers
// convert those to f32.
enum class SampleType { u8, i8, u16, i16, f32 };
inline constexpr SampleType kAllSampleTypes[] = {SampleType::u8, SampleType::i8, SampleType::u16, SampleType::i16,
                                                 SampleType::f32};

// "u8", "i8", "u16", "i16", "f32".
std::string_view sample_type_name(SampleType type);
// Bytes per sample: 1, 1, 2, 2, 4.
constexpr std::size_t sample_size(SampleType type) {
    return type == SampleType::f32 ? 4 : type == SampleType::u16 || type == SampleType::i16 ? 2 : 1;
}

// A grid of samples that the caller owns, x fastest in memory, in the
// machine's byte order. A sample's grid position is origin + spacing *
// (i, j, k); its world position is `frame` times that (docs/frames.md).
// Nothing is copied: `data` must hold nx * ny * nz samples of `type`,
// aligned for it, and outlive every use of the view.
struct VolumeView {
    std::size_t nx = 0, ny = 0, nz = 0;
    glm::vec3 spacing{1.0f};
    glm::vec3 origin{0.0f};
    SampleType type = SampleType::f32;
    const void* data = nullptr;
    // For a slab of a larger grid: the grid's index of the view's plane 0.
    // Positions are origin + spacing * (i, j, first_plane + k), computed as
    // the whole grid computes them, so the slab's vertices are the grid's bit
    // for bit where the slab holds every sample they read (SPEC §3); the
    // grid's border is the slab's. Sample indices in errors are the grid's.
    std::size_t first_plane = 0;
    // World from grid: a rotation, permutation, flip or shear the spacing
    // and origin cannot say (a scan's oblique or LAS frame). The extractors
    // work on the grid; extract() then maps the mesh (transform_mesh), so the
    // surface is the grid's whatever the frame. Identity: the grid is the world.
    glm::dmat4 frame{1.0};

    std::size_t index(std::size_t i, std::size_t j, std::size_t k) const { return i + nx * (j + ny * k); }
    std::size_t size() const { return nx * ny * nz; }
    std::size_t bytes() const { return size() * sample_size(type); }
    // The sample's value as float (exact; denormals as they are).
    float at(std::size_t i, std::size_t j, std::size_t k) const;

    // Throws unless the shape passes validate_shape and, for f32, every
    // sample is finite (naming the first bad index) and within kMaxSample;
    // integer samples are finite and within it by their type. For every type,
    // the samples' range over the spacing must keep within kMaxGradient.
    void validate(std::string_view name = "volume") const;
    // The checks of validate that read samples one by one (f32: finite and
    // within kMaxSample, naming the first bad index): the samples' least
    // and greatest value. For a slab, whose range alone does not decide the
    // grid's gradient bound (vkiso-mpi checks that over every slab's).
    std::pair<float, float> checked_range(std::string_view name = "volume") const;
    // The checks of validate that read no sample: every axis has 2 to
    // kMaxAxisSamples samples, data is not null, the spacing is finite and
    // positive, the origin is finite and the coordinate bounds hold (for a
    // slab, over the planes up to its last), and the frame is finite and
    // invertible and keeps the grid's corners within kMaxCoordinate.
    void validate_shape(std::string_view name = "volume") const;
    // As Volume::set_index_to_world.
    void set_index_to_world(const glm::dmat4& matrix);
};

// The index-to-world matrix of `volume`: frame * (spacing, origin).
glm::dmat4 index_to_world(const VolumeView& volume);

// A regular grid that owns its samples. Float volumes, the default, keep
// theirs in `samples`, as plain as a std::vector<float>; volumes of another
// type keep theirs in `typed` (Volume::of_type allocates it). The other
// vector stays empty. A Volume converts to a VolumeView of itself (no copy),
// valid while the Volume lives and is not resized; the conversion throws
// where the storage does not hold nx * ny * nz samples of `type`, so a view
// never reaches past it.
struct Volume {
    std::size_t nx = 0, ny = 0, nz = 0;
    glm::vec3 spacing{1.0f};
    glm::vec3 origin{0.0f};
    SampleType type = SampleType::f32;
    std::vector<float> samples;    // type f32: nx * ny * nz samples; else empty
    std::vector<std::byte> typed;  // other types: nx * ny * nz samples of `type`, native byte order; else empty
    glm::dmat4 frame{1.0};         // world from grid, as VolumeView::frame

    // Places the grid by an index-to-world matrix (a file's affine, a
    // Python caller's): an axis-aligned one with positive steps becomes the
    // spacing and origin (the extractors place vertices with them, in float,
    // as they always have) and an identity frame; any other becomes the
    // frame, over spacing 1 and origin 0. Throws vkiso::Error for a matrix
    // that is not finite or whose last row is not 0 0 0 1.
    void set_index_to_world(const glm::dmat4& matrix);

    // A volume of `type` with its storage allocated, every sample 0.
    static Volume of_type(SampleType type, std::size_t nx, std::size_t ny, std::size_t nz);

    std::size_t index(std::size_t i, std::size_t j, std::size_t k) const { return i + nx * (j + ny * k); }
    std::size_t size() const { return nx * ny * nz; }
    // The sample's value as float (exact; denormals as they are).
    float at(std::size_t i, std::size_t j, std::size_t k) const {
        return type == SampleType::f32 ? samples[index(i, j, k)] : unchecked_view().at(i, j, k);
    }
    // The storage of `type`: samples.data() or typed.data().
    const void* data() const { return type == SampleType::f32 ? static_cast<const void*>(samples.data()) : typed.data(); }
    void* data() { return type == SampleType::f32 ? static_cast<void*>(samples.data()) : typed.data(); }

    // Throws unless the storage of `type` holds nx * ny * nz samples and
    // the other vector is empty; reads no sample.
    VolumeView view() const;
    operator VolumeView() const { return view(); }
    // The view without the checks: for code that has just made them.
    VolumeView unchecked_view() const { return {nx, ny, nz, spacing, origin, type, data(), 0, frame}; }

    // Throws unless the view's validate_shape passes and the storage of
    // `type` holds nx * ny * nz samples (the other vector empty), then
    // makes the view's sample checks.
    void validate(std::string_view name = "volume") const;
    // The checks of validate that read no sample.
    void validate_shape(std::string_view name = "volume") const;
};

// Throws Error unless `iso` is finite and |iso| <= kMaxSample (an iso beyond
// cuts no volume, and the bound keeps iso - sample finite). Every extraction
// calls it with VolumeView::validate.
void validate_iso(float iso);

// The methods of the paper (SPEC §2): enum class Method, kAllMethods in order,
// kMethodCount and kMethodNames. methods.hpp is generated, with the rest of
// the method list, from src/tables/methods.txt, and installed beside this one.

// kMethodNames[m]: "mc", "mt5", ... Throws Error for a value outside the enum.
std::string_view method_name(Method m);
// Throws Error for anything but one of kMethodNames.
Method parse_method(std::string_view name);

// A welded, indexed triangle mesh: one vertex per cut lattice edge, three
// 32-bit indices per triangle, wound so the geometric normal points toward
// increasing values (out of the object below the iso; with
// ExtractOptions::inside above, toward decreasing values).
struct Mesh {
    std::vector<glm::vec3> positions;
    std::vector<glm::vec3> normals;  // unit length, or zero where the gradient vanishes
    std::vector<std::uint32_t> indices;

    std::size_t vertex_count() const { return positions.size(); }
    std::size_t triangle_count() const { return indices.size() / 3; }
    bool operator==(const Mesh&) const = default;
};

// Maps a mesh from grid to world by `frame` (VolumeView::frame): each
// position to frame * p, computed in double and stored as float; each normal
// by the inverse transpose, then made unit (a zero normal stays zero); where
// det(frame) < 0 every triangle's winding is reversed, so the triangles still
// face increasing values. Vertex and triangle order are kept.
void transform_mesh(Mesh& mesh, const glm::dmat4& frame);

// Which side of the iso-value is the object a mesh bounds (ExtractOptions::inside).
enum class Inside {
    below,  // value < iso: the paper's objects, negative inside; triangles face increasing values
    above,  // value >= iso: a bright object (a scan's head, bone, a label); triangles face decreasing values
};
// "below", "above"; parse_inside throws Error for anything else.
std::string_view inside_name(Inside inside);
Inside parse_inside(std::string_view name);

// Reverses every triangle's winding and negates every normal: the mesh then
// faces the other side.
void reverse_facing(Mesh& mesh);

// Collapses the edges whose ends coincide and removes the zero-area triangles
// on them (SPEC §1, --drop-degenerate), each only where the link condition
// holds, so a closed 2-manifold mesh stays one (docs/internals.md, Conventions): vertices
// that coincide without such an edge stay apart, and the zero-area triangles
// of a collapse that would break the manifold stay. The area is unchanged;
// vertex order is kept (first occurrence).
Mesh drop_degenerate(const Mesh& mesh);

}  // namespace vkiso

namespace vkiso {

// Where each z-plane's share of a mesh starts: the vertices and triangles
// owned by the points of the planes before it (a point owns its slots'
// vertices and its cell's or faces' triangles, SPEC §3). Vertices and
// triangles run in that order, so plane k's are [offset k, offset k + 1).
struct PlaneOffset {
    std::uint64_t vertices = 0, triangles = 0;
    bool operator==(const PlaneOffset&) const = default;
};

// The bytes a mesh of these counts holds: a position and a normal a vertex
// (24), three indices a triangle (12).
constexpr std::uint64_t mesh_bytes(std::uint64_t vertices, std::uint64_t triangles) { return 24 * vertices + 12 * triangles; }

// Thrown by an extraction whose mesh would pass ExtractOptions::mesh_limit,
// once it has counted the mesh and before it makes it. `planes`: the counts
// before each z-plane it measured, from plane 0 (a prefix of the nz + 1 that
// ExtractInfo::plane_offsets holds), so a caller can choose fewer planes.
struct MeshOverLimit : Error {
    MeshOverLimit(const std::string& what, std::vector<PlaneOffset> counted) : Error(what), planes(std::move(counted)) {}
    std::vector<PlaneOffset> planes;
};

// How to extract. `device`: "cpu" (the fast CPU path, all cores, byte for
// byte the reference's mesh), "reference" (the one-thread oracle), "lavapipe",
// "gpu", "gpu:K" (the K-th real GPU) or "auto" (a real GPU, else lavapipe,
// else "cpu" where the machine has no Vulkan driver or device). A GPU
// call makes its own Vulkan context; to reuse one across extractions, use
// gpu::Extractor (vkiso/gpu.hpp).
struct ExtractOptions {
    Method method = Method::mc;
    float iso = 0.0f;
    std::string device = "cpu";
    bool drop_degenerate = false;  // collapse edges whose ends coincide (see drop_degenerate)
    bool plane_offsets = false;    // fill ExtractInfo::plane_offsets (not with drop_degenerate)
    // The object's side: the triangles and normals face out of it.
    Inside inside = Inside::below;
    // (Last, so that the fields above keep their places.) The most bytes
    // (mesh_bytes) the mesh may hold; past it, MeshOverLimit before the mesh
    // is made, on "cpu" and Vulkan devices (the reference counts as it makes
    // it, so it checks after). 0: no limit. A resident volume's extraction
    // refuses one. Streamed extraction bounds each slab's mesh so.
    std::uint64_t mesh_limit = 0;
};

// What an extraction did besides its mesh.
struct ExtractInfo {
    std::string device;    // the device that ran it, e.g. "cpu"
    std::string fallback;  // for "auto" on the CPU: why no Vulkan device was used; else empty
    // What the caller may want to show and the extraction did not need: a
    // pipeline cache file that was skipped (gpu::Extractor::pipeline_cache_note).
    std::vector<std::string> notes;
    double seconds = 0;        // wall time of the extraction on a ready device (upload and readback included)
    double setup_seconds = 0;  // making the Vulkan context and the method's pipelines (0 on the CPU)
    // Where `seconds` went, pass by pass, in the order they ran: the GPU's
    // (timestamps; upload and readback on the host) or the fast CPU path's.
    std::vector<std::pair<std::string, double>> passes;
    // What the passes counted, by name (a Vulkan device: slabs, active_points).
    std::vector<std::pair<std::string, std::uint64_t>> counts;
    // With ExtractOptions::plane_offsets: nz + 1 entries, plane by plane,
    // the last the mesh's counts.
    std::vector<PlaneOffset> plane_offsets;
};

// Extracts the iso-surface of `volume` (validated first), on its grid, then
// maps it into the world by its frame (transform_mesh) and, with
// options.inside above, reverses its facing. Throws vkiso::Error
// for a bad volume, a non-finite iso or an unknown device.
Mesh extract(const VolumeView& volume, const ExtractOptions& options, ExtractInfo* info = nullptr);

// The volume of { value < iso } (the paper objects' inside) as the paper
// measures it for the tetrahedral methods (§3.3), from the samples, not from
// a mesh: whole inside tetrahedra plus the inside part of each cut one, cut
// where the method's mesh has its vertices. Equals the volume that mesh
// bounds, closed against the grid box (the reference's oracle, one thread).
// Throws vkiso::Error for mc (no tetrahedra), a bad volume or iso.
double tetrahedral_volume(const VolumeView& volume, float iso, Method method);
// Whether `method` cuts its cells into tetrahedra (mt5, mt6, ccl: those
// tetrahedral_volume measures) rather than by a cube case table (mc).
bool cuts_tetrahedra(Method method);

// How to make a Device.
struct DeviceOptions {
    std::string device = "cpu";   // as ExtractOptions::device
    bool validation = false;      // a Vulkan device: the Khronos validation layer (gpu::ContextOptions::validation)
    // "auto" runs on "cpu" where no Vulkan device works (and says why in
    // Device::fallback); without, that is an error (a benchmark names what it times).
    bool allow_fallback = true;
    // "cpu": its worker threads (0: one per hardware thread); the mesh is the
    // same for any count. Other devices ignore it.
    unsigned threads = 0;
};

// A volume kept on a Device (Device::upload) for extractions at any number
// of iso-values and methods, each the cold extraction's mesh byte for byte:
// on a Vulkan device its samples and their min/max structure in device
// memory; on "cpu" a copy of its samples with their min/max structure, so
// a new iso reads only the samples near the surface; on "reference" a copy
// of its samples. Later writes to the caller's samples do not reach it.
// Move-only; it must not outlive the Device that made it.
class ResidentVolume {
public:
    ResidentVolume();
    ~ResidentVolume();
    ResidentVolume(ResidentVolume&&) noexcept;
    ResidentVolume& operator=(ResidentVolume&&) noexcept;

    // The uploaded volume's shape, frame and type (all zero before an upload).
    std::size_t nx() const;
    std::size_t ny() const;
    std::size_t nz() const;
    glm::vec3 spacing() const;
    glm::vec3 origin() const;
    glm::dmat4 frame() const;
    SampleType type() const;
    // Vulkan device memory it holds (0 on the CPU devices).
    std::uint64_t device_bytes() const;

private:
    friend class Device;
    struct State;
    std::unique_ptr<State> state_;
};

struct LabelOptions;
struct TaubinOptions;  // vkiso/post.hpp
struct SincOptions;
struct GridFaces;

// A device made ready before the volume exists: for a GPU, its Vulkan
// context and the pipelines of each method and sample type prepared; for
// "cpu", its threads, which it keeps with its working arrays from one
// extraction to the next (those of a grid too large for them to be worth
// keeping are let go); for "reference", nothing. Preparing first, then reading the
// volume, keeps the samples out of the memory that compiling shaders takes
// (on lavapipe all of it on the host), and several volumes can share one
// set-up. One extraction at a time.
class Device {
public:
    // `device` as ExtractOptions::device ("auto" falls back to "cpu" where
    // no Vulkan device works, and says why in fallback()). Throws
    // vkiso::Error for an unknown or unusable device.
    explicit Device(const std::string& device);
    explicit Device(const DeviceOptions& options);
    ~Device();
    Device(Device&&) noexcept;
    Device& operator=(Device&&) noexcept;

    // Builds what extracting `type` samples with `method` needs, now.
    void prepare(Method method, SampleType type = SampleType::f32);
    // extract(volume, options, info) on this device (options.device is not
    // read); what it had to prepare counts in setup_seconds, which is the
    // time this device has spent being made and prepared so far.
    Mesh extract(const VolumeView& volume, const ExtractOptions& options, ExtractInfo* info = nullptr);

    // `volume`, validated, kept on this device (see ResidentVolume). Throws
    // vkiso::Error for a bad volume or one the device cannot hold.
    ResidentVolume upload(const VolumeView& volume);
    // The mesh extract(the uploaded volume, options, info) gives, without
    // reading or uploading the samples again. Throws vkiso::Error for a
    // volume another device uploaded, or one moved from.
    Mesh extract(const ResidentVolume& volume, const ExtractOptions& options, ExtractInfo* info = nullptr);
    // extract_labels(volume, options, info) on this device (options.device
    // is not read).
    std::map<std::int64_t, Mesh> extract_labels(const VolumeView& volume, const LabelOptions& options,
                                                ExtractInfo* info = nullptr);

    // Whether extract_smoothed runs here: a Vulkan device with shaderFloat64
    // (gpu::DeviceInfo::float64); false on "cpu" and "reference".
    bool smooths_on_device() const;
    // extract(volume, options, info) followed by Taubin smoothing on the
    // grid's mesh, before the frame (vkiso/post.hpp's smooth_taubin with
    // `smooth` and `faces`, may be null), the mesh staying on the device
    // until it is smoothed (gpu::Extractor::extract_smoothed): the same
    // bytes as smooth_taubin on extract()'s grid mesh, on lavapipe. Not with
    // options.drop_degenerate or plane_offsets. Throws vkiso::Error where
    // smooths_on_device() is false, or for a volume record() cannot take in
    // one slab.
    Mesh extract_smoothed(const VolumeView& volume, const ExtractOptions& options, const TaubinOptions& smooth,
                          const GridFaces* faces, ExtractInfo* info = nullptr);
    // The same with windowed-sinc smoothing (smooth_windowed_sinc's bytes).
    Mesh extract_smoothed(const VolumeView& volume, const ExtractOptions& options, const SincOptions& smooth,
                          const GridFaces* faces, ExtractInfo* info = nullptr);

    const std::string& label() const;     // the device that extracts, e.g. "cpu" (ExtractInfo::device)
    const std::string& fallback() const;  // ExtractInfo::fallback

private:
    struct State;
    std::unique_ptr<State> state_;
};

}  // namespace vkiso

// --- Label maps (issue 28) ---------------------------------------------------
namespace vkiso {

// How to extract a label map's surfaces: discrete Marching Cubes, one closed
// surface per label, every label in one pass over the volume (docs/labels.md).
struct LabelOptions {
    // The labels to extract; empty: every value the volume holds but 0 (the
    // background, as VTK users expect). Each must be present in the volume.
    std::vector<std::int64_t> labels;
    // As ExtractOptions::device: "cpu" (all cores), "reference" (the
    // one-thread oracle) or a Vulkan device ("lavapipe", "gpu", "gpu:K",
    // "auto"), every one the same bytes. A Vulkan device keeps the volume
    // resident and extracts the labels one after the other from it.
    std::string device = "cpu";
    // true: neighbouring labels' surfaces coincide exactly wherever a cell holds
    // two values (and every face's cut is decided by its values alone); false:
    // each label takes its own Marching Cubes case everywhere, as
    // vtkDiscreteFlyingEdges3D does (the same triangle counts as VTK).
    bool shared_faces = true;
    // The label's side: below (the default) faces every triangle into its
    // label, toward increasing indicator; above faces it out of the label.
    Inside inside = Inside::below;
};

// Every distinct value of a label map, ascending. Throws vkiso::Error unless
// the view validates and holds integers only (an f32 map: whole numbers of
// magnitude below 2^24, naming the first sample that is not).
std::vector<std::int64_t> labels_present(const VolumeView& volume);

// One mesh per label, keyed by label. Label L's mesh is Marching Cubes on its
// indicator (1 where a sample is L) at 0.5: vertices at lattice-edge
// midpoints, one per cut edge, normals the indicator's unit gradient (central
// differences, as extract() computes them); triangles face into the label
// (toward increasing indicator; with options.inside above, out of it);
// vertex and triangle order as extract()'s; each mesh mapped by the
// volume's frame as extract() maps its mesh (transform_mesh).
// Throws vkiso::Error for a bad or non-integer volume, a label not present
// (naming it) or an unknown or unusable device.
std::map<std::int64_t, Mesh> extract_labels(const VolumeView& volume, const LabelOptions& options = {},
                                            ExtractInfo* info = nullptr);

}  // namespace vkiso

// --- Pieces of a grid (issue 32: vkiso.dask) ---------------------------------
namespace vkiso {

// Sample margin a box needs beyond the points it owns, on each side of each
// axis (or the grid's border), for extract_piece to give those points'
// share exactly: as vkiso-mpi's slabs hold on z (kSlabMargin), for the
// same reasons on every axis (SPEC §3).
inline constexpr std::size_t kPieceMargin = 4;

// Where a box of samples lies in a grid, and which points' share is wanted.
// Each array is (x, y, z), in grid indices.
struct PieceRequest {
    std::array<std::size_t, 3> grid{};       // the grid's samples per axis
    std::array<std::size_t, 3> first{};      // the grid index of the box's sample (0, 0, 0)
    std::array<std::size_t, 3> own_begin{};  // the wanted points: [own_begin, own_end) on each axis
    std::array<std::size_t, 3> own_end{};
    unsigned threads = 0;                    // the CPU's threads (0: every hardware thread)
};

// A vertex's key: the grid index of its owner point (i + nx (j + ny k))
// times kKeyStride, plus its rank among that point's vertices. The grid's
// mesh numbers its vertices in ascending key order and its triangles by
// owner point (SPEC §3), so within an x-row of points, in ascending x.
inline constexpr std::uint64_t kKeyStride = 32;

// The share of the grid's mesh that a box of points owns, laid out for
// joining with the other boxes' (vkiso.dask does it in numpy): each own
// x-row's vertices and triangles are consecutive in the grid's mesh.
struct MeshPiece {
    // Its vertices (positions and normals, as extract() gives them: in the
    // world, facing as asked) in the grid's order, and its triangles, wound
    // as extract()'s, whose corners index its vertices followed by
    // foreign_keys: a corner c < vertex_count() is an own vertex, c =
    // vertex_count() + f the vertex of key foreign_keys[f], another box's.
    Mesh mesh;
    std::vector<std::uint64_t> foreign_keys;  // distinct, ascending
    // How many own vertices and triangles each own x-row (j, k) holds, rows
    // in order (k slowest): own_end - own_begin on y times that on z.
    std::vector<std::uint32_t> vertex_rows, triangle_rows;
    // The own vertices another box's triangles may name (a triangle names
    // vertices of points at most one away on each axis: those of the points
    // on the box's faces): their keys, ascending, and their indices.
    std::vector<std::uint64_t> face_keys;
    std::vector<std::uint32_t> face_vertices;
    float lo = 0, hi = 0;  // the box's least and greatest sample (the grid's gradient bound is over all boxes)
};

// The share of points [own_begin, own_end) in the mesh extract(grid,
// options) gives, from `box`, the grid's samples [first, first + box's
// size) on each axis, with the grid's spacing, origin and frame
// (box.first_plane is not read). The box must hold the own points' samples
// and kPieceMargin more on each side (or reach the grid's border there).
// Joining the pieces of a partition of the grid's points into boxes, row
// by row of the grid and box by box along x within a row, corners
// resolved by key, gives extract()'s mesh byte for byte. Runs on the fast CPU path whatever
// options.device says (every device's mesh is its mesh, SPEC §3); not with
// drop_degenerate or plane_offsets. Throws vkiso::Error for a bad box,
// request, iso or sample (naming its grid index).
MeshPiece extract_piece(const VolumeView& box, const PieceRequest& request, const ExtractOptions& options);

}  // namespace vkiso
