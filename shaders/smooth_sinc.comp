#version 460
#extension GL_GOOGLE_include_directive : require
// SMOOTH, SINC (a vertex each): term j = sp.term of the windowed-sinc
// filter's Chebyshev sum, as smooth_windowed_sinc computes it: iterates
// 0 to 2 hold T_{j-2}, T_{j-1} and T_j of M = I + umbrella / 2 in turn
// (a ring: T_j goes where T_{j-3} was), iterate 3 the sum of c_i T_i so far.
// `precise`: no FMA contraction.
#define VKISO_SMOOTH_DOUBLES 1
#include "smooth.glsl"

void main() {
    const uint v = item();
    if (v >= work.vertex_count) return;
    const uint j = sp.term;
    if (j == 1u) {
        const dvec3 x0 = iterate(0u, v);
        const dvec3 u = umbrella(0u, v, x0);
        precise dvec3 x1 = x0 + 0.5lf * u;
        set_iterate(1u, v, x1);
        precise dvec3 x3 = factors[0] * x0 + factors[1] * x1;
        set_iterate(3u, v, x3);
        return;
    }
    // T_j = 2 M T_{j-1} - T_{j-2}
    const uint a = (j - 2u) % 3u, b = (j - 1u) % 3u;
    const dvec3 x0 = iterate(a, v), x1 = iterate(b, v);
    const dvec3 u = umbrella(b, v, x1);
    precise dvec3 x2 = 2.0lf * x1 + u - x0;
    set_iterate(j % 3u, v, x2);
    precise dvec3 x3 = iterate(3u, v) + factors[j] * x2;
    set_iterate(3u, v, x3);
}
