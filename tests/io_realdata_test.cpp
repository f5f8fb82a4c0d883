// A real scan: Debian's mricron-data ships the Colin27 "ch2" T1 MRI template
// (181 x 217 x 181 u8, 1 mm, sform origin (-90, -125, -71)). Its head surface
// at iso 49.5 (Otsu's threshold for it) is checked for every method against
// figures counted independently of the extractors.
#include "mesh_checks.hpp"

#include <io/volume/volume_readers.hpp>
#include <io/volume/volume_stats.hpp>
#include <measure/measure.hpp>

#include <glm/common.hpp>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

namespace vkiso {
namespace {

constexpr const char* kCh2 = "/usr/share/mricron/templates/ch2.nii.gz";
constexpr float kIso = 49.5f;

const Volume& ch2() {
    // Read once for all tests of this binary (a test fixture's static member
    // would be the same thing with more words).
    static const Volume v = [] {
        if (!std::filesystem::exists(kCh2))
            throw std::runtime_error(std::string(kCh2) + " is missing: install mricron-data (scripts/install-deps.sh)");
        return io::read_volume(kCh2);
    }();
    return v;
}

// Grid edges along each axis whose two samples are on opposite sides of the
// iso: exactly the edges Marching Cubes puts one vertex on.
std::array<std::size_t, 3> cut_grid_edges(const Volume& v, float iso) {
    std::array<std::size_t, 3> cut{};
    for (std::size_t k = 0; k < v.nz; ++k)
        for (std::size_t j = 0; j < v.ny; ++j)
            for (std::size_t i = 0; i < v.nx; ++i) {
                const bool in = v.at(i, j, k) >= iso;
                if (i + 1 < v.nx && in != (v.at(i + 1, j, k) >= iso)) ++cut[0];
                if (j + 1 < v.ny && in != (v.at(i, j + 1, k) >= iso)) ++cut[1];
                if (k + 1 < v.nz && in != (v.at(i, j, k + 1) >= iso)) ++cut[2];
            }
    return cut;
}

// Empty when the mesh is crack-free and consistently oriented, with holes
// only where the grid's box cuts the head: each directed edge is used once,
// and an edge without its reverse lies on a face of the box.
std::string open_edge_problem(const Mesh& m, glm::vec3 box_lo, glm::vec3 box_hi) {
    std::vector<std::uint64_t> edges;
    edges.reserve(m.indices.size());
    for (std::size_t t = 0; t < m.triangle_count(); ++t)
        for (int e = 0; e < 3; ++e)
            edges.push_back(std::uint64_t(m.indices[3 * t + e]) << 32 | m.indices[3 * t + (e + 1) % 3]);
    std::sort(edges.begin(), edges.end());
    if (std::adjacent_find(edges.begin(), edges.end()) != edges.end()) return "a directed edge is used twice";
    auto on_face = [&](glm::vec3 a, glm::vec3 b) {
        for (int k = 0; k < 3; ++k)
            if ((a[k] == box_lo[k] && b[k] == box_lo[k]) || (a[k] == box_hi[k] && b[k] == box_hi[k])) return true;
        return false;
    };
    for (const std::uint64_t e : edges) {
        const std::uint32_t a = std::uint32_t(e >> 32), b = std::uint32_t(e);
        if (!std::binary_search(edges.begin(), edges.end(), std::uint64_t(b) << 32 | a) &&
            !on_face(m.positions[a], m.positions[b]))
            return "edge " + std::to_string(a) + "->" + std::to_string(b) + " is open inside the box";
    }
    return "";
}

TEST(Ch2, ReadsWithItsDimensionsSpacingOriginAndOtsuThreshold) {
    const io::VolumeFile f = io::read_volume_file(kCh2);
    EXPECT_EQ(f.format, "NIfTI-1");
    EXPECT_EQ(f.stored, io::StoredType::u8);
    EXPECT_EQ(f.volume.type, SampleType::u8);  // kept as stored: no float copy
    EXPECT_EQ(f.volume.nx, 181u);
    EXPECT_EQ(f.volume.ny, 217u);
    EXPECT_EQ(f.volume.nz, 181u);
    EXPECT_EQ(f.volume.spacing, glm::vec3(1.0f));
    EXPECT_EQ(f.volume.origin, glm::vec3(-90, -125, -71));
    const io::VolumeStats st = io::volume_stats(f.volume);
    EXPECT_EQ(st.min, 0.0f);
    EXPECT_EQ(st.max, 254.0f);
    EXPECT_EQ(st.otsu, kIso) << "the iso the issue chose is Otsu's threshold for this scan";
}

class Ch2Method : public ::testing::TestWithParam<Method> {};

// At iso 100 the gradient vanishes at some of ch2's vertices (42 for mc): they
// get a unit normal too, along their lattice edge toward the higher sample.
TEST_P(Ch2Method, EveryNormalIsUnitWhereTheGradientVanishesToo) {
    const Mesh mesh = extract(ch2(), ExtractOptions{GetParam(), 100.0f, "cpu"});
    std::size_t off = 0;
    for (const glm::vec3& n : mesh.normals) off += !(std::abs(std::sqrt(n.x * n.x + n.y * n.y + n.z * n.z) - 1.0f) < 1e-5f);
    EXPECT_EQ(off, 0u) << method_name(GetParam());
}

TEST_P(Ch2Method, HeadSurfaceHasTheCutEdgesAreaAndBoundsOfAHead) {
    const Volume& v = ch2();
    ExtractOptions opt;
    opt.method = GetParam();
    opt.iso = kIso;
    ExtractInfo info;
    const Mesh mesh = extract(v, opt, &info);
    const auto cut = cut_grid_edges(v, kIso);
    const std::size_t cut_total = cut[0] + cut[1] + cut[2];

    // Vertices on grid edges: with integer samples and a half-integer iso none
    // sits on a lattice point, so a grid-edge vertex has exactly one
    // non-integer world coordinate (spacing 1, integer origin), the others two
    // or three. Counted per axis, they must be the cut grid edges.
    std::array<std::size_t, 3> on_edges{};
    for (const glm::vec3& p : mesh.positions) {
        int fractional = 0, axis = 0;
        for (int a = 0; a < 3; ++a)
            if (p[a] != std::floor(p[a])) ++fractional, axis = a;
        if (fractional == 1) ++on_edges[axis];
    }
    EXPECT_EQ(on_edges, cut) << method_name(GetParam());
    if (GetParam() == Method::mc) {
        EXPECT_EQ(mesh.vertex_count(), cut_total) << "MC puts vertices on grid edges only";
    } else {
        EXPECT_GT(mesh.vertex_count(), cut_total) << "diagonals add vertices";
    }

    // Area: each cut grid edge is one 1 mm² face of the voxel boundary, and
    // the voxel boundary of a surface with no preferred direction is 3/2 of
    // its area (the mean of |nx| + |ny| + |nz| over the sphere). A scan's
    // surface is close to that: allow 5 %.
    const double area = measure::surface_area(mesh);
    EXPECT_NEAR(area / (double(cut_total) / 1.5), 1.0, 0.05) << method_name(GetParam());

    // Bounds in world millimetres (RAS, origin near the anterior commissure).
    // The scan's box is tight: the head reaches its left, right and front
    // faces and is cut at the neck, so the mesh spans the box there; the back
    // and the top of the head lie inside it, where an adult head's are.
    glm::vec3 lo = mesh.positions.at(0), hi = lo;
    for (const glm::vec3& p : mesh.positions) lo = glm::min(lo, p), hi = glm::max(hi, p);
    const glm::vec3 box_lo = v.origin, box_hi = v.origin + glm::vec3(180, 216, 180);
    for (int a = 0; a < 3; ++a) {
        EXPECT_GE(lo[a], box_lo[a]);
        EXPECT_LE(hi[a], box_hi[a]);
    }
    EXPECT_GT(hi.x - lo.x, 130.0f) << "head breadth";
    EXPECT_GT(lo.y, box_lo.y) << "the back of the head is inside the scan";
    EXPECT_GT(hi.y - lo.y, 165.0f) << "head length";
    EXPECT_LT(hi.y - lo.y, 215.0f) << "head length";
    EXPECT_GT(hi.z, 60.0f) << "top of the head above the AC";
    EXPECT_LT(hi.z, box_hi.z) << "the top of the head is inside the scan";
    EXPECT_EQ(open_edge_problem(mesh, box_lo, box_hi), "") << method_name(GetParam());

    std::printf("ch2 %s iso %.1f: %zu vertices, %zu triangles, area %.1f mm^2 (cut edges %zu, x1/1.5 = %.1f), "
                "bounds (%.2f %.2f %.2f)-(%.2f %.2f %.2f), %.2f s\n",
                std::string(method_name(GetParam())).c_str(), kIso, mesh.vertex_count(), mesh.triangle_count(), area,
                cut_total, double(cut_total) / 1.5, lo.x, lo.y, lo.z, hi.x, hi.y, hi.z, info.seconds);
}

INSTANTIATE_TEST_SUITE_P(Methods, Ch2Method, ::testing::ValuesIn(kAllMethods),
                         [](const auto& info) { return std::string(method_name(info.param)); });

}  // namespace
}  // namespace vkiso
