#version 460
// SELECT: which segments of the extended planes may hold surface. A grid
// point's slots and tetrahedra read lattice points whose samples lie from
// kNearSampleLow to kNearSampleHigh away on every axis (-1 and 2: a CCL
// tetrahedron reaches the centre of the next cell up, the mean of its
// corners), so a segment is empty when every sample of its neighbourhood,
// those rows and one segment on each side, lies on one side of the
// iso-value.
//
// The test keeps a margin (iso_low, iso_high: the host's select_margin)
// because a centre is a rounded mean, which may pass its largest corner by
// a few ulps. It only ever marks more segments active, never fewer.
#extension GL_GOOGLE_include_directive : require
#include "lattice.glsl"
#include "vkiso/tables.glsl"

layout(local_size_x = VKISO_POINT_GROUP) in;

void main() {
    const uint segment = group_index() * VKISO_POINT_GROUP + gl_LocalInvocationID.x;
    if (segment >= extended_segments()) return;
    const int S = int(pc.segments);
    const int row = int(segment) / S;
    const int s = int(segment) - row * S;
    const int j = row % int(pc.ny), k = int(pc.ext_begin) + row / int(pc.ny);
    const float inf = uintBitsToFloat(0x7f800000u);
    float low = inf, high = -inf;
    for (int z = max(k + kNearSampleLow, 0); z <= min(k + kNearSampleHigh, int(pc.nz) - 1); ++z)
        for (int y = max(j + kNearSampleLow, 0); y <= min(j + kNearSampleHigh, int(pc.ny) - 1); ++y) {
            const int base = S * (y + int(pc.ny) * (z - int(pc.sample_begin)));
            for (int x = max(s - 1, 0); x <= min(s + 1, S - 1); ++x) {
                const vec2 r = ranges[base + x];
                low = min(low, r.x);
                high = max(high, r.y);
            }
        }
    segment_rank[segment] = uvec2(high >= pc.iso_low && low <= pc.iso_high ? 1u : 0u, 0u);
}
