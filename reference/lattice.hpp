// The lattice the four methods cut: grid samples, and for CCL the cell
// centres and the centres of the grid's outer faces (SPEC §1, §2).
//
// Lattice points are addressed by doubled coordinates (X, Y, Z): a sample
// (i, j, k) is (2i, 2j, 2k); a coordinate is odd where the point sits halfway
// between samples. A point's value, gradient and position are the means of
// those of the samples around it ("its support"), summed in a fixed order
// (x fastest), so the shaders can repeat the same float operations exactly.
//
// The arithmetic itself (means, differences, positions, interpolation, the
// normal) is written once in shaders/lattice_math.h, which the fast CPU path
// and the shaders include too; this file says which samples each step reads.
#pragma once

#include <core/denormal.hpp>
#include <core/samples.hpp>
#include <lattice_math.h>
#include <vkiso/vkiso.hpp>

#include <glm/vec3.hpp>

#include <cstdint>

namespace vkiso::reference {

struct Point {
    int x, y, z;  // doubled coordinates
};

class Lattice {
public:
    // Samples are read as core/samples.hpp says (their value as float,
    // flushed), the iso-value flushed too (core/denormal.hpp). The view is
    // kept by value: the samples must outlive the lattice.
    Lattice(const VolumeView& volume, float iso) : v_(volume), iso_(flush_denormal(iso)) {}

    const VolumeView& volume() const { return v_; }
    float iso() const { return iso_; }  // as read: flushed

    // Grid samples always; cell centres and face centres only where CCL
    // defines them: every cell's centre, and face centres on the outer faces.
    bool exists(Point p) const;

    float value(Point p) const;
    glm::vec3 gradient(Point p) const;
    glm::vec3 position(Point p) const;
    // The paper's index bit: inside when value >= iso.
    bool inside(Point p) const { return lattice::is_inside(value(p), iso_); }

    // The vertex where the surface crosses lattice edge a -> b, a being the
    // endpoint with the smaller lattice id (SPEC §1).
    void interpolate(Point a, Point b, glm::vec3& position, glm::vec3& normal) const;

private:
    float sample(int i, int j, int k) const {
        return read_sample(v_, v_.index(std::size_t(i), std::size_t(j), std::size_t(k)));
    }
    glm::vec3 sample_gradient(int i, int j, int k) const;

    VolumeView v_;
    float iso_;
};

}  // namespace vkiso::reference
