#version 460
#extension GL_GOOGLE_include_directive : require
// SMOOTH, STEP (a vertex each): one Jacobi step of Taubin's, from iterate
// sp.from into the other: x + factor * umbrella, as smooth_taubin.
// `precise`: no FMA contraction.
#define VKISO_SMOOTH_DOUBLES 1
#include "smooth.glsl"

void main() {
    const uint v = item();
    if (v >= work.vertex_count) return;
    const dvec3 x = iterate(sp.from, v);
    const dvec3 u = umbrella(sp.from, v, x);
    precise dvec3 y = x + factors[sp.factor] * u;
    set_iterate(1u - sp.from, v, y);
}
