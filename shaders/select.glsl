// What BRICKS, SELECT and COMPACT share: the ranges of the segments and
// bricks (from the first sample plane's in NEIGHBOURHOOD), and the test of a
// range against the iso-value (select.comp says why). BRICKS, which writes
// the bricks' ranges, defines VKISO_WRITES_BRICKS first.
#ifndef VKISO_SELECT_GLSL
#define VKISO_SELECT_GLSL

#include "bindings.glsl"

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

#endif
