#version 460
#extension GL_GOOGLE_include_directive : require
// SMOOTH, BOUNDS (a vertex each): the mesh's box (atomics on ordered keys,
// exact whatever the order), and the grid faces each vertex lies on, as
// smooth.cpp's face_bits: a coordinate equal to a face's, as float.
#include "smooth.glsl"

void main() {
    const uint v = item();
    if (v >= work.vertex_count) return;
    const vec3 p = position_of(v);
    uint bits = 0u;
    for (int a = 0; a < 3; ++a) {
        atomicMin(bounds[a], float_key(p[a]));
        atomicMax(bounds[4 + a], float_key(p[a]));
        if (params.faces != 0u) {
            if (p[a] == params.face_lo[a]) bits |= 1u << (2 * a);
            if (p[a] == params.face_hi[a]) bits |= 1u << (2 * a + 1);
        }
    }
    faces[v] = bits;
}
