// The lattice: values, gradients and positions of lattice points, and the
// vertex on a lattice edge. Reads the same samples in the same order as
// reference/lattice.cpp; the arithmetic is lattice_math.h's, which the
// reference and the CPU path include too, so every device gives the same bits.
#ifndef VKISO_LATTICE_GLSL
#define VKISO_LATTICE_GLSL

#include "bindings.glsl"
// The method ids, and VKISO_HALF_POINTS: only a method with lattice points
// between samples (CCL's centres) compiles that path. llvmpipe runs both
// sides of a branch whatever the data, so code never taken still costs its
// full time there.
#include "vkiso/methods.glsl"
// The arithmetic, and flush_denormal.
#include "lattice_math.h"

// A sample of the slab's type from its bits (zero-extended) as the reference
// reads it (VolumeView::at): integers exactly, floats with denormals flushed.
float stored_from_bits(uint bits) {
    if (SAMPLE_TYPE == VKISO_SAMPLE_F32) return flush_denormal(uintBitsToFloat(bits));
    if (SAMPLE_TYPE == VKISO_SAMPLE_I8) return float(int(bits << 24u) >> 24);
    if (SAMPLE_TYPE == VKISO_SAMPLE_I16) return float(int(bits << 16u) >> 16);
    return float(bits);  // u8, u16
}
// The sample as the lattice reads it: as stored, or in a label map's shaders
// (VKISO_LABELS) the label's indicator, as reference/labels.cpp makes it.
float sample_from_bits(uint bits) {
#ifdef VKISO_LABELS
    return stored_from_bits(bits) == pc.label ? 1.0 : 0.0;
#else
    return stored_from_bits(bits);
#endif
}

// The bits of sample j of a 32-bit word of samples, the first in the low bits.
// (Plain shifts rather than bitfieldExtract, which llvmpipe does lane by
// lane when the offset varies.)
uint word_sample_bits(uint word, uint j) {
    if (kSamplesPerWord == 1u) return word;
    const uint bits = 32u / kSamplesPerWord;
    return (word >> (j * bits)) & ((1u << bits) - 1u);
}

// The bits of sample `index` of the slab's sample planes.
uint sample_bits(uint index) {
    index += pc.sample_offset;
    if (SAMPLE_TEXELS != 0) return texelFetch(sample_texels, int(index)).x;
    return word_sample_bits(sample_words[index / kSamplesPerWord], index % kSamplesPerWord);
}
// Sample `index` as float.
float sample_value(uint index) { return sample_from_bits(sample_bits(index)); }

uint sample_index(int i, int j, int k) { return uint(i) + pc.nx * (uint(j) + pc.ny * (uint(k) - pc.sample_begin)); }
float sample_at(int i, int j, int k) { return sample_value(sample_index(i, j, k)); }

// Mirrors Lattice::exists. (Written out per axis here: llvmpipe spills
// vectors indexed at run time to memory, which costs more than the maths.)
bool lattice_exists(ivec3 c) {
    const ivec3 top = 2 * (ivec3(pc.nx, pc.ny, pc.nz) - 1);
    if (any(lessThan(c, ivec3(0))) || any(greaterThan(c, top))) return false;
    if (VKISO_HALF_POINTS == 0) return true;  // the other methods' tables name samples only
    const ivec3 odd = c & 1;
    const int n_odd = odd.x + odd.y + odd.z;
    if (n_odd == 0 || n_odd == 3) return true;
    if (n_odd == 2) {
        if (odd.x == 0) return c.x == 0 || c.x == top.x;
        if (odd.y == 0) return c.y == 0 || c.y == top.y;
        return c.z == 0 || c.z == top.z;
    }
    return false;
}

