// Mesh writers: every format read back by an independent reader (the tests'
// own PLY/OBJ/STL/GLB parsers, the Khronos glTF validator) gives the mesh's
// counts, numbers and bounds; outputs are complete or absent.
#include "cli_runner.hpp"
#include "io_mesh_parsers.hpp"
#include "mesh_checks.hpp"

#include <io/mesh/mesh_writers.hpp>
#include <objects/objects.hpp>

#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>

namespace vkiso {
namespace {

namespace fs = std::filesystem;

Mesh test_mesh() {
    ExtractOptions o;
    o.method = Method::mt5;
    Volume v = objects::sample_object(objects::parse_object("torus:c=8,a=3"), {24, 24, 24});
    v.spacing = {0.5f, 1.0f, 2.0f};
    v.origin = {-3.0f, 4.0f, 100.0f};
    return extract(v, o);
}

void bounds(const std::vector<glm::vec3>& p, glm::vec3& lo, glm::vec3& hi) {
    lo = p.at(0), hi = p.at(0);
    for (const auto& x : p) lo = glm::min(lo, x), hi = glm::max(hi, x);
}

TEST(Writers, PlyReadsBackAsTheSameMesh) {
    const auto dir = test::scratch_dir("ply");
    const Mesh m = test_mesh();
    io::write_mesh(m, dir / "m.ply");
    EXPECT_TRUE(test::same_bytes(test::parse_ply(dir / "m.ply"), m));
}

TEST(Writers, ObjReadsBackAsTheSameMeshWithNormals) {
    const auto dir = test::scratch_dir("obj");
    const Mesh m = test_mesh();
    io::write_mesh(m, dir / "m.obj");
    const Mesh back = test::parse_obj(dir / "m.obj");
    // Shortest round-trip text: the floats come back bit for bit.
    EXPECT_TRUE(test::same_bytes(back, m));
}

TEST(Writers, StlHoldsEveryTriangleWithItsCornersAndUnitFacetNormal) {
    const auto dir = test::scratch_dir("stl");
    const Mesh m = test_mesh();
    io::write_mesh(m, dir / "m.stl");
    const test::Stl s = test::parse_stl(dir / "m.stl");
    ASSERT_EQ(s.normals.size(), m.triangle_count());
    EXPECT_NE(s.header.rfind("solid", 0), 0u) << "a binary STL header must not start with 'solid'";
    for (std::size_t t = 0; t < m.triangle_count(); ++t) {
        for (int c = 0; c < 3; ++c) ASSERT_EQ(s.corners[3 * t + c], m.positions[m.indices[3 * t + c]]) << t;
        const glm::vec3 g = glm::cross(s.corners[3 * t + 1] - s.corners[3 * t], s.corners[3 * t + 2] - s.corners[3 * t]);
        if (glm::length(g) > 1e-6f) {
            EXPECT_NEAR(glm::length(s.normals[t]), 1.0f, 1e-5f) << t;
            EXPECT_GT(glm::dot(s.normals[t], g), 0.0f) << "facet normal follows the winding, triangle " << t;
        }
    }
    glm::vec3 lo, hi, slo, shi;
    bounds(m.positions, lo, hi);
    bounds(s.corners, slo, shi);
    EXPECT_EQ(lo, slo);
    EXPECT_EQ(hi, shi);
}

TEST(Writers, StlAndGlbNormalsOfHugeTrianglesAreUnit) {
    // Coordinates up to 2^60 are valid (vkiso.hpp); a cross product of 2^40
    // edges squares past float's range, which once made these normals zero.
    Mesh m;
    const float big = 0x1p40f;
    m.positions = {{0, 0, 0}, {big, 0, 0}, {0, big, 0}};
    m.normals.assign(3, glm::vec3(0.0f));  // vanished gradients: the GLB falls back to face normals
    m.indices = {0, 1, 2};
    const auto dir = test::scratch_dir("huge-triangle");
    io::write_mesh(m, dir / "m.stl");
    EXPECT_EQ(test::parse_stl(dir / "m.stl").normals.at(0), glm::vec3(0, 0, 1));
    io::write_mesh(m, dir / "m.glb");
    const test::Glb g = test::parse_glb(dir / "m.glb");
    const auto& normal = g.json["accessors"][g.json["meshes"][0]["primitives"][0]["attributes"]["NORMAL"].get<int>()];
    const auto& view = g.json["bufferViews"][normal["bufferView"].get<int>()];
    ASSERT_EQ(view["byteLength"].get<std::size_t>(), 36u);
    for (int v = 0; v < 3; ++v) {
        glm::vec3 n;
        std::memcpy(&n, g.bin.data() + view.value("byteOffset", 0) + 12 * v, 12);
        EXPECT_EQ(n, glm::vec3(0, 0, 1)) << v;
    }
}

TEST(Writers, StlOfAMeshLargerThanOneWriteBlockHoldsEveryTriangleInOrder) {
    const auto dir = test::scratch_dir("stl-big");
    Mesh m = test_mesh();
    const std::vector<std::uint32_t> one = m.indices;
    while (m.triangle_count() < 150000) {
        // Rotate each copy's corners so the copies differ.
        for (std::size_t t = 0; t + 2 < one.size(); t += 3) m.indices.insert(m.indices.end(), {one[t + 1], one[t + 2], one[t]});
    }
    io::write_stl(m, dir / "big.stl");
    const test::Stl s = test::parse_stl(dir / "big.stl");
    ASSERT_EQ(s.normals.size(), m.triangle_count());
    for (std::size_t c = 0; c < m.indices.size(); ++c) ASSERT_EQ(s.corners[c], m.positions[m.indices[c]]) << c;
}

TEST(Writers, GlbHoldsPositionsNormalsIndicesAndExactBounds) {
    const auto dir = test::scratch_dir("glb");
    const Mesh m = test_mesh();
    io::write_mesh(m, dir / "m.glb");
    const test::Glb g = test::parse_glb(dir / "m.glb");
    const auto& prim = g.json["meshes"][0]["primitives"][0];
    const auto& acc = g.json["accessors"];
    const auto pos = acc[prim["attributes"]["POSITION"].get<int>()];
    const auto nor = acc[prim["attributes"]["NORMAL"].get<int>()];
    const auto idx = acc[prim["indices"].get<int>()];
    EXPECT_EQ(pos["count"], m.vertex_count());
    EXPECT_EQ(nor["count"], m.vertex_count());
    EXPECT_EQ(idx["count"], m.indices.size());
    glm::vec3 lo, hi;
    bounds(m.positions, lo, hi);
    for (int a = 0; a < 3; ++a) {
        EXPECT_EQ(pos["min"][a].get<float>(), lo[a]);
        EXPECT_EQ(pos["max"][a].get<float>(), hi[a]);
    }
    auto view = [&](const nlohmann::json& accessor) {
        const auto& v = g.json["bufferViews"][accessor["bufferView"].get<int>()];
        return g.bin.substr(v.value("byteOffset", 0), v["byteLength"].get<std::size_t>());
    };
    EXPECT_EQ(view(pos), std::string(reinterpret_cast<const char*>(m.positions.data()), 12 * m.vertex_count()));
    EXPECT_EQ(view(idx), std::string(reinterpret_cast<const char*>(m.indices.data()), 4 * m.indices.size()));
}

// The Khronos validator, installed by scripts/install-deps.sh into tests/node.
nlohmann::json validate_glb(const fs::path& glb) {
    const fs::path tools = fs::path(VKISO_TESTS_DIR) / "node";
    if (!fs::exists(tools / "node_modules" / "gltf-validator"))
        throw std::runtime_error("the glTF validator is missing: run scripts/install-deps.sh (npm install --prefix " +
                                 tools.string() + ")");
    const auto out = glb.string() + ".report.json";
    const std::string cmd = "node " + (tools / "validate_glb.js").string() + " " + glb.string() + " > " + out;
    if (std::system(cmd.c_str()) != 0) throw std::runtime_error("the validator failed on " + glb.string());
    const auto report = nlohmann::json::parse(test::slurp(out));
    fs::remove(out);
    return report;
}

TEST(Writers, TheKhronosValidatorFindsNoErrorsOrWarningsInOurGlb) {
    const auto dir = test::scratch_dir("glb-validate");
    // A closed mesh, a mesh with zero-area triangles (samples equal to the iso)
    // and zero normals, and an empty mesh.
    Mesh degenerate = extract(test::random_field(8, 8, 8, 3), {});
    Volume rounded = test::random_field(8, 9, 7, 5);
    for (float& s : rounded.samples) s = std::round(s);
    Mesh on_lattice = extract(rounded, {});
    on_lattice.normals[0] = glm::vec3(0.0f);
    const std::pair<const char*, Mesh> cases[] = {{"torus", test_mesh()}, {"random", degenerate},
                                                 {"lattice", on_lattice}, {"empty", Mesh{}}};
    for (const auto& [name, mesh] : cases) {
        const auto p = dir / (std::string(name) + ".glb");
        io::write_glb(mesh, p);
        const auto r = validate_glb(p);
        EXPECT_EQ(r["issues"]["numErrors"], 0) << name << ": " << r["issues"].dump();
        EXPECT_EQ(r["issues"]["numWarnings"], 0) << name << ": " << r["issues"].dump();
        if (mesh.vertex_count()) {
            EXPECT_EQ(r["info"]["totalVertexCount"], mesh.vertex_count()) << name;
            EXPECT_EQ(r["info"]["totalTriangleCount"], mesh.triangle_count()) << name;
        }
    }
}

TEST(Writers, EveryWriterReplacesAnOldFileWhole) {
    const auto dir = test::scratch_dir("replace");
    const Mesh big = test_mesh();
    Mesh small = big;
    small.indices.resize(3);
    for (const char* ext : {".ply", ".obj", ".stl", ".glb"}) {
        const auto p = dir / (std::string("m") + ext);
        io::write_mesh(big, p);
        const auto big_size = fs::file_size(p);
        io::write_mesh(small, p);
        EXPECT_LT(fs::file_size(p), big_size) << ext;
        io::write_mesh(big, p);
        EXPECT_EQ(fs::file_size(p), big_size) << ext;
    }
    EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 4) << "a temporary file was left";
}

TEST(Writers, EveryWriterFailsCleanlyOnAnUnwritablePath) {
    const auto dir = test::scratch_dir("unwritable");
    for (const char* ext : {".ply", ".obj", ".stl", ".glb"}) {
        const auto p = dir / "no-such-dir" / (std::string("m") + ext);
        try {
            io::write_mesh(test_mesh(), p);
            ADD_FAILURE() << ext << " wrote into a missing folder";
        } catch (const Error& e) {
            EXPECT_NE(std::string(e.what()).find(p.string()), std::string::npos) << e.what();
        }
    }
    EXPECT_TRUE(fs::is_empty(dir));
}

}  // namespace
}  // namespace vkiso

