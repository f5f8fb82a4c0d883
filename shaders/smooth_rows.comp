#version 460
#extension GL_GOOGLE_include_directive : require
// SMOOTH, ROWS (a vertex each): its neighbours sorted, distinct, and only
// those it is smoothed over (smooth.cpp's smoothing_neighbours: on grid
// faces, those on all of its faces), their number into fill[v].x; the
// triangles around it sorted (a triangle with a repeated index stays listed
// once per corner, as vertex_triangles lists it); and the first iterate, its
// position about the box's centre.
#define VKISO_SMOOTH_DOUBLES 1
#include "smooth.glsl"

void main() {
    const uint v = item();
    if (v >= work.vertex_count) return;
    // Insertion sorts: a row holds a handful of entries.
    const uint nb = counts[v].x, n = fill[v].x;
    for (uint i = 1u; i < n; ++i) {
        const uint u = neighbours[nb + i];
        uint j = i;
        for (; j > 0u && neighbours[nb + j - 1u] > u; --j) neighbours[nb + j] = neighbours[nb + j - 1u];
        neighbours[nb + j] = u;
    }
    const uint mine = faces[v];
    uint kept = 0u;
    for (uint i = 0u; i < n; ++i) {
        const uint u = neighbours[nb + i];  // (kept <= i: no write has passed it)
        if (i > 0u && u == neighbours[nb + i - 1u]) continue;  // a duplicate: position i - 1 holds its value still
        if ((faces[u] & mine) == mine) neighbours[nb + kept++] = u;
    }
    fill[v].x = kept;

    const uint tb = counts[v].y, tn = fill[v].y;
    for (uint i = 1u; i < tn; ++i) {
        const uint t = around[tb + i];
        uint j = i;
        for (; j > 0u && around[tb + j - 1u] > t; --j) around[tb + j] = around[tb + j - 1u];
        around[tb + j] = t;
    }

    precise dvec3 x = dvec3(position_of(v)) - box_centre();
    set_iterate(0u, v, x);
}
