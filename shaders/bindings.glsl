// The buffers and push constants of the per-point passes.
#ifndef VKISO_BINDINGS_GLSL
#define VKISO_BINDINGS_GLSL

#include "config.h"

layout(push_constant) uniform Push { PointPass pc; };

// The samples' type (VKISO_SAMPLE_*), fixed when the pipeline is built so
// that the decoding folds away.
layout(constant_id = 0) const int SAMPLE_TYPE = VKISO_SAMPLE_F32;
// Whether the samples, and the ranges and neighbourhoods made of them, are
// read from texel buffers (1) or storage buffers (0), also fixed with the
// pipeline: a texel buffer holds fewer elements on some devices
// (maxTexelBufferElements) than a slab's samples.
layout(constant_id = 1) const int SAMPLE_TEXELS = 0;
// Samples in a 32-bit word, and in a 16-byte block.
const uint kSamplesPerWord = SAMPLE_TYPE == VKISO_SAMPLE_F32 ? 1u
                           : SAMPLE_TYPE == VKISO_SAMPLE_U16 || SAMPLE_TYPE == VKISO_SAMPLE_I16 ? 2u : 4u;
const uint kSamplesPerBlock = 4u * kSamplesPerWord;

layout(std430, binding = VKISO_BINDING_SAMPLES) readonly buffer Samples { uint sample_words[]; };
layout(binding = VKISO_BINDING_SAMPLE_TEXELS) uniform usamplerBuffer sample_texels;
layout(binding = VKISO_BINDING_SAMPLE_BLOCKS) uniform usamplerBuffer sample_blocks;
layout(std430, binding = VKISO_BINDING_POINT_WORDS) buffer PointWords { uvec2 point_words[]; };
layout(std430, binding = VKISO_BINDING_BATCH_PREFIX) buffer BatchPrefix { uvec2 batch_prefix[]; };
layout(std430, binding = VKISO_BINDING_RANGES) buffer Ranges { uvec4 ranges[]; };  // (span_steps.glsl)
layout(binding = VKISO_BINDING_RANGE_TEXELS) uniform usamplerBuffer range_texels;
layout(std430, binding = VKISO_BINDING_ACTIVE) buffer Active { uvec2 brick_rank[]; };
layout(std430, binding = VKISO_BINDING_SEGMENT_RANK) buffer SegmentRank { uvec2 segment_rank[]; };
layout(std430, binding = VKISO_BINDING_LIST) buffer List { uvec4 list[]; };  // ActiveSpan (a store of one vector, not of four members)
layout(std430, binding = VKISO_BINDING_WORK) buffer WorkBlock { Work work; };
layout(std430, binding = VKISO_BINDING_SURFACE) buffer Surface { uint surface[]; };
layout(binding = VKISO_BINDING_POINT_WORDS_TEXELS) uniform usamplerBuffer point_words_texels;
layout(binding = VKISO_BINDING_BATCH_PREFIX_TEXELS) uniform usamplerBuffer batch_prefix_texels;
layout(binding = VKISO_BINDING_LIST_TEXELS) uniform usamplerBuffer list_texels;
layout(binding = VKISO_BINDING_SEGMENT_RANK_TEXELS) uniform usamplerBuffer segment_rank_texels;
layout(binding = VKISO_BINDING_SURFACE_TEXELS) uniform usamplerBuffer surface_texels;

// What an earlier pass wrote, read back through texel views where the
// passes read texels (llvmpipe gathers a fetch's lanes; a storage load it
// does lane by lane).
uvec2 point_words_at(uint i) { return SAMPLE_TEXELS != 0 ? texelFetch(point_words_texels, int(i)).xy : point_words[i]; }
uvec2 batch_prefix_at(uint batch) {
    return SAMPLE_TEXELS != 0 ? texelFetch(batch_prefix_texels, int(batch)).xy : batch_prefix[batch];
}
ActiveSpan list_at(uint rank) {
    const uvec4 a = SAMPLE_TEXELS != 0 ? texelFetch(list_texels, int(rank)) : list[rank];
    return ActiveSpan(a.x, a.y, a.z, a.w);
}
uvec2 segment_rank_at(uint s) { return SAMPLE_TEXELS != 0 ? texelFetch(segment_rank_texels, int(s)).xy : segment_rank[s]; }
uint surface_at(uint i) { return SAMPLE_TEXELS != 0 ? texelFetch(surface_texels, int(i)).x : surface[i]; }

