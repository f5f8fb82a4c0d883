#version 460
// SELECT: which segments of the extended planes may hold surface. A grid
// point's slots and tetrahedra read lattice points whose samples lie from
// kNearSampleLow to kNearSampleHigh away on every axis (-1 and 2: a CCL
// tetrahedron reaches the centre of the next cell up, the mean of its
// corners), so a segment is empty when every sample of its neighbourhood,
// that far around it on every axis, lies on one side of the iso-value. RANGES and NEIGHBOURHOOD have found each segment's range
// over that neighbourhood already, so SELECT reads one.
//
// The test keeps a margin (iso_low, iso_high: the host's select_margin)
// because a centre is a rounded mean, which may pass its largest corner by
// a few ulps. It only ever marks more segments active, never fewer.
#extension GL_GOOGLE_include_directive : require
#include "bindings.glsl"

layout(local_size_x = VKISO_POINT_GROUP) in;

layout(std430, binding = VKISO_BINDING_NEIGHBOURHOOD) readonly buffer Neighbourhood { vec2 neighbourhood[]; };
layout(binding = VKISO_BINDING_NEIGHBOURHOOD_TEXELS) uniform usamplerBuffer neighbourhood_texels;

void main() {
    const uint segment = group_index() * VKISO_POINT_GROUP + gl_LocalInvocationID.x;
    if (segment >= extended_segments()) return;
    // The same segment, counted from the first sample plane.
    const uint i = segment + (pc.ext_begin - pc.sample_begin) * pc.ny * pc.segments;
    const vec2 r = SAMPLE_TEXELS != 0 ? uintBitsToFloat(texelFetch(neighbourhood_texels, int(i)).xy) : neighbourhood[i];
    segment_rank[segment] = uvec2(r.y >= pc.iso_low && r.x <= pc.iso_high ? 1u : 0u, 0u);
}
