// Checks and fields the tests share.
#pragma once

#include <vkiso/vkiso.hpp>

#include <cstdint>
#include <cstring>
#include <map>
#include <random>
#include <string>
#include <utility>

namespace vkiso::test {

// Empty when every edge of the mesh is in exactly two triangles, once in each
// direction (closed and consistently oriented); otherwise what is wrong.
inline std::string watertight_problem(const Mesh& mesh) {
    std::map<std::pair<std::uint32_t, std::uint32_t>, int> directed;
    for (std::size_t t = 0; t < mesh.triangle_count(); ++t)
        for (int e = 0; e < 3; ++e) {
            const std::uint32_t a = mesh.indices[3 * t + e], b = mesh.indices[3 * t + (e + 1) % 3];
            if (a >= mesh.vertex_count() || b >= mesh.vertex_count()) return "index out of range";
            if (a == b) return "triangle " + std::to_string(t) + " repeats a vertex";
            ++directed[{a, b}];
        }
    for (const auto& [edge, count] : directed) {
        if (count != 1)
            return "edge " + std::to_string(edge.first) + "->" + std::to_string(edge.second) + " used " +
                   std::to_string(count) + " times in one direction";
        if (!directed.count({edge.second, edge.first}))
            return "edge " + std::to_string(edge.first) + "->" + std::to_string(edge.second) + " has no twin";
    }
    return "";
}

// Byte equality of everything in a mesh (== on floats would merge -0 and +0).
inline bool same_bytes(const Mesh& a, const Mesh& b) {
    auto eq = [](const auto& x, const auto& y) {
        return x.size() == y.size() && (x.empty() || std::memcmp(x.data(), y.data(), x.size() * sizeof x[0]) == 0);
    };
    return eq(a.positions, b.positions) && eq(a.normals, b.normals) && eq(a.indices, b.indices);
}

// A volume of nx x ny x nz samples, sample (i, j, k) being f(i, j, k).
template <class F>
Volume field(std::size_t nx, std::size_t ny, std::size_t nz, F f) {
    Volume v;
    v.nx = nx;
    v.ny = ny;
    v.nz = nz;
    v.samples.resize(v.size());
    for (std::size_t k = 0; k < nz; ++k)
        for (std::size_t j = 0; j < ny; ++j)
            for (std::size_t i = 0; i < nx; ++i) v.samples[v.index(i, j, k)] = f(double(i), double(j), double(k));
    return v;
}

// Uniform random values in [-1, 1] inside a border of +1 samples, so the
// surface stays inside the grid: exercises every ambiguous case.
inline Volume random_field(std::size_t nx, std::size_t ny, std::size_t nz, std::uint32_t seed) {
    Volume v;
    v.nx = nx;
    v.ny = ny;
    v.nz = nz;
    v.samples.assign(v.size(), 1.0f);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    for (std::size_t k = 1; k + 1 < nz; ++k)
        for (std::size_t j = 1; j + 1 < ny; ++j)
            for (std::size_t i = 1; i + 1 < nx; ++i) v.samples[v.index(i, j, k)] = u(rng);
    return v;
}

}  // namespace vkiso::test
