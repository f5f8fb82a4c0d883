// The lattice's arithmetic (SPEC §1, §3), written once: included by the
// reference (reference/lattice.cpp), the fast CPU path (src/cpu/lattice.hpp,
// src/cpu/extract.cpp) and the shaders (shaders/lattice.glsl, and the reads
// the generator writes into tables.glsl), as config.h is for the GPU's
// structs. Each function is one of the paper's steps on values it is given:
// where the values come from (a volume, a cache, a texel buffer) is the
// caller's business, the float operations and their order are this file's.
//
// Bit for bit the same on every device: every device rounds + - * / sqrt
// exactly, nothing here fuses (the C++ is compiled with -ffp-contract=off;
// in GLSL every result is `precise`), no sum is reassociated, no mix() or
// fma(). Sums start from their first term (0 + x is not x when x is -0, and
// shader compilers drop such additions). Values that decide topology are
// flushed (flush_denormal, src/core/denormal.hpp).
//
// In C++ the names live in vkiso::lattice and the vectors are glm's, so the
// two languages read alike.
#ifndef VKISO_LATTICE_MATH_H
#define VKISO_LATTICE_MATH_H

#ifdef __cplusplus
#include <core/denormal.hpp>

#include <glm/vec3.hpp>

#include <cmath>

namespace vkiso::lattice {
using glm::ivec3;
using glm::vec3;
using std::sqrt;
#define VKISO_FN inline
#define VKISO_PRECISE
#else
#define VKISO_FN
#define VKISO_PRECISE precise
// Mirrors flush_denormal (src/core/denormal.hpp): below the smallest normal
// float, a zero of the same sign. On the bits, so a device that flushes
// denormals itself gives the same answer as one that keeps them.
float flush_denormal(float x) {
    const uint bits = floatBitsToUint(x);
    return (bits & 0x7f800000u) == 0u ? uintBitsToFloat(bits & 0x80000000u) : x;
}
#endif

// --- A lattice point's value and gradient -------------------------------
// A lattice point in doubled coordinates is a sample (all even), a cell
// centre (all odd) or a face centre (two odd). Its "support" is the samples
// around it: 1, 8 or 4 of them, 2^n_odd. The paper's centre sample is the
// arithmetic mean of the corners: sum the support's values in support order
// (x fastest), each with add_to_mean, starting from the first, then take
// mean_of the sum. Gradients are averaged alike (gradient_mean), unflushed.

// How many of lattice point c's coordinates are odd: its support has
// 2^support_odd(c) samples.
VKISO_FN int support_odd(ivec3 c) { return ((c.x & 1) + (c.y & 1)) + (c.z & 1); }
// Sample s of c's support, in support order: bit b of s steps c's b-th odd
// axis, x first (so x fastest). Integer arithmetic only; a caller whose
// parities are known at compile time folds it.
VKISO_FN ivec3 support_sample(ivec3 c, int s) {
    const int ox = c.x & 1, oy = c.y & 1, oz = c.z & 1;
    return ivec3((c.x >> 1) + (s & ox), (c.y >> 1) + ((s >> ox) & oy), (c.z >> 1) + ((s >> (ox + oy)) & oz));
}
// The weight of each sample of a support with n_odd odd coordinates.
VKISO_FN float support_weight(int n_odd) { return n_odd == 0 ? 1.0f : (n_odd == 2 ? 0.25f : 0.125f); }

// A partial sum of a centre's corner values, flushed.
VKISO_FN float add_to_mean(float sum, float corner) {
    VKISO_PRECISE float s = sum + corner;
    return flush_denormal(s);
}

// The centre's value: the corners' sum times their weight, flushed.
VKISO_FN float mean_of(float sum, float weight) {
    VKISO_PRECISE float m = sum * weight;
    return flush_denormal(m);
}

// The centre's gradient: the corners' gradients summed, times their weight.
VKISO_FN vec3 gradient_mean(vec3 sum, float weight) {
    VKISO_PRECISE vec3 g = sum * weight;
    return g;
}

// The paper's index bit: a lattice point is inside when its value >= iso.
VKISO_FN bool is_inside(float value, float iso) { return value >= iso; }

// --- A sample's gradient ------------------------------------------------
// Central differences inside the grid, one-sided at its border, per unit of
// world length: on each axis (high - low) / step, where the step is two
// spacings (spacing + spacing) between two neighbours, one to the border.

VKISO_FN float derivative_step(float spacing, bool central) { return central ? spacing + spacing : spacing; }

VKISO_FN float derivative(float low, float high, float step) {
    VKISO_PRECISE float d = (high - low) / step;
    return d;
}

// --- Positions and the vertex on an edge --------------------------------

// Where lattice point c (doubled coordinates, z in the whole grid's planes)
// lies in the world: half a spacing per doubled step from the origin.
VKISO_FN vec3 point_position(vec3 origin, vec3 spacing, ivec3 c) {
    VKISO_PRECISE vec3 p = origin + spacing * (0.5f * vec3(c));
    return p;
}

// Linear interpolation along lattice edge a -> b (a the end with the smaller
// lattice id, SPEC §1): where the field f(a) + t (f(b) - f(a)) meets iso.
VKISO_FN float crossing(float iso, float fa, float fb) {
    VKISO_PRECISE float t = (iso - fa) / (fb - fa);
    return t;
}

// The point a fraction t of the way from a to b (a position or a gradient).
VKISO_FN vec3 along_edge(vec3 a, vec3 b, float t) {
    VKISO_PRECISE vec3 v = a + t * (b - a);
    return v;
}

// A vertex's normal (SPEC §1): the interpolated gradient g, normalized.
// Where that has no direction (the gradient vanishes, or its squared length
// underflows; volume checks keep it from overflowing), the lattice edge the
// vertex lies on, d = b - a in doubled steps, as a unit vector in index
// space pointing to its end of higher value (`rising`: f(b) > f(a)): the
// field rises that way whatever the spacing, and every writer, viewer and
// smoother gets a unit normal. (The edge's length is that of a small integer
// vector, exact.)
VKISO_FN vec3 vertex_normal(vec3 g, ivec3 d, bool rising) {
    VKISO_PRECISE float length = sqrt((g.x * g.x + g.y * g.y) + g.z * g.z);
    if (length > 0.0f) {
        VKISO_PRECISE vec3 n = g / length;
        return n;
    }
    const vec3 e = vec3(rising ? d : -d);
    VKISO_PRECISE float e_length = sqrt((e.x * e.x + e.y * e.y) + e.z * e.z);
    VKISO_PRECISE vec3 n = e / e_length;
    return n;
}

// mc33's interior vertex of a cell (reference/mc33.cpp): the sums of its n
// edge vertices' positions and normals, taken in cube-edge order, then the
// mean position and the summed normal made unit (+z where it sums to zero).
VKISO_FN vec3 add_vectors(vec3 a, vec3 b) {
    VKISO_PRECISE vec3 s = a + b;
    return s;
}
VKISO_FN vec3 centre_position(vec3 sum, int n) {
    VKISO_PRECISE vec3 p = sum / float(n);
    return p;
}
VKISO_FN vec3 centre_normal(vec3 sum) { return vertex_normal(sum, ivec3(0, 0, 1), true); }

#undef VKISO_FN
#undef VKISO_PRECISE

#ifdef __cplusplus
}  // namespace vkiso::lattice
#endif

#endif
