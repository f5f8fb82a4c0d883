#version 460
// RANGES: the min/max structure, once per volume whatever the iso-value (the
// paper's "speed up" of the active-cell search). Each workgroup reduces one
// segment of one sample row to the least and greatest of its samples, read
// as every other pass reads them (sample_value).
#extension GL_GOOGLE_include_directive : require
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_KHR_shader_subgroup_arithmetic : require
#include "lattice.glsl"

layout(local_size_x = VKISO_SEGMENT) in;

shared vec2 subgroup_range[VKISO_SEGMENT];

void main() {
    const uint segment = group_index();
    const uint rows = (pc.sample_end - pc.sample_begin) * pc.ny;
    if (segment >= rows * pc.segments) return;  // past the end of a folded dispatch (whole group)
    const uint row = segment / pc.segments;
    const uint x = (segment - row * pc.segments) * VKISO_SEGMENT + gl_LocalInvocationID.x;
    const float inf = uintBitsToFloat(0x7f800000u);
    float low = inf, high = -inf;
    if (x < pc.nx) {
        low = high = sample_value(x + pc.nx * row);
    }
    low = subgroupMin(low);
    high = subgroupMax(high);
    if (subgroupElect()) subgroup_range[gl_SubgroupID] = vec2(low, high);
    barrier();
    if (gl_LocalInvocationIndex == 0u) {
        vec2 r = subgroup_range[0];
        for (uint s = 1u; s < gl_NumSubgroups; ++s) r = vec2(min(r.x, subgroup_range[s].x), max(r.y, subgroup_range[s].y));
        ranges[segment] = r;
    }
}
