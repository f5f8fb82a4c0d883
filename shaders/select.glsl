// What BRICKS, SELECT and COMPACT share: the ranges of the segments and
// bricks (from the first sample plane's in NEIGHBOURHOOD), the test of a
// range against the iso-value (select.comp says why), and the spans of a
// segment that may hold surface. BRICKS, which writes the bricks' ranges,
// defines VKISO_WRITES_BRICKS first.
#ifndef VKISO_SELECT_GLSL
#define VKISO_SELECT_GLSL

#include "lattice.glsl"  // (which the tables' reach, kNearSampleLow and kNearSampleHigh, come with)
#include "span_steps.glsl"
#include "vkiso/tables.glsl"

#ifdef VKISO_WRITES_BRICKS
layout(std430, binding = VKISO_BINDING_NEIGHBOURHOOD) buffer Neighbourhood { vec2 neighbourhood[]; };
#else
layout(std430, binding = VKISO_BINDING_NEIGHBOURHOOD) readonly buffer Neighbourhood { vec2 neighbourhood[]; };
#endif
layout(binding = VKISO_BINDING_NEIGHBOURHOOD_TEXELS) uniform usamplerBuffer neighbourhood_texels;

uint extended_bricks() { return (pc.ext_end - pc.ext_begin) * bricks_per_plane(); }

// Where the bricks' ranges begin in the buffer: after the sample planes' segments'.
uint first_brick_range() { return (pc.sample_end - pc.sample_begin) * pc.ny * pc.segments; }

vec2 neighbourhood_at(uint i) {
    return SAMPLE_TEXELS != 0 ? uintBitsToFloat(texelFetch(neighbourhood_texels, int(i)).xy) : neighbourhood[i];
}
// Segment s, brick b of the extended planes.
vec2 segment_range(uint s) { return neighbourhood_at(s + (pc.ext_begin - pc.sample_begin) * pc.ny * pc.segments); }
vec2 brick_range(uint b) { return neighbourhood_at(first_brick_range() + b + (pc.ext_begin - pc.sample_begin) * bricks_per_plane()); }
bool may_hold_surface(vec2 r) { return r.y >= pc.iso_low && r.x <= pc.iso_high; }

// Of the segment at x-segment x of row j of sample plane k (counted from
// the first; one that may hold surface), the spans that may: bit b for
// span b, where span b's ranges in the segment's neighbourhood rows
// (RANGES's, span_steps.glsl) may together hold the iso-value. SELECT
// counts them, COMPACT lists them. (Rows past the grid's edge are read as
// the edge's again, which changes no range: every lane reads all sixteen,
// in a loop llvmpipe unrolls.)
uint span_mask(uint x, int j, int k) {
    const uint S = pc.segments, ny = pc.ny, planes = pc.sample_end - pc.sample_begin;
    const float inf = uintBitsToFloat(0x7f800000u);
    vec2 spans[VKISO_SEGMENT_SPANS];
    for (int s = 0; s < VKISO_SEGMENT_SPANS; ++s) spans[s] = vec2(inf, -inf);
    for (int dz = kNearSampleLow; dz <= kNearSampleHigh; ++dz)
        for (int dy = kNearSampleLow; dy <= kNearSampleHigh; ++dy) {
            const uint z = uint(clamp(k + dz, 0, int(planes) - 1)), y = uint(clamp(j + dy, 0, int(ny) - 1));
            const uint at = x + S * (y + ny * z);
            const uvec4 w = SAMPLE_TEXELS != 0 ? texelFetch(range_texels, int(at)) : ranges[at];
            const vec2 row = uintBitsToFloat(w.xy);
            for (int s = 0; s < VKISO_SEGMENT_SPANS; ++s) {
                const vec2 r = span_range(row, w.zw, s);
                spans[s] = vec2(min(spans[s].x, r.x), max(spans[s].y, r.y));
            }
        }
    uint mask = 0u;
    for (int s = 0; s < VKISO_SEGMENT_SPANS; ++s) mask |= (may_hold_surface(spans[s]) ? 1u : 0u) << s;
    return mask;
}
#endif
