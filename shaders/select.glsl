// What RANGES, BRICKS, SELECT and COMPACT share: the ranges of the segments
// and bricks (from the first sample plane's in NEIGHBOURHOOD) and the span
// codes after them, and the tests of both against the iso-value
// (select.comp says why). BRICKS, which writes
// the bricks' ranges, and RANGES, which writes the span codes, define
// VKISO_WRITES_NEIGHBOURHOOD first.
#ifndef VKISO_SELECT_GLSL
#define VKISO_SELECT_GLSL

#include "lattice.glsl"  // (which the tables' reach, kNearSampleLow and kNearSampleHigh, come with)
#include "span_codes.glsl"
#include "vkiso/tables.glsl"

#ifdef VKISO_WRITES_NEIGHBOURHOOD
layout(std430, binding = VKISO_BINDING_NEIGHBOURHOOD) buffer Neighbourhood { uvec2 neighbourhood[]; };
#else
layout(std430, binding = VKISO_BINDING_NEIGHBOURHOOD) readonly buffer Neighbourhood { uvec2 neighbourhood[]; };
#endif
layout(binding = VKISO_BINDING_NEIGHBOURHOOD_TEXELS) uniform usamplerBuffer neighbourhood_texels;

uint extended_bricks() { return (pc.ext_end - pc.ext_begin) * bricks_per_plane(); }

// Where the bricks' ranges begin in the buffer: after the sample planes' segments'.
uint first_brick_range() { return (pc.sample_end - pc.sample_begin) * pc.ny * pc.segments; }

// (The texel view takes two ranges a texel: the span codes after them are
// read four words a fetch.)
vec2 neighbourhood_at(uint i) {
    if (SAMPLE_TEXELS == 0) return uintBitsToFloat(neighbourhood[i]);
    const uvec4 t = texelFetch(neighbourhood_texels, int(i / 2u));
    return uintBitsToFloat((i & 1u) != 0u ? t.zw : t.xy);
}
// Segment s, brick b of the extended planes.
vec2 segment_range(uint s) { return neighbourhood_at(s + (pc.ext_begin - pc.sample_begin) * pc.ny * pc.segments); }
vec2 brick_range(uint b) { return neighbourhood_at(first_brick_range() + b + (pc.ext_begin - pc.sample_begin) * bricks_per_plane()); }
bool may_hold_surface(vec2 r) { return r.y >= pc.iso_low && r.x <= pc.iso_high; }

// Where the span codes begin in the buffer, in 16-byte units: after every
// range (VKISO_SEGMENT_SPANS words a segment of the sample planes' rows).
uint first_span_codes() { return (first_brick_range() + (pc.sample_end - pc.sample_begin) * bricks_per_plane() + 1u) / 2u; }
const uint kCodeTexels = VKISO_SEGMENT_SPANS / 4u;

// Of the segment at x-segment x of row j of sample plane k (counted from
// the first; one that may hold surface), the spans that may: bit b for
// span b, where the codes of span b over the segment's neighbourhood rows
// (RANGES's, as NEIGHBOURHOOD takes the segment's range) may hold the
// iso-value's. SELECT counts them, COMPACT lists them. (Rows past the
// grid's edge are read as the edge's again, which changes no range: every
// lane reads all sixteen, in a loop llvmpipe unrolls.)
uint span_mask(uint x, int j, int k) {
    const uint S = pc.segments, ny = pc.ny, planes = pc.sample_end - pc.sample_begin;
    const uint codes = first_span_codes();
    uint low[VKISO_SEGMENT_SPANS], high[VKISO_SEGMENT_SPANS];
    for (int b = 0; b < VKISO_SEGMENT_SPANS; ++b) low[b] = 0xffffu, high[b] = 0u;
    for (int dz = kNearSampleLow; dz <= kNearSampleHigh; ++dz)
        for (int dy = kNearSampleLow; dy <= kNearSampleHigh; ++dy) {
            const uint z = uint(clamp(k + dz, 0, int(planes) - 1)), y = uint(clamp(j + dy, 0, int(ny) - 1));
            const uint at = codes + (x + S * (y + ny * z)) * kCodeTexels;
            for (uint h = 0u; h < kCodeTexels; ++h) {
                const uvec4 w = SAMPLE_TEXELS != 0 ? texelFetch(neighbourhood_texels, int(at + h))
                                                   : uvec4(neighbourhood[2u * (at + h)], neighbourhood[2u * (at + h) + 1u]);
                for (uint c = 0u; c < 4u; ++c) {
                    low[4u * h + c] = min(low[4u * h + c], w[c] & 0xffffu);
                    high[4u * h + c] = max(high[4u * h + c], w[c] >> 16);
                }
            }
        }
    const uint below = code_below(pc.iso_low), above = code_above(pc.iso_high);
    uint mask = 0u;
    for (int b = 0; b < VKISO_SEGMENT_SPANS; ++b)
        mask |= (span_may_hold(low[b] | high[b] << 16, below, above) ? 1u : 0u) << b;
    return mask;
}

#endif
