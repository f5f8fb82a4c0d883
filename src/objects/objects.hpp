// The paper's mathematical objects as fields (SPEC §4). Values are negative
// inside the object, 0 on its surface and positive outside.
#pragma once

#include <vkiso/vkiso.hpp>

#include <glm/vec3.hpp>

#include <array>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace vkiso::objects {

// An object and its complete parameters (defaults filled in).
struct Object {
    std::string id;                        // sphere, noisedsph, cube, csph, torus, sombrero
    std::map<std::string, double> params;  // e.g. {"r": 25}

    double param(const std::string& key) const { return params.at(key); }
    // The field at p, given relative to the object's centre in world units.
    // For noisedsph this is the noiseless sphere; the noise is added per
    // sample by sample_object().
    double field(const glm::dvec3& p) const;
};

// The object ids, in the paper's order.
const std::vector<std::string>& object_ids();

// Parses "NAME[:key=value,...]" (e.g. "torus:c=20,a=8"). Throws vkiso::Error
// naming the unknown object, the unknown key or the bad value.
Object parse_object(std::string_view spec);

// Samples the object on an nx x ny x nz grid with unit spacing, the object's
// centre at index ((nx-1)/2, (ny-1)/2, (nz-1)/2) (SPEC §4). Noise is a pure
// function of (seed, sample index), so the volume is the same on every run.
Volume sample_object(const Object& object, std::array<std::size_t, 3> dims);

// Parses "N" or "NX,NY,NZ"; throws vkiso::Error on anything else.
std::array<std::size_t, 3> parse_grid(std::string_view text);

}  // namespace vkiso::objects
