#version 460
// NEIGHBOURHOOD, the second half of the min/max structure, also once per
// volume: for each segment of the sample planes, the range of RANGES over
// the rows from kNearSampleLow to kNearSampleHigh away in y and z, so it
// covers every sample a point of the segment reads (select.comp says why).
// Planes outside the sample planes are left out; SELECT never asks for a
// segment whose neighbourhood reaches them.
#extension GL_GOOGLE_include_directive : require
#include "lattice.glsl"
#include "vkiso/tables.glsl"

layout(local_size_x = VKISO_POINT_GROUP) in;

layout(std430, binding = VKISO_BINDING_NEIGHBOURHOOD) writeonly buffer Neighbourhood { vec2 neighbourhood[]; };

void main() {
    const uint segment = group_index() * VKISO_POINT_GROUP + gl_LocalInvocationID.x;
    const uint rows = (pc.sample_end - pc.sample_begin) * pc.ny;
    if (segment >= rows * pc.segments) return;
    const int S = int(pc.segments), ny = int(pc.ny);
    const int row = int(segment) / S;
    const int s = int(segment) - row * S;
    const int j = row % ny, k = row / ny;  // k counts from the first sample plane
    const int planes = int(pc.sample_end - pc.sample_begin);
    const float inf = uintBitsToFloat(0x7f800000u);
    vec2 r = vec2(inf, -inf);
    for (int z = max(k + kNearSampleLow, 0); z <= min(k + kNearSampleHigh, planes - 1); ++z)
        for (int y = max(j + kNearSampleLow, 0); y <= min(j + kNearSampleHigh, ny - 1); ++y) {
            const uint i = uint(s + S * (y + ny * z));
            const vec2 q = uintBitsToFloat(SAMPLE_TEXELS != 0 ? texelFetch(range_texels, int(i)).xy : ranges[i].xy);
            r = vec2(min(r.x, q.x), max(r.y, q.y));
        }
    neighbourhood[segment] = r;
}
