#include "lattice.hpp"

#include <lattice_math.h>

namespace vkiso::reference {

namespace {

// The samples around lattice point p: one for a sample, 4 for a face centre, 8
// for a cell centre (lattice::support_sample says which, in support order).
// Visits them x fastest and returns 1 / their count.
template <class Visit>
float for_each_support(Point p, Visit visit) {
    const glm::ivec3 c(p.x, p.y, p.z);  // c >= 0 here
    const int n_odd = lattice::support_odd(c);
    for (int s = 0; s < (1 << n_odd); ++s) {
        const glm::ivec3 q = lattice::support_sample(c, s);
        visit(q.x, q.y, q.z);
    }
    return lattice::support_weight(n_odd);
}

}  // namespace

bool Lattice::exists(Point p) const {
    const int c[3] = {p.x, p.y, p.z};
    const int top[3] = {int(2 * (v_.nx - 1)), int(2 * (v_.ny - 1)), int(2 * (v_.nz - 1))};
    int n_odd = 0, even_axis = 0;
    for (int a = 0; a < 3; ++a) {
        if (c[a] < 0 || c[a] > top[a]) return false;
        if (c[a] & 1) ++n_odd;
        else even_axis = a;
    }
    if (n_odd == 0 || n_odd == 3) return true;                           // sample, cell centre
    if (n_odd == 2) return c[even_axis] == 0 || c[even_axis] == top[even_axis];  // outer face centre
    return false;                                                        // edge midpoints are no lattice points
}

// The sums below start from their first term, not from 0 (lattice_math.h
// says why); the partial sums and the mean are flushed there, so a centre is
// inside or outside whatever the device's denormal mode.
float Lattice::value(Point p) const {
    if (!(p.x & 1) && !(p.y & 1) && !(p.z & 1)) return sample(p.x >> 1, p.y >> 1, p.z >> 1);
    // The paper's centre sample: the arithmetic mean of the corners.
    float sum = 0.0f;
    bool first = true;
    const float weight = for_each_support(p, [&](int i, int j, int k) {
        sum = first ? sample(i, j, k) : lattice::add_to_mean(sum, sample(i, j, k));
        first = false;
    });
    return lattice::mean_of(sum, weight);
}

// Central differences inside, one-sided at the grid's border, per unit of
// world length.
glm::vec3 Lattice::sample_gradient(int i, int j, int k) const {
    const int n[3] = {int(v_.nx), int(v_.ny), int(v_.nz)};
    const int c[3] = {i, j, k};
    glm::vec3 g;
    for (int a = 0; a < 3; ++a) {
        int lo[3] = {i, j, k}, hi[3] = {i, j, k};
        if (c[a] > 0) --lo[a];
        if (c[a] < n[a] - 1) ++hi[a];
        const float step = lattice::derivative_step(v_.spacing[a], hi[a] - lo[a] == 2);
        g[a] = lattice::derivative(sample(lo[0], lo[1], lo[2]), sample(hi[0], hi[1], hi[2]), step);
    }
    return g;
}

glm::vec3 Lattice::gradient(Point p) const {
    if (!(p.x & 1) && !(p.y & 1) && !(p.z & 1)) return sample_gradient(p.x >> 1, p.y >> 1, p.z >> 1);
    glm::vec3 sum(0.0f);
    bool first = true;
    const float weight = for_each_support(p, [&](int i, int j, int k) {
        sum = first ? sample_gradient(i, j, k) : sum + sample_gradient(i, j, k);
        first = false;
    });
    return lattice::gradient_mean(sum, weight);
}

glm::vec3 Lattice::position(Point p) const {
    // In the whole grid's coordinates where the volume is a slab of it.
    return lattice::point_position(v_.origin, v_.spacing, {p.x, p.y, p.z + 2 * int(v_.first_plane)});
}

void Lattice::interpolate(Point a, Point b, glm::vec3& position_out, glm::vec3& normal_out) const {
    // Linear interpolation of the position and of the gradient, at the t
    // where the field crosses iso.
    const float fa = value(a), fb = value(b);
    const float t = lattice::crossing(iso_, fa, fb);
    position_out = lattice::along_edge(position(a), position(b), t);
    const glm::vec3 g = lattice::along_edge(gradient(a), gradient(b), t);
    normal_out = lattice::vertex_normal(g, {b.x - a.x, b.y - a.y, b.z - a.z}, fb > fa);
}

}  // namespace vkiso::reference
