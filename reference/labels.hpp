// The reference of label maps (issue 28): discrete Marching Cubes, one label
// at a time, the plain way. For label L it walks the grid as Marching Cubes
// does (walk.hpp), on L's indicator (1 where a sample holds L, else 0) at
// iso 0.5: PASS 1 emits the vertices, at edge midpoints, with the indicator's
// gradient as normal, exactly as reference::extract does on that indicator;
// PASS 2 takes each cell's triangles from src/tables/label_cells.hpp, which
// reads the cell's label values, not only the indicator.
#pragma once

#include <vkiso/vkiso.hpp>

#include <span>
#include <vector>

namespace vkiso::reference {

// One mesh per label of `labels` (label values as the samples read as
// float), in that order. The caller has validated the view as a label map.
std::vector<Mesh> extract_labels(const VolumeView& volume, std::span<const float> labels, bool shared_faces);

}  // namespace vkiso::reference
