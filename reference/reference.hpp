// The CPU reference: the plain, obviously correct extractor that defines
// vkiso's output. The GPU path reproduces it byte for byte on lavapipe.
#pragma once

#include <vkiso/vkiso.hpp>

#include <vector>

namespace vkiso::reference {

// Extracts the iso-surface `value >= iso` of `volume` with `method`. Validates
// the volume first (throws vkiso::Error on a bad one).
Mesh extract(const VolumeView& volume, float iso, Method method);

// Wall time of the reference's two passes (for vkiso bench).
struct PassSeconds {
    double vertices = 0;   // PASS 1
    double triangles = 0;  // PASS 2
};
// With `planes`, also where each z-plane's share of the mesh starts (nz + 1
// entries).
Mesh extract(const VolumeView& volume, float iso, Method method, PassSeconds* seconds,
             std::vector<PlaneOffset>* planes = nullptr);

}  // namespace vkiso::reference

namespace vkiso::reference {

// The volume of { value < iso } (the paper objects' inside) as the paper
// measures it for the tetrahedral methods (§3.3): whole inside tetrahedra
// plus the inside part of each cut one, cut where the mesh's vertices are.
// Equals the volume the method's mesh bounds, closed against the grid box.
// Throws vkiso::Error for a method that cuts cubes (mc: no tetrahedra), a bad
// volume or iso.
double tetrahedral_volume(const VolumeView& volume, float iso, Method method);

}  // namespace vkiso::reference
