#version 460
#extension GL_GOOGLE_include_directive : require
// SMOOTH, STORE (a vertex each): the last iterate back into the mesh, as
// smooth.cpp's store: about the centre again, as float, the grid faces'
// coordinates restored exactly; a vertex with no neighbour to smooth over
// keeps its position.
#define VKISO_SMOOTH_DOUBLES 1
#include "smooth.glsl"

void main() {
    const uint v = item();
    if (v >= work.vertex_count) return;
    if (fill[v].x == 0u) return;
    precise dvec3 x = iterate(sp.from, v) + box_centre();
    vec3 p = vec3(x);
    const uint bits = faces[v];
    for (int a = 0; a < 3 && bits != 0u; ++a) {
        if ((bits & (1u << (2 * a))) != 0u) p[a] = params.face_lo[a];
        if ((bits & (1u << (2 * a + 1))) != 0u) p[a] = params.face_hi[a];
    }
    vertices[v].p[0] = p.x;
    vertices[v].p[1] = p.y;
    vertices[v].p[2] = p.z;
}
