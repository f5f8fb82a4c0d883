// Values, gradients and positions of lattice points, and the vertex on a
// lattice edge: the same samples as reference/lattice.cpp in the same order,
// inline so the fast path pays no call per sample. The arithmetic is
// shaders/lattice_math.h's, shared with the reference and the shaders.
#pragma once

#include <core/denormal.hpp>
#include <core/samples.hpp>
#include <lattice_math.h>
#include <vkiso/vkiso.hpp>

#include <glm/vec3.hpp>
#include <glm/ext/vector_int3.hpp>

#include <cmath>
#include <cstddef>
#include <cstdint>

namespace vkiso::cpu {

class Lattice {
public:
    Lattice(const VolumeView& v, float iso) : Lattice(v, iso, {0, 0, int(v.first_plane)}) {}
    // For a box of a larger grid (extract_piece): `first` is the grid index
    // of the view's sample (0, 0, 0), so positions are the grid's.
    Lattice(const VolumeView& v, float iso, glm::ivec3 first)
        : s_(v.data),
          type_(v.type),
          n_{int(v.nx), int(v.ny), int(v.nz)},
          row_(std::size_t(v.nx)),
          plane_(std::size_t(v.nx) * v.ny),
          spacing_(v.spacing),
          origin_(v.origin),
          twice_(v.spacing + v.spacing),
          first_(first + first),
          iso_(flush_denormal(iso)) {}

    float iso() const { return iso_; }
    int n(int a) const { return n_[a]; }
    SampleType type() const { return type_; }
    const void* data() const { return s_; }

    std::size_t offset(int i, int j, int k) const { return std::size_t(i) + row_ * std::size_t(j) + plane_ * std::size_t(k); }
    // Sample p (an offset) as the reference reads it (core/samples.hpp).
    // Floats are read in place with one predictable test, as before typed
    // samples; the other types take the out-of-line way.
    float load(std::size_t p) const {
        if (type_ == SampleType::f32) [[likely]]
            return read_sample(static_cast<const float*>(s_)[p]);
        if (type_ == SampleType::u8) return float(static_cast<const std::uint8_t*>(s_)[p]);  // a scan's usual type: no call
        return load_typed(p);
    }
    float sample(int i, int j, int k) const { return load(offset(i, j, k)); }

    // Mirrors Lattice::value (doubled coordinates).
    float value(int x, int y, int z) const {
        if (!((x | y | z) & 1)) return sample(x >> 1, y >> 1, z >> 1);
        float sum = 0.0f;
        bool first = true;
        const float weight = for_each_support(x, y, z, [&](int i, int j, int k) {
            sum = first ? sample(i, j, k) : lattice::add_to_mean(sum, sample(i, j, k));
            first = false;
        });
        return lattice::mean_of(sum, weight);
    }

    // Mirrors Lattice::sample_gradient, written out per axis: central
    // differences inside, one-sided at the border; the doubled step is
    // spacing + spacing, as there.
    glm::vec3 sample_gradient(int i, int j, int k) const {
        const std::size_t p = std::size_t(i) + row_ * std::size_t(j) + plane_ * std::size_t(k);
        const std::size_t lx = i > 0 ? 1 : 0, hx = i < n_[0] - 1 ? 1 : 0;
        const std::size_t ly = j > 0 ? row_ : 0, hy = j < n_[1] - 1 ? row_ : 0;
        const std::size_t lz = k > 0 ? plane_ : 0, hz = k < n_[2] - 1 ? plane_ : 0;
        glm::vec3 g;
        g.x = lattice::derivative(load(p - lx), load(p + hx), lx && hx ? twice_[0] : spacing_[0]);
        g.y = lattice::derivative(load(p - ly), load(p + hy), ly && hy ? twice_[1] : spacing_[1]);
        g.z = lattice::derivative(load(p - lz), load(p + hz), lz && hz ? twice_[2] : spacing_[2]);
        return g;
    }

