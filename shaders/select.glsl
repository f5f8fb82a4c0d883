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
// the first; one that may hold surface), the spans that may: bit s for
// span s, where of span s's ranges in the segment's neighbourhood rows
// (RANGES's, span_steps.glsl) one reaches down to the iso-value and one up
// to it. SELECT counts them, COMPACT lists them. Each row's steps are
// compared with the iso-value's place in them, not turned back into
// values, a byte of steps a span, four spans a word at once (reaches).
// The rows are the method's (pc.near_rows: 4 for MC and MT6, within their
// cell, 6 for MT5, whose even points own face diagonals back a row in y,
// 16 for CCL), which the segment's neighbourhood, over every method's,
// holds. (Rows past the grid's edge are read as the edge's again, which
// changes nothing.)
int near_row(uint n) { return int(pc.near_rows << (24u - 8u * n)) >> 24; }  // byte n, signed
uint span_mask(uint x, int j, int k) {
    const uint S = pc.segments, ny = pc.ny, planes = pc.sample_end - pc.sample_begin;
    uvec2 down = uvec2(0u), up = uvec2(0u);  // bit 7 of byte s: a row where span s reaches down to the iso-value, up to it
    const int y_low = near_row(0u), y_high = near_row(1u), z_low = near_row(2u), z_high = near_row(3u);
    for (int dz = z_low; dz <= z_high; ++dz)
        for (int dy = y_low; dy <= y_high; ++dy) {
            const uint z = uint(clamp(k + dz, 0, int(planes) - 1)), y = uint(clamp(j + dy, 0, int(ny) - 1));
            const uint at = x + S * (y + ny * z);
            const uvec4 w = SAMPLE_TEXELS != 0 ? texelFetch(range_texels, int(at)) : ranges[at];
            const uvec2 reach = row_reaches(uintBitsToFloat(w.xy), pc.iso_low, pc.iso_high);
            down |= reaches_down(w.zw, reach.x);
            up |= reaches_up(w.zw, reach.y);
        }
    // Spans past the end of the row hold no point (their steps are empty,
    // which a row may still pass).
    const uint spans = min(uint(VKISO_SEGMENT_SPANS), (pc.nx - x * VKISO_SEGMENT + VKISO_SPAN - 1u) / VKISO_SPAN);
    return span_bits(down & up) & ((1u << spans) - 1u);
}
#endif
