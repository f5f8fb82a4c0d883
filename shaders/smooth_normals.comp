#version 460
#extension GL_GOOGLE_include_directive : require
// SMOOTH, NORMALS (a vertex each): as vkiso::recompute_normals, the sum in
// double of its triangles' cross products (p1 - p0) x (p2 - p0) in triangle
// order, made unit; zero where the sum is. glm's cross and length, term for
// term.
#define VKISO_SMOOTH_DOUBLES 1
#include "smooth.glsl"

void main() {
    const uint v = item();
    if (v >= work.vertex_count) return;
    const uint tb = counts[v].y, tn = fill[v].y;
    precise dvec3 sum = dvec3(0.0lf);
    for (uint i = 0u; i < tn; ++i) {
        const uint t = around[tb + i];
        const dvec3 p0 = dvec3(position_of(indices[3u * t]));
        const dvec3 p1 = dvec3(position_of(indices[3u * t + 1u]));
        const dvec3 p2 = dvec3(position_of(indices[3u * t + 2u]));
        precise dvec3 a = p1 - p0, b = p2 - p0;
        precise dvec3 c = dvec3(a.y * b.z - b.y * a.z, a.z * b.x - b.z * a.x, a.x * b.y - b.x * a.y);
        sum += c;
    }
    precise double len2 = sum.x * sum.x + sum.y * sum.y + sum.z * sum.z;
    const double len = sqrt(len2);
    vec3 n = vec3(0.0);
    if (len > 0.0lf) {
        precise dvec3 unit = sum / len;
        n = vec3(unit);
    }
    vertices[v].n[0] = n.x;
    vertices[v].n[1] = n.y;
    vertices[v].n[2] = n.z;
}