    // Mirrors Lattice::gradient.
    glm::vec3 gradient(int x, int y, int z) const {
        return gradient_with(x, y, z, [this](int i, int j, int k) { return sample_gradient(i, j, k); });
    }

    // The same, with each sample's gradient from sample_g(i, j, k), which
    // must give sample_gradient(i, j, k) (a cache may).
    template <class SampleGradient>
    glm::vec3 gradient_with(int x, int y, int z, SampleGradient sample_g) const {
        if (!((x | y | z) & 1)) return sample_g(x >> 1, y >> 1, z >> 1);
        glm::vec3 sum(0.0f);
        bool first = true;
        const float weight = for_each_support(x, y, z, [&](int i, int j, int k) {
            sum = first ? glm::vec3(sample_g(i, j, k)) : sum + sample_g(i, j, k);
            first = false;
        });
        return lattice::gradient_mean(sum, weight);
    }

    // Mirrors Lattice::position.
    glm::vec3 position(int x, int y, int z) const {
        return lattice::point_position(origin_, spacing_, {x + first_.x, y + first_.y, z + first_.z});
    }

    // Mirrors Lattice::interpolate: the vertex on lattice edge a -> b.
    void interpolate(int ax, int ay, int az, int bx, int by, int bz, glm::vec3& position_out,
                     glm::vec3& normal_out) const {
        interpolate_with(ax, ay, az, bx, by, bz, position_out, normal_out, [this](int x, int y, int z, float& f, glm::vec3& g) {
            f = value(x, y, z);
            g = gradient(x, y, z);
        });
    }

    // The same, with each end's value and gradient from end(x, y, z, f, g),
    // which must give value(x, y, z) and gradient(x, y, z) (a cache may).
    template <class End>
    void interpolate_with(int ax, int ay, int az, int bx, int by, int bz, glm::vec3& position_out, glm::vec3& normal_out,
                          End end) const {
        float fa, fb;
        glm::vec3 ga, gb;
        end(ax, ay, az, fa, ga);
        end(bx, by, bz, fb, gb);
        interpolate_between(ax, ay, az, bx, by, bz, fa, ga, fb, gb, position_out, normal_out);
    }

    // The same, from both ends' values and gradients.
    [[gnu::always_inline]] void interpolate_between(int ax, int ay, int az, int bx, int by, int bz, float fa, const glm::vec3& ga, float fb,
                             const glm::vec3& gb, glm::vec3& position_out, glm::vec3& normal_out) const {
        const float t = lattice::crossing(iso_, fa, fb);
        position_out = lattice::along_edge(position(ax, ay, az), position(bx, by, bz), t);
        normal_out = lattice::vertex_normal(lattice::along_edge(ga, gb, t), {bx - ax, by - ay, bz - az}, fb > fa);
    }

private:
    [[gnu::noinline]] float load_typed(std::size_t p) const {
        return visit_sample_type(type_, [&](auto tag) { return read_sample(static_cast<const decltype(tag)*>(s_)[p]); });
    }

    // The reference's for_each_support: lattice::support_sample in support
    // order, inlined, so that a caller whose parities are known folds it.
    template <class Visit>
    static float for_each_support(int x, int y, int z, Visit visit) {
        const glm::ivec3 c(x, y, z);
        const int n_odd = lattice::support_odd(c);
        for (int s = 0; s < (1 << n_odd); ++s) {
            const glm::ivec3 q = lattice::support_sample(c, s);
            visit(q.x, q.y, q.z);
        }
        return lattice::support_weight(n_odd);
    }

    const void* s_;  // nx * ny * nz samples of type_
    SampleType type_;
    int n_[3];
    std::size_t row_, plane_;
    glm::vec3 spacing_, origin_, twice_;  // twice_: spacing + spacing
    glm::ivec3 first_;                    // the doubled grid coordinates of sample (0, 0, 0)
    float iso_;
};

}  // namespace vkiso::cpu