// The workgroup's index in a dispatch folded into y past VKISO_MAX_GROUPS_X.
uint group_index() { return gl_WorkGroupID.y * gl_NumWorkGroups.x + gl_WorkGroupID.x; }

// groups workgroups, folded into y past VKISO_MAX_GROUPS_X (for the
// dispatches sized on the device).
Dispatch folded(uint groups) {
    Dispatch d;
    d.x = min(groups, uint(VKISO_MAX_GROUPS_X));
    d.y = groups == 0u ? 1u : (groups + d.x - 1u) / d.x;
    d.z = 1u;
    d.pad = 0u;
    return d;
}

// Segments of the extended planes, in grid order: x-segment fastest, then
// y, then z.
uint extended_segments() { return (pc.ext_end - pc.ext_begin) * pc.ny * pc.segments; }

// Bricks of a plane: VKISO_BRICK segments each, the last one fewer.
uint bricks_per_plane() { return (pc.ny * pc.segments + VKISO_BRICK - 1u) / VKISO_BRICK; }
// The segments of brick b (counted from any plane, as long as segments are
// counted from the same one): [brick_first_segment, brick_end_segment).
uint brick_first_segment(uint b) {
    const uint per_plane = bricks_per_plane(), k = b / per_plane;
    return k * pc.ny * pc.segments + (b - k * per_plane) * VKISO_BRICK;
}
uint brick_end_segment(uint b) {
    const uint k = b / bricks_per_plane();
    return min(brick_first_segment(b) + VKISO_BRICK, (k + 1u) * pc.ny * pc.segments);
}

// A batch's spans are those of the list from VKISO_BATCH_SPANS * batch on,
// and a point's place in its batch runs over them in turn, VKISO_SPAN a span.
uint span_of_place(uint batch, uint place) { return batch * VKISO_BATCH_SPANS + place / VKISO_SPAN; }
ivec3 span_first_point(ActiveSpan a) { return ivec3(a.x0, a.y, a.z); }
// The point of a span at `offset` from its first point; false past the end of its row.
bool span_point(ivec3 first, uint offset, out ivec3 p) {
    p = first + ivec3(offset, 0, 0);
    return uint(p.x) < pc.nx;
}

// The points of a batch that write a vertex or a triangle, as CLASSIFY
// lists them in `surface` from the batch's first element on, one word
// each: its place in the batch (bits 0-7), the triangles it owns (from
// kOwnedShift), and in the first word also their number (from
// kWritersShift).
const uint kWritersShift = 8u, kOwnedShift = 16u;
const uint kWriterPlaceBits = (1u << kWritersShift) - 1u, kWritersBits = (1u << (kOwnedShift - kWritersShift)) - 1u;

// A writing point's words in `point_words`, which CLASSIFY writes and
// GENERATE reads together: .x its cut word (scheme.glsl), .y what the
// points of its batch before it own, vertices in the low 16 bits and
// triangles in the high (a batch owns at most 64 x 32 vertices and
// 64 x 24 triangles). With its batch's scanned batch_prefix, where the
// point writes. No other point of a batch has words: GENERATE reads
// those of the owners of cut slots, which write.
const uint kPrefixShift = 16u;
uint pack_counts(uint vertices, uint triangles) { return vertices | triangles << kPrefixShift; }
uvec2 unpack_counts(uint word) { return uvec2(word & ((1u << kPrefixShift) - 1u), word >> kPrefixShift); }

// Where the point words of grid point q of an active span are kept: its
// span's rank in the list, from its segment's first active span's and the
// active spans of the segment before it; its batch (`batch`, which finds
// the batch's scanned counts); then its place in the span.
uint point_slot(ivec3 q, out uint batch) {
    const uint x = uint(q.x);
    const uint segment = x / VKISO_SEGMENT + pc.segments * (uint(q.y) + pc.ny * (uint(q.z) - pc.ext_begin));
    const uvec2 first_and_mask = segment_rank_at(segment);
    const uint before = first_and_mask.y & ((1u << (x % VKISO_SEGMENT / VKISO_SPAN)) - 1u);
    const uint span = first_and_mask.x + uint(bitCount(before));
    batch = span / VKISO_BATCH_SPANS;
    return span * VKISO_SPAN + x % VKISO_SPAN;
}

#endif
