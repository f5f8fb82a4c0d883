// Constants and the push-constant block shared by src/gpu and shaders/:
// written once, included by both the C++ and the GLSL.
#ifndef VKISO_GPU_CONFIG_H
#define VKISO_GPU_CONFIG_H

// Invocations per workgroup for the per-point passes (classify, generate):
// 64 fills two NVIDIA warps or eight lavapipe subgroups of 8.
#define VKISO_POINT_GROUP 64
// The min/max structure's unit: a segment, this many consecutive points of
// one x-row (the last segment of a row runs past its end).
#define VKISO_SEGMENT VKISO_POINT_GROUP
// What CLASSIFY visits: a span, this many consecutive points of a segment.
// SELECT finds which spans of a segment may hold surface (from RANGES's
// steps, span_steps.glsl) and COMPACT lists those only: on the 256^3
// sphere a quarter of its active segments' points, on ch2 a half.
#define VKISO_SPAN 8
#define VKISO_SEGMENT_SPANS (VKISO_SEGMENT / VKISO_SPAN)
// CLASSIFY's and GENERATE's unit: a batch, VKISO_BATCH_SPANS consecutive
// spans of the list (VKISO_SEGMENT points, from anywhere in the grid). One
// workgroup of CLASSIFY handles one batch, one of GENERATE one or more.
#define VKISO_BATCH_SPANS VKISO_SEGMENT_SPANS
// The batches of `spans` active spans, and those that hold the `count`
// spans of the list from span `first` on (a part of GENERATE's).
#define VKISO_BATCHES_OF(spans) (((spans) + VKISO_BATCH_SPANS - 1u) / VKISO_BATCH_SPANS)
#define VKISO_BATCHES_HOLDING(first, count) ((count) == 0u ? 0u : VKISO_BATCHES_OF((first) + (count)) - (first) / VKISO_BATCH_SPANS)
// The workgroup width of CLASSIFY and GENERATE, a specialization constant
// (the ids 0 and 1 are bindings.glsl's): a divisor of VKISO_SEGMENT, whose
// invocations take a batch's points in turns.
#define VKISO_SPEC_POINT_LANES 2
// Batches a GENERATE workgroup of `lanes` invocations takes: as many as
// CLASSIFY's turns, but no invocation more than VKISO_SEGMENT points
// (lavapipe stops a loop after ~65,535 turns over an invocation's life,
// and CCL's points loop over a hundred indices each).
#define VKISO_GENERATE_BATCHES(lanes) ((lanes) < VKISO_SEGMENT / (lanes) ? (lanes) : VKISO_SEGMENT / (lanes))
// The search's coarse unit: a brick, this many consecutive segments of one
// z-plane (the last brick of a plane may hold fewer). SELECT looks at each
// brick's range first and at its segments only where that straddles the
// iso-value, so a new iso-value costs work in proportion to the bricks
// near the surface, not to the grid's segments.
#define VKISO_BRICK 64
// Invocations per workgroup of the scan, and elements each one scans: 128 is
// all Vulkan guarantees (maxComputeWorkGroupInvocations); a block of 1024
// keeps three levels enough for 2^30 bricks or segments and every loop short (lavapipe
// stops shader loops after ~65,535 iterations).
#define VKISO_SCAN_GROUP 128
#define VKISO_SCAN_PER_INVOCATION 8
#define VKISO_SCAN_BLOCK (VKISO_SCAN_GROUP * VKISO_SCAN_PER_INVOCATION)
// The scan's shared memory: a uint and a uvec2 per possible subgroup.
#define VKISO_SCAN_SHARED_BYTES (VKISO_SCAN_GROUP * 12)
// Levels of a scan: 1024^3 elements and more with four.
#define VKISO_SCAN_LEVELS 4
// Dispatches wider than this are folded into a second dimension
// (maxComputeWorkGroupCount[0] is at least 65,535 everywhere).
#define VKISO_MAX_GROUPS_X 32768

