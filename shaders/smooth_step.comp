#version 460
#extension GL_GOOGLE_include_directive : require
// SMOOTH, STEP (a vertex each): one Jacobi step of Taubin's, from iterate
// sp.from into the other: x + factor * (mean of the neighbours - x), the
// neighbours summed in increasing index order from 0, as smooth.cpp's
// umbrella (zero for a vertex with none). `precise`: no FMA contraction.
#define VKISO_SMOOTH_DOUBLES 1
#include "smooth.glsl"

void main() {
    const uint v = item();
    if (v >= work.vertex_count) return;
    const uint nb = counts[v].x, n = fill[v].x;
    const dvec3 x = iterate(sp.from, v);
    precise dvec3 u = dvec3(0.0lf);
    if (n != 0u) {
        precise dvec3 sum = dvec3(0.0lf);
        for (uint i = 0u; i < n; ++i) sum += iterate(sp.from, neighbours[nb + i]);
        u = sum / double(n) - x;
    }
    precise dvec3 y = x + factors[sp.factor] * u;
    set_iterate(1u - sp.from, v, y);
}
