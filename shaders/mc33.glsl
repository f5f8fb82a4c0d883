// Marching Cubes 33: Marching Cubes' scheme (the same generated names as
// mc.glsl), each cell whose case mc33 may cut otherwise decided from its
// corner values and cut from mc33's table (src/tables/mc33_cuts.hpp, after
// the case tables: vkiso/mc33_cuts.glsl). Mirrors src/cpu/mc33.hpp and
// src/tables/mc33_cells.hpp's decide and axis_code: the same float
// operations in the same order, each rounded once (precise) and flushed.
// The cell's interior vertex is its point's slot 3 (mc33_centre).
#define VKISO_MC33 1
#include "vkiso/mc33_cuts.glsl"

const uint kMc33CentreSlot = 3u;

int mc33_word(int i) { return table_word(kMc33CutsFirst + i); }
float mc33_mul(float a, float b) { precise float r = a * b; return flush_denormal(r); }
float mc33_add(float a, float b) { precise float r = a + b; return flush_denormal(r); }
float mc33_sub(float a, float b) { precise float r = a - b; return flush_denormal(r); }

// Mirrors mc33::axis_code. (The corners come from a constant, and the
// nearest cut is carried as its values, not an index: every index into a
// local array is then a constant once the loops unroll, and llvmpipe keeps
// the arrays in registers.)
int mc33_axis_code(uint inside, uint joined, float w[8], const int axis) {
    const int bit = 1 << axis;
    float a[4], e[4];
    for (int i = 0; i < 4; ++i) {
        a[i] = w[kMc33FaceCorner[4 * (2 * axis) + i]];
        e[i] = mc33_sub(w[kMc33FaceCorner[4 * (2 * axis) + i] | bit], a[i]);
    }
    const float alpha = mc33_sub(mc33_mul(e[0], e[2]), mc33_mul(e[1], e[3]));
    const float beta = mc33_sub(mc33_add(mc33_mul(a[0], e[2]), mc33_mul(a[2], e[0])), mc33_add(mc33_mul(a[1], e[3]), mc33_mul(a[3], e[1])));
    const float gamma = mc33_sub(mc33_mul(a[0], a[2]), mc33_mul(a[1], a[3]));
    if (alpha == 0.0) return 0;
    const bool up = alpha > 0.0;
    const float two_alpha = mc33_add(alpha, alpha), nb = -beta;
    if (!(up ? (nb > 0.0 && nb < two_alpha) : (nb < 0.0 && nb > two_alpha))) return 0;
    int s = 0;
    for (int i = 0; i < 4; ++i) {
        const float num = mc33_sub(mc33_mul(two_alpha, a[i]), mc33_mul(beta, e[i]));
        if (up ? num >= 0.0 : num <= 0.0) s |= 1 << i;
    }
    if (!(s == 5 || s == 10)) return 0;
    const bool pair02 = s == 5;
    const float disc = mc33_sub(mc33_mul(mc33_add(two_alpha, two_alpha), gamma), mc33_mul(beta, beta));
    const bool q_nonneg = up ? disc >= 0.0 : disc <= 0.0;
    const bool q_nonpos = up ? disc <= 0.0 : disc >= 0.0;
    const bool joined_at = pair02 ? q_nonneg : q_nonpos;
    bool ends[2];
    for (int end = 0; end < 2; ++end) {
        const bool upper = end == 1;
        bool found = false, near_inside = false;  // the nearest cut's slice corner: inside
        float a_near = 0.0, e_near = 0.0;
        for (int i = 0; i < 4; ++i) {
            const int corner = kMc33FaceCorner[4 * (2 * axis) + i] | (upper ? bit : 0);
            const bool slice_inside = ((s >> i) & 1) != 0;
            if ((((inside >> uint(corner)) & 1u) != 0u) == slice_inside) continue;
            bool take = !found;
            if (found) {
                const float x = mc33_sub(mc33_mul(a_near, e[i]), mc33_mul(a[i], e_near));
                const bool i_greater = ((e[i] > 0.0) == (e_near > 0.0)) ? x > 0.0 : x < 0.0;
                take = i_greater != upper;
            }
            if (take) {
                found = true;
                near_inside = slice_inside;
                a_near = a[i];
                e_near = e[i];
            }
        }
        ends[end] = !found ? ((joined >> uint(2 * axis + end)) & 1u) != 0u : !near_inside;
    }
    if (ends[0] == joined_at || ends[1] == joined_at) return 0;
    return 1 + (pair02 ? 0 : 2) + (joined_at ? 1 : 0);
}

