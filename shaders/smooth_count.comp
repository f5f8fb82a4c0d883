#version 460
#extension GL_GOOGLE_include_directive : require
// SMOOTH, COUNT (a triangle each): the slots each vertex's rows need, as
// post::vertex_neighbours and vertex_triangles count them: .x two for each
// edge of a triangle with distinct ends (one at each end), .y one for each
// corner.
#include "smooth.glsl"

void main() {
    const uint t = item();
    if (t >= work.triangle_count) return;
    for (uint c = 0u; c < 3u; ++c) {
        const uint a = indices[3u * t + c], b = indices[3u * t + (c + 1u) % 3u];
        if (a != b) {
            atomicAdd(counts[a].x, 1u);
            atomicAdd(counts[b].x, 1u);
        }
        atomicAdd(counts[a].y, 1u);
    }
}