namespace vkiso {
namespace {

// Issue 30: KHR_mesh_quantization. The validator passes it, the node's
// scale and translation put each position back within half a 16-bit step
// per axis, and the normals are within 8-bit rounding of the mesh's.
TEST(Writers, QuantizedGlbPassesTheValidatorAndDecodesWithinHalfAStep) {
    const auto dir = test::scratch_dir("glb-quantized");
    const Mesh m = test_mesh();
    io::MeshFileNotes notes;
    notes.quantize = true;
    io::write_mesh(m, dir / "q.glb", {}, notes);
    io::write_mesh(m, dir / "f.glb");
    EXPECT_LT(std::filesystem::file_size(dir / "q.glb"), std::filesystem::file_size(dir / "f.glb"));
    const auto r = validate_glb(dir / "q.glb");
    EXPECT_EQ(r["issues"]["numErrors"], 0) << r["issues"].dump();
    EXPECT_EQ(r["issues"]["numWarnings"], 0) << r["issues"].dump();
    EXPECT_EQ(r["info"]["totalVertexCount"], m.vertex_count());
    const test::Glb g = test::parse_glb(dir / "q.glb");
    EXPECT_EQ(g.json["extensionsRequired"], nlohmann::json({"KHR_mesh_quantization"}));
    const auto& node = g.json["nodes"][0];
    const auto& prim = g.json["meshes"][0]["primitives"][0];
    const auto& acc = g.json["accessors"];
    const auto pos = acc[prim["attributes"]["POSITION"].get<int>()];
    const auto nor = acc[prim["attributes"]["NORMAL"].get<int>()];
    EXPECT_EQ(pos["componentType"], 5123);
    EXPECT_EQ(nor["componentType"], 5120);
    EXPECT_TRUE(nor["normalized"].get<bool>());
    auto view = [&](const nlohmann::json& accessor) {
        const auto& v = g.json["bufferViews"][accessor["bufferView"].get<int>()];
        return g.bin.substr(v.value("byteOffset", 0), v["byteLength"].get<std::size_t>());
    };
    const std::string pb = view(pos), nb = view(nor);
    ASSERT_EQ(pb.size(), 8 * m.vertex_count());
    ASSERT_EQ(nb.size(), 4 * m.vertex_count());
    double worst = 0, worst_normal = 0;
    for (std::size_t v = 0; v < m.vertex_count(); ++v) {
        for (int a = 0; a < 3; ++a) {
            std::uint16_t q;
            std::memcpy(&q, pb.data() + 8 * v + 2 * std::size_t(a), 2);
            const double step = node["scale"][a].get<double>();
            const double p = node["translation"][a].get<double>() + step * q;
            worst = std::max(worst, std::abs(p - double(m.positions[v][a])) / step);
            const double n = std::max(double(std::int8_t(nb[4 * v + std::size_t(a)])) / 127.0, -1.0);
            worst_normal = std::max(worst_normal, std::abs(n - double(m.normals[v][a])));
        }
    }
    EXPECT_LE(worst, 0.5 + 1e-6);
    EXPECT_LE(worst_normal, 0.5 / 127 + 1e-6);
}

}  // namespace
}  // namespace vkiso