// The table's cell for grid point p's cell of case c, or -1 where mc33 cuts
// it as mc does. Mirrors mc33_cut::cell_of.
int mc33_cell(ivec3 p, int c) {
    const int head = mc33_word(c);
    if (head < 0) return -1;
    float w[8];
    uint inside = 0u;
    for (int n = 0; n < 8; ++n) {
        const float v = lattice_value(2 * (p + ivec3(n & 1, (n >> 1) & 1, (n >> 2) & 1)));
        w[n] = mc33_sub(v, pc.iso);
        if (v >= pc.iso) inside |= 1u << uint(n);  // (is_inside)
    }
    const uint ambiguous = uint(head) >> 24;
    uint joined = 0u;
    int joins = 0, n = 0;
    for (int f = 0; f < 6; ++f) {
        const int q0 = kMc33FaceCorner[4 * f], q1 = kMc33FaceCorner[4 * f + 1], q2 = kMc33FaceCorner[4 * f + 2], q3 = kMc33FaceCorner[4 * f + 3];
        const bool first = ((inside >> uint(q0)) & 1u) != 0u;
        const float in_product = mc33_mul(first ? w[q0] : w[q1], first ? w[q2] : w[q3]);
        const float out_product = mc33_mul(first ? w[q1] : w[q0], first ? w[q3] : w[q2]);
        const bool is_ambiguous = ((ambiguous >> uint(f)) & 1u) != 0u;
        if (is_ambiguous && in_product >= out_product) {
            joined |= 1u << uint(f);
            joins |= 1 << n;
        }
        n += is_ambiguous ? 1 : 0;
    }
    const int key = kMc33Keys + kMc33KeyWords * ((head & 0xffffff) + joins);
    const int first = mc33_word(key);
    int code = 0;  // (0 where the codes name one cell whatever the interior; a loop, not an if, for llvmpipe)
    for (bool go = (first & kMc33CodesMatter) != 0; go; go = false)
        code = mc33_axis_code(inside, joined, w, 0) + 5 * mc33_axis_code(inside, joined, w, 1) + 25 * mc33_axis_code(inside, joined, w, 2);
    const int local = (mc33_word(key + 1 + code / 4) >> (8 * (code % 4))) & 255;
    return (first & (kMc33CodesMatter - 1)) + local;
}

// Whether mc33 may cut a cell of case c otherwise than mc (mc33::may_differ).
bool mc33_may_differ(int c) { return ((kMc33MayDiffer[c >> 5] >> uint(c & 31)) & 1u) != 0u; }

int mc33_cell_word(int cell, int w) { return mc33_word(kMc33CellsFirst + kMc33CellWords * cell + w); }
int mc33_triangle_count(int cell) { return mc33_cell_word(cell, 0) & 255; }
bool mc33_has_centre(int cell) { return ((mc33_cell_word(cell, 0) >> 8) & 1) != 0; }
int mc33_triangle_refs(int cell, int i) { return mc33_cell_word(cell, 1 + i); }

// The interior vertex of grid point p's cell: its cut edges' vertices, each
// as its owner computes it, summed in cube-edge order. Mirrors
// mc33_cut::centre (lattice_math.h's centre_position and centre_normal).
void mc33_centre(ivec3 p, out vec3 position, out vec3 normal) {
    precise vec3 p_sum = vec3(0.0), n_sum = vec3(0.0);
    int n = 0;
    for (int e = 0; e < 12; ++e) {
        const int ref = mc33_word(kMc33EdgeRefs + e);
        const ivec3 owner = p + ivec3(ref & 3, (ref >> 2) & 3, (ref >> 4) & 3) - 1;  // (ref_owner, ref_slot)
        const int s = ref >> 6;
        const ivec3 a = 2 * owner + SLOT_A(s), b = 2 * owner + SLOT_B(s);
        if (lattice_inside(a) == lattice_inside(b)) continue;
        vec3 pe, ne;
        interpolate(a, b, pe, ne);
        p_sum = add_vectors(p_sum, pe);
        n_sum = add_vectors(n_sum, ne);
        ++n;
    }
    position = centre_position(p_sum, n);
    normal = centre_normal(n_sum);
}
