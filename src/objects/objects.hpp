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
// Planes [k_begin, k_end) of sample_object(object, dims), the same samples
// (noise included), as a volume of k_end - k_begin planes (for slabs:
// VolumeView::first_plane = k_begin places it in the grid).
Volume sample_object_planes(const Object& object, std::array<std::size_t, 3> dims, std::size_t k_begin, std::size_t k_end);

// Parses "N" or "NX,NY,NZ"; throws vkiso::Error on anything else.
std::array<std::size_t, 3> parse_grid(std::string_view text);

}  // namespace vkiso::objects

namespace vkiso::objects {

// The world position of the object's centre on a grid of `dims` with unit
// spacing and origin 0 (as sample_object puts it): ((n-1)/2 per axis).
glm::dvec3 grid_centre(std::array<std::size_t, 3> dims);

// objDist (the paper's §4.2): the exact Euclidean distance from p, given
// relative to the object's centre, to the object's surface, >= 0.
//   sphere, noisedsph (its noiseless sphere), cube, torus: closed forms.
//   csph: the nearer of the box faces outside the sphere and the sphere
//         inside the box (not |field|, which is not the distance near the
//         rims where the two meet); needs a sphere that misses the box edges.
//   sombrero: numerical closest point on the height field y = h(x, z), the
//         whole surface (not clipped to a grid), accurate to
//         kSombreroDistanceAccuracy (objects_reference_test checks it against
//         a brute-force search).
// Throws vkiso::Error where no exact distance is defined here (a torus with
// a >= c, which intersects itself; a csph whose sphere reaches the box edges).
double surface_distance(const Object& object, const glm::dvec3& p);

// The absolute accuracy of surface_distance for the sombrero, in world units.
inline constexpr double kSombreroDistanceAccuracy = 1e-9;

// The object's reference area and volume (SPEC §4), the volume being that of
// the inside (field < 0).
struct ReferenceValues {
    double area = 0.0, volume = 0.0;
    double tolerance = 0.0;  // relative accuracy: 0 for a closed form, the quadrature's bound otherwise
    std::string how;         // "closed form" or how the quadrature was done
};

// Closed forms for sphere, noisedsph (its noiseless sphere), cube, torus and
// csph (the cube keeps the sphere's outside; the sphere reaching past each
// face removes six caps), which need the object to lie inside the grid; for
// the sombrero, which leaves the grid, composite Gauss-Legendre quadrature of
// the part inside the grid box, its tolerance estimated by halving the panels.
// Throws vkiso::Error for an object that does not fit the grid or has no
// closed form here.
ReferenceValues reference_values(const Object& object, std::array<std::size_t, 3> dims);

}  // namespace vkiso::objects