// The binding ids of the per-point passes' buffers, in set 0. Each pass's
// descriptor layout holds those its shader uses (read from its SPIR-V,
// src/gpu/spirv_reflect.hpp), bound by these ids from the engine's table
// (Bindings in src/gpu/pass.hpp); no list elsewhere follows this order.
#define VKISO_BINDING_SAMPLES 0   // the slab's sample planes, in their own type, packed in 32-bit words
#define VKISO_BINDING_POINT_WORDS 1     // uvec2 per point of a batch; of one that writes, its words (bindings.glsl)
#define VKISO_BINDING_BATCH_PREFIX 2    // uvec2 per batch (+1): the vertices and triangles its points own, scanned
#define VKISO_BINDING_VERTICES 3  // 6 floats per vertex: position, normal (the PLY layout)
#define VKISO_BINDING_INDICES 4   // 3 uints per triangle
#define VKISO_BINDING_INDIRECT 5  // one VkDrawIndexedIndirectCommand (5 uints)
#define VKISO_BINDING_TABLES 6    // the case tables (tables::kGpuTables), a uniform texel buffer of ints
#define VKISO_BINDING_RANGES 7    // uvec4 per segment of the sample planes' rows: min, max of its samples and of its spans' (span_steps.glsl)
#define VKISO_BINDING_ACTIVE 8    // uvec2 per brick of the extended planes (+1): its spans that may hold surface, scanned
#define VKISO_BINDING_LIST 9      // ActiveSpan per active span, in grid order
#define VKISO_BINDING_WORK 10     // the Work block below, written on the device
#define VKISO_BINDING_TOTALS 11   // PlaneTotals per extended plane and one more: what comes before it
#define VKISO_BINDING_NEIGHBOURHOOD 12  // vec2 per segment of the sample planes: min, max over what it reads; then per brick
#define VKISO_BINDING_SURFACE 13  // uint per point of a batch: the batch's points that write, listed (bindings.glsl)
#define VKISO_BINDING_STATUS 14   // 4 uints: overflow, vertices, triangles, 0 (gpu::DrawStatus)
#define VKISO_BINDING_SAMPLE_TEXELS 15  // the samples of binding 0 again, a uniform texel buffer of their own type
#define VKISO_BINDING_SAMPLE_BLOCKS 16  // and again, 16 bytes a texel (R32G32B32A32_UINT), for RANGES
#define VKISO_BINDING_RANGE_TEXELS 17   // binding 7 again, a uniform texel buffer (R32G32B32A32_UINT), for NEIGHBOURHOOD and SELECT
#define VKISO_BINDING_NEIGHBOURHOOD_TEXELS 18  // binding 12 again, the same, for BRICKS, SELECT and COMPACT
#define VKISO_BINDING_SEGMENT_RANK 19  // uvec2 per segment of the extended planes: an active one's first span's place in LIST, and its spans' mask
// The per-point buffers again as uniform texel buffers, where the samples
// are read so (for CLASSIFY and GENERATE, which read what the passes before
// them wrote): the point words, batch prefixes and segments' ranks
// (R32G32_UINT), the list (R32G32B32A32_UINT) and the surface list (R32_UINT).
#define VKISO_BINDING_POINT_WORDS_TEXELS 20
#define VKISO_BINDING_BATCH_PREFIX_TEXELS 21
#define VKISO_BINDING_LIST_TEXELS 22
#define VKISO_BINDING_SEGMENT_RANK_TEXELS 23
#define VKISO_BINDING_SURFACE_TEXELS 24
#define VKISO_POINT_BINDINGS 25
// Of them uniform texel buffers: the tables and the nine views above (the
// rest are storage buffers). With VKISO_POINT_BINDINGS, what a pass may bind
// at most: the device limits checked (context.cpp).
#define VKISO_POINT_TEXEL_BINDINGS 10
// The label table's layout (src/gpu/label_cuts.hpp), in words after the
// case tables (tables.glsl's kLabelCutsFirst): its cases' first entries,
// the cube's faces' corners, then its entries.
#define VKISO_LABEL_FACE_CORNERS 256
#define VKISO_LABEL_ENTRIES 280
#define VKISO_LABEL_ENTRY_WORDS 9
// Bytes of a texel of VKISO_BINDING_SAMPLE_BLOCKS: sample buffers are whole blocks.
#define VKISO_SAMPLE_BLOCK_BYTES 16
// The point passes read the tables through texel fetches, and on a CPU
// device (lavapipe), where a texel buffer can hold the slab's samples, the
// samples too (Engine's constructor says why not on GPUs): llvmpipe gathers
// a fetch's lanes as one vector, but loads from a storage buffer lane after
// lane, each behind a branch and a bounds check.
// The scan's own set: the level being scanned, its block totals, and the
// Work block that holds each level's count and dispatch.
#define VKISO_SCAN_BINDING_DATA 0
#define VKISO_SCAN_BINDING_SUMS 1
#define VKISO_SCAN_BINDING_WORK 2
#define VKISO_SCAN_BINDING_DATA_TEXELS 3  // the level again, a uniform texel buffer (R32G32_UINT), where the scan reads texels
#define VKISO_SCAN_BINDINGS 4

