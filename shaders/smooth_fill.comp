#version 460
#extension GL_GOOGLE_include_directive : require
// SMOOTH, FILL (a triangle each): each edge's ends into each other's
// neighbour rows and each triangle into its corners' rows, in whatever order
// the atomics give; ROWS sorts them.
#include "smooth.glsl"

void main() {
    const uint t = item();
    if (t >= work.triangle_count) return;
    for (uint c = 0u; c < 3u; ++c) {
        const uint a = indices[3u * t + c], b = indices[3u * t + (c + 1u) % 3u];
        if (a != b) {
            neighbours[counts[a].x + atomicAdd(fill[a].x, 1u)] = b;
            neighbours[counts[b].x + atomicAdd(fill[b].x, 1u)] = a;
        }
        around[counts[a].y + atomicAdd(fill[a].y, 1u)] = t;
    }
}
