// The fast CPU path of label maps (issue 28): every selected label in one
// pass over the grid, on all cores, each label's mesh byte for byte
// reference::extract_labels's.
//
//   PASS 0 (ranks):  each sample's value as its rank among the volume's
//                    distinct values (the order of the values, so the cell
//                    rule's "smaller label" is the same), in parallel over planes.
//   PASS 1 (slabs):  z-slabs of cell planes, in parallel; each walks its
//                    planes in order, and per plane emits the vertices of its
//                    points (a cut lattice edge is a vertex of each of its two
//                    ends' labels, where selected), then each cell's
//                    triangles for every selected label on its corners
//                    (src/tables/label_cells.hpp). A triangle that names a
//                    vertex of the next slab's first plane keeps its index
//                    there, marked, as that slab numbers it.
//   PASS 2 (merge):  per label, in parallel: the slabs' vertices and
//                    triangles in slab order, indices offset by the slabs
//                    before: the reference's order, whatever the slabs.
#pragma once

#include <vkiso/vkiso.hpp>

#include <cstdint>
#include <span>
#include <vector>

namespace vkiso::cpu {

// What the pass counted, for ExtractInfo::counts and the tests.
struct LabelCounts {
    std::uint64_t cells_two_values = 0;    // cells whose corners hold exactly two values
    std::uint64_t cells_three_values = 0;  // three or more: where the labels' surfaces need not coincide
    std::uint64_t label_cells_loops = 0;   // (cell, label) pairs cut by loop_fans (both joined and apart faces)
    std::uint64_t label_cells_lower_face = 0;  // of those, cut with an inner edge along a lower face (may be non-manifold)
};

// One mesh per label of `labels` (ascending, each present; values as the
// samples read as float), in that order. `values`: every distinct value of
// the volume, ascending. The caller has validated the view as a label map.
std::vector<Mesh> extract_labels(const VolumeView& volume, std::span<const float> values, std::span<const float> labels,
                                 bool shared_faces, unsigned threads = 0, LabelCounts* counts = nullptr);

}  // namespace vkiso::cpu