// Sample types in device memory (specialization constant 0 of the passes
// that read samples); the order of vkiso::SampleType.
#define VKISO_SAMPLE_U8 0
#define VKISO_SAMPLE_I8 1
#define VKISO_SAMPLE_U16 2
#define VKISO_SAMPLE_I16 3
#define VKISO_SAMPLE_F32 4
#define VKISO_SAMPLE_TYPES 5

#ifdef __cplusplus
#include <cstdint>
namespace vkiso::gpu {
using uint = std::uint32_t;
struct vec4 { float x, y, z, w; };
struct uvec2 { std::uint32_t x, y; };
struct vec2 { float x, y; };
#define VKISO_STRUCT struct
#else
#define VKISO_STRUCT struct
#endif

// Where a slab sits in the grid. Planes are z = k. The slab's own points are
// those of planes [own_begin, own_end); classification and the scan cover
// the extended planes [ext_begin, ext_end) (one more on each side where the
// grid has them), because triangles refer to vertices owned by neighbouring
// points; samples cover [sample_begin, sample_end).
VKISO_STRUCT PointPass {
    // (The 8-byte members first, where GLSL's std430 and C++ align them alike.)
    vec4 origin;       // xyz
    vec4 spacing;      // xyz
    uvec2 ext_base;    // global (vertex, triangle) ids before the first extended point
    uvec2 out_base;    // global ids of the first vertex and triangle this slab writes
    uint nx, ny, nz;   // the whole grid
    uint sample_begin, sample_end;
    uint sample_offset;  // samples before the first sample plane's in the binding (host memory used in place)
    uint ext_begin, ext_end;
    uint own_begin, own_end;
    uint segments;     // per x-row: ceil(nx / VKISO_SEGMENT)
    float iso;
    // A segment or span whose neighbourhood's samples all lie below iso_low
    // or all above iso_high holds no surface (select.comp says why the margin).
    float iso_low, iso_high;
    // Room in the vertex and index bindings, from out_base on: GENERATE
    // writes nothing past them, TOTALS reports the overflow (gpu::DrawStatus).
    uint vertex_capacity, index_capacity;
    // The whole grid's index of plane 0 where the volume is a slab of it
    // (VolumeView::first_plane): positions are the grid's.
    uint first_plane;
    // The method's rows (tables' kMethodNearRows) that SELECT reads for a
    // span, as far away in y and z as its near points' samples: y low, y
    // high, z low and z high, a signed byte each from the lowest.
    uint near_rows;
    // Label maps (classify_labels, generate_labels): the label whose surface
    // is extracted, the samples read as its indicator (1 where they hold it,
    // else 0) at iso 0.5; and 1 where neighbouring labels share their faces
    // (LabelOptions::shared_faces), 0 for each label's own MC case.
    float label;
    uint label_faces;
};

// An active span, as COMPACT lists it: where its first point is, worked
// out once rather than by every point (divisions, which llvmpipe does lane
// by lane: with the row's index in their place, 8 bytes, CLASSIFY took a
// sixth longer on the sphere), padded to 16 bytes.
VKISO_STRUCT ActiveSpan {
    uint x0, y, z, pad;
};

// A VkDispatchIndirectCommand, padded to 16 bytes.
VKISO_STRUCT Dispatch {
    uint x, y, z, pad;
};

// What the sparse passes work out on the device for the ones after them:
// how many spans are active and the dispatches over them, so no count
// has to come back to the host between passes.
VKISO_STRUCT Work {
    Dispatch classify;                      // one workgroup per batch
    Dispatch generate;                      // one workgroup per VKISO_GENERATE_BATCHES batches of the own planes
    Dispatch scan[VKISO_SCAN_LEVELS];       // the batches' scan's levels: one workgroup per block
    uint scan_count[VKISO_SCAN_LEVELS];     // elements per level
    uint active_spans;                      // of the extended planes
    uint generate_first;                    // the first active span of the own planes (or of the host's part of them)
    uint generate_count;                    // and how many
};

// What TOTALS finds before an extended plane (counted from the slab's
// first extended point): the vertices and triangles, which place the mesh,
// and the active spans, which the host splits GENERATE by.
VKISO_STRUCT PlaneTotals {
    uint vertices, triangles, spans, pad;
};

// SMOOTH (src/gpu/smooth.cpp, shaders/smooth*.comp): Taubin smoothing of a
// mesh on the device, its bindings (a table of its own) and Work block.
#define VKISO_SMOOTH_GROUP 64            // invocations per workgroup, one vertex or triangle each
#define VKISO_SMOOTH_BINDING_VERTICES 0  // the mesh's vertices, 6 floats each (gpu::DrawTarget)
#define VKISO_SMOOTH_BINDING_INDICES 1   // its indices, 3 uints a triangle
#define VKISO_SMOOTH_BINDING_STATUS 2    // its DrawStatus: the counts, and whether it overflowed
#define VKISO_SMOOTH_BINDING_WORK 3      // SmoothWork below
#define VKISO_SMOOTH_BINDING_COUNTS 4    // uvec2 per vertex: its neighbour and triangle slots, scanned into row starts
#define VKISO_SMOOTH_BINDING_FILL 5      // uvec2 per vertex: slots filled, then .x the neighbours kept
#define VKISO_SMOOTH_BINDING_NEIGHBOURS 6  // uint per neighbour slot (2 per corner)
#define VKISO_SMOOTH_BINDING_AROUND 7    // uint per triangle slot (1 per corner)
#define VKISO_SMOOTH_BINDING_FACES 8     // uint per vertex: the grid faces it lies on (bit 2a lo, 2a + 1 hi)
#define VKISO_SMOOTH_BINDING_POSITIONS 9  // double: four iterates of 3 per vertex, about the box's centre
#define VKISO_SMOOTH_BINDING_PARAMS 10   // SmoothParams, written by the host
#define VKISO_SMOOTH_BINDING_BOUNDS 11   // 8 uints: the box's lo and hi as ordered keys (3 + pad each)
#define VKISO_SMOOTH_BINDING_FACTORS 12  // double: Taubin's lambda and mu, or the sinc filter's coefficients
#define VKISO_SMOOTH_BINDINGS 13

VKISO_STRUCT SmoothWork {
    Work scan;        // the counts' scan (its levels' counts and dispatches)
    Dispatch vertices;   // one invocation per vertex
    Dispatch triangles;  // one per triangle
    uint vertex_count, triangle_count, pad0, pad1;
};

// The host's words for the passes (the doubles are in their own binding:
// shaders without Float64 include this file).
VKISO_STRUCT SmoothParams {
    vec4 face_lo, face_hi;  // xyz: the grid's faces, as float (GridFaces)
    uint faces;             // 1 where the grid's faces are kept, else 0
    uint pad0, pad1, pad2;
};

VKISO_STRUCT SmoothPass {
    uint from;    // Taubin's STEP: the iterate read (0 or 1), the other written; STORE: the one stored
    uint factor;  // Taubin's STEP: 0: lambda, 1: mu (in the factors binding)
    uint term;    // SINC: the Chebyshev term j it adds (1 to the degree)
    uint pad;
};

VKISO_STRUCT ScanPass {
    uint level;  // the level being scanned; its count is in Work
};

#ifdef __cplusplus
}  // namespace vkiso::gpu
#endif
#undef VKISO_STRUCT
#endif
