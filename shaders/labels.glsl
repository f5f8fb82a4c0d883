// Label maps: the cut of a cell a label takes, found as
// src/tables/label_cells.hpp's decide() finds it (reference/labels.cpp,
// src/cpu/labels.cpp), and its triangles from the label table that
// src/gpu/label_cuts.cpp makes of label_cells (after the case tables).
// Compiled into classify_labels and generate_labels only (VKISO_LABELS),
// on Marching Cubes' scheme: the samples are the label's indicator there
// (lattice.glsl), so the vertices, their numbering and the normals are MC's
// on the indicator, as in the reference; only the triangles of a cell are
// the label's cut.
#ifndef VKISO_LABELS_GLSL
#define VKISO_LABELS_GLSL

#include "lattice.glsl"
#include "vkiso/tables.glsl"
#include "vkiso/mc33_cuts.glsl"

int label_word(int i) { return table_word(kLabelCutsFirst + i); }

// The label cut of grid point p's cell (the cell exists), whose corners'
// indicator bits are `inside` (bit c: corner c at p + (c & 1, c >> 1 & 1,
// c >> 2 & 1) holds the label): an entry of the label table.
// Whether label_cut reads the cell's values: not where the label's faces
// are off or the cell is all the label or none of it (the indicator's MC
// case, label_cut_of_case).
bool label_cut_needs_values(uint inside) { return pc.label_faces != 0u && inside != 0u && inside != 255u; }
int label_cut_of_case(uint inside) { return label_word(int(inside)) & 0xffffff; }

int label_cut(ivec3 p, uint inside) {
    const int head = label_word(int(inside));
    const int first = head & 0xffffff;
    if (!label_cut_needs_values(inside)) return first;
    // The stored values, compared as label_cells compares them.
    float v[8];
    for (int c = 0; c < 8; ++c) {
        const ivec3 q = p + ivec3(c & 1, (c >> 1) & 1, (c >> 2) & 1);
        v[c] = stored_from_bits(sample_bits(sample_index(q.x, q.y, q.z)));
    }
    const uint ambiguous = uint(head) >> 24;
    if (ambiguous == 0u) {
        // Two values in the cell, the label the smaller: the other's case, turned.
        bool two = true;
        float other = 0.0;
        bool have_other = false;
        for (int c = 0; c < 8; ++c) {
            if (((inside >> c) & 1u) != 0u) continue;
            if (!have_other) {
                other = v[c];
                have_other = true;
            } else if (v[c] != other) {
                two = false;
            }
        }
        return first + (two && pc.label < other ? 1 : 0);
    }
    // Each ambiguous face joins the label's corners unless the other
    // diagonal holds one value, larger than the label.
    int joins = 0, n = 0;
    for (int f = 0; f < 6; ++f) {
        if (((ambiguous >> f) & 1u) == 0u) continue;
        const int q0 = label_word(VKISO_LABEL_FACE_CORNERS + 4 * f), q1 = label_word(VKISO_LABEL_FACE_CORNERS + 4 * f + 1),
                  q2 = label_word(VKISO_LABEL_FACE_CORNERS + 4 * f + 2), q3 = label_word(VKISO_LABEL_FACE_CORNERS + 4 * f + 3);
        const bool b0 = ((inside >> q0) & 1u) != 0u;
        const float y1 = b0 ? v[q1] : v[q0], y2 = b0 ? v[q3] : v[q2];
        if (y1 != y2 || pc.label < y1) joins |= 1 << n;
        ++n;
    }
    return first + joins;
}

int label_entry_word(int entry, int w) { return label_word(VKISO_LABEL_ENTRIES + VKISO_LABEL_ENTRY_WORDS * entry + w); }
// The triangles of entry `entry`, and word i of its references (four a word).
int label_triangle_count(int entry) { return label_entry_word(entry, 0); }
int label_triangle_refs(int entry, int i) { return label_entry_word(entry, 1 + i); }

#endif