// Mirrors Lattice::value: the paper's centre sample is the mean of the
// corners (lattice_math.h).
float lattice_value(ivec3 c) {
    if (VKISO_HALF_POINTS == 0 || ((c.x | c.y | c.z) & 1) == 0) return sample_at(c.x >> 1, c.y >> 1, c.z >> 1);
    const int n_odd = support_odd(c);
    ivec3 q = support_sample(c, 0);
    float sum = sample_at(q.x, q.y, q.z);
    for (int s = 1; s < (1 << n_odd); ++s) {
        q = support_sample(c, s);
        sum = add_to_mean(sum, sample_at(q.x, q.y, q.z));
    }
    return mean_of(sum, support_weight(n_odd));
}

// Mirrors Lattice::sample_gradient: central differences inside, one-sided at
// the border, per unit of world length.
float axis_derivative(ivec3 lo, ivec3 hi, int steps, float spacing) {
    return derivative(sample_at(lo.x, lo.y, lo.z), sample_at(hi.x, hi.y, hi.z), derivative_step(spacing, steps == 2));
}
vec3 sample_gradient(ivec3 p) {
    const ivec3 lo = max(p - 1, ivec3(0));
    const ivec3 hi = min(p + 1, ivec3(pc.nx, pc.ny, pc.nz) - 1);
    return vec3(axis_derivative(ivec3(lo.x, p.y, p.z), ivec3(hi.x, p.y, p.z), hi.x - lo.x, pc.spacing.x),
                axis_derivative(ivec3(p.x, lo.y, p.z), ivec3(p.x, hi.y, p.z), hi.y - lo.y, pc.spacing.y),
                axis_derivative(ivec3(p.x, p.y, lo.z), ivec3(p.x, p.y, hi.z), hi.z - lo.z, pc.spacing.z));
}

// Mirrors Lattice::gradient.
vec3 lattice_gradient(ivec3 c) {
    if (VKISO_HALF_POINTS == 0 || ((c.x | c.y | c.z) & 1) == 0) return sample_gradient(c >> 1);
    const int n_odd = support_odd(c);
    precise vec3 sum = sample_gradient(support_sample(c, 0));
    for (int s = 1; s < (1 << n_odd); ++s) sum = sum + sample_gradient(support_sample(c, s));
    return gradient_mean(sum, support_weight(n_odd));
}

// Mirrors Lattice::position.
vec3 lattice_position(ivec3 c) {
    c.z += 2 * int(pc.first_plane);  // in the whole grid's coordinates (VolumeView::first_plane)
    return point_position(pc.origin.xyz, pc.spacing.xyz, c);
}

// The paper's index bit of a value, and of lattice point c.
bool value_inside(float value) { return is_inside(value, pc.iso); }
bool lattice_inside(ivec3 c) { return value_inside(lattice_value(c)); }

// The sample at grid point p + d, clamped into the slab's sample planes: for
// the near points' generated reads (k<M>NearInside), whose values count only
// where the lattice point exists, and so the sample too.
float near_sample(ivec3 p, ivec3 d) {
    const ivec3 q = p + d;
    return sample_at(clamp(q.x, 0, int(pc.nx) - 1), clamp(q.y, 0, int(pc.ny) - 1),
                     clamp(q.z, int(pc.sample_begin), int(pc.sample_end) - 1));
}

// Mirrors Lattice::interpolate: the vertex on lattice edge a -> b, a having
// the smaller lattice id, given a's value, position and gradient.
void interpolate_from(float fa, vec3 pa, vec3 ga, ivec3 a, ivec3 b, out vec3 position, out vec3 normal) {
    const float fb = lattice_value(b);
    const float t = crossing(pc.iso, fa, fb);
    position = along_edge(pa, lattice_position(b), t);
    normal = vertex_normal(along_edge(ga, lattice_gradient(b), t), b - a, fb > fa);
}
// The same, reading a's.
void interpolate(ivec3 a, ivec3 b, out vec3 position, out vec3 normal) {
    interpolate_from(lattice_value(a), lattice_position(a), lattice_gradient(a), a, b, position, normal);
}

#endif
