// glTF 2.0 binary (https://registry.khronos.org/glTF/specs/2.0/glTF-2.0.html):
// a 12-byte header, a JSON chunk and a BIN chunk, each padded to 4 bytes.
#include <io/atomic_file.hpp>
#include "mesh_writers.hpp"

#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <bit>
#include <cstring>
#include <limits>
#include <ostream>
#include <vector>

static_assert(std::endian::native == std::endian::little, "the glTF writer assumes a little-endian host");

namespace vkiso::io {

namespace {

constexpr std::uint32_t kMagic = 0x46546C67;  // "glTF"
constexpr std::uint32_t kJson = 0x4E4F534A, kBin = 0x004E4942;
constexpr int kFloat = 5126, kUnsignedInt = 5125, kUnsignedShort = 5123, kByte = 5120;
constexpr const char* kQuantization = "KHR_mesh_quantization";
constexpr std::size_t kBlock = 1 << 16;  // vertices quantized and written at a time
constexpr int kArrayBuffer = 34962, kElementArrayBuffer = 34963;

// Whether glTF takes the normal as it is: unit length, to 1e-4.
bool is_unit(const glm::vec3& n) {
    const float len = glm::length(n);
    return len > 0 && std::abs(len - 1.0f) < 1e-4f;
}

// Unit normals for glTF (see the header for the rule on zero ones); empty
// when the mesh's own are all unit already, so they are not copied.
std::vector<glm::vec3> unit_normals(const Mesh& mesh) {
    if (std::all_of(mesh.normals.begin(), mesh.normals.end(), is_unit)) return {};
    std::vector<glm::vec3> n = mesh.normals;
    std::vector<glm::dvec3> face_sum;  // in double: sums of large cross products overflow a float
    for (std::size_t v = 0; v < n.size(); ++v) {
        if (is_unit(n[v])) continue;
        const float len = glm::length(n[v]);
        if (len > 0) {
            n[v] /= len;
            continue;
        }
        if (face_sum.empty()) {
            face_sum.assign(n.size(), glm::dvec3(0.0));
            for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
                const std::uint32_t* i = &mesh.indices[3 * t];
                const glm::dvec3 w = glm::cross(glm::dvec3(mesh.positions[i[1]] - mesh.positions[i[0]]),
                                                glm::dvec3(mesh.positions[i[2]] - mesh.positions[i[0]]));
                for (int c = 0; c < 3; ++c) face_sum[i[c]] += w;
            }
        }
        const double flen = glm::length(face_sum[v]);
        n[v] = flen > 0 ? glm::vec3(face_sum[v] / flen) : glm::vec3(0, 0, 1);
    }
    return n;
}

void put_u32(std::ostream& out, std::uint32_t v) { out.write(reinterpret_cast<const char*>(&v), 4); }

// The quantization grid of a mesh's positions: its box's corner and the
// step per axis (1 where the box is flat), in double.
struct Grid16 {
    glm::dvec3 lo{0.0}, step{1.0};
};
Grid16 grid16(const glm::vec3& lo, const glm::vec3& hi) {
    Grid16 g;
    g.lo = glm::dvec3(lo);
    for (int a = 0; a < 3; ++a) {
        const double extent = double(hi[a]) - double(lo[a]);
        g.step[a] = extent > 0 ? extent / 65535.0 : 1.0;
    }
    return g;
}
std::uint16_t q16(float p, double lo, double step) {
    return std::uint16_t(std::clamp(std::round((double(p) - lo) / step), 0.0, 65535.0));
}
std::int8_t q8(float n) { return std::int8_t(std::clamp(std::round(double(n) * 127.0), -127.0, 127.0)); }

}  // namespace

void write_glb(const Mesh& mesh, const std::filesystem::path& path, const ProgressFn& progress,
               const MeshFileNotes& notes) {
    write_glb({NamedMesh{"", &mesh}}, path, progress, notes);
}

void write_glb(const std::vector<NamedMesh>& meshes, const std::filesystem::path& path, const ProgressFn& progress,
               const MeshFileNotes& notes) {
    // Per mesh: its three parts' place in the one buffer.
    struct Part {
        std::size_t nv = 0, ni = 0, pbytes = 0, nbytes = 0, ibytes = 0, offset = 0;
        std::vector<glm::vec3> fixed;  // unit normals where the mesh's own are not
        glm::vec3 lo{0.0f}, hi{0.0f};
    };
    const bool quantize = notes.quantize;
    std::vector<Part> parts(meshes.size());
    std::size_t bin_size = 0;
    for (std::size_t m = 0; m < meshes.size(); ++m) {
        const Mesh& mesh = *meshes[m].mesh;
        if (mesh.normals.size() != mesh.positions.size())
            throw Error("cannot write '" + path.string() + "': mesh has a normal count unlike its vertex count");
        for (std::uint32_t i : mesh.indices)
            if (i >= mesh.vertex_count()) throw Error("cannot write '" + path.string() + "': mesh index out of range");
        Part& p = parts[m];
        p.nv = mesh.vertex_count(), p.ni = mesh.indices.size();
        p.pbytes = (quantize ? 8 : 12) * p.nv, p.nbytes = (quantize ? 4 : 12) * p.nv, p.ibytes = 4 * p.ni;
        p.offset = bin_size;
        if (p.nv != 0 && p.ni != 0) bin_size += p.pbytes + p.nbytes + p.ibytes;  // every part is a multiple of 4 already
    }
    if (bin_size + 4096 * (meshes.size() + 1) > std::numeric_limits<std::uint32_t>::max())
        throw Error("cannot write '" + path.string() + "': the mesh is over glTF binary's 4 GiB limit");

    // A node and a mesh for each mesh that has triangles, named where a name is given.
    nlohmann::json gltf = {{"asset", {{"version", "2.0"}, {"generator", "vkiso"}}}, {"scene", 0}};
    if (!notes.space.empty()) gltf["asset"]["extras"] = {{"vkiso", {{"space", notes.space}}}};
    nlohmann::json nodes = nlohmann::json::array(), gmeshes = nlohmann::json::array(), views = nlohmann::json::array(),
                   accessors = nlohmann::json::array();
    for (std::size_t m = 0; m < meshes.size(); ++m) {
        const Mesh& mesh = *meshes[m].mesh;
        Part& p = parts[m];
        if (p.nv == 0 || p.ni == 0) continue;
        glm::vec3 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
        for (const glm::vec3& q : mesh.positions) lo = glm::min(lo, q), hi = glm::max(hi, q);
        p.lo = lo, p.hi = hi;
        const std::size_t view = views.size(), accessor = accessors.size();
        nlohmann::json node = {{"mesh", gmeshes.size()}};
        if (quantize) {
            const Grid16 g = grid16(lo, hi);
            node["translation"] = {g.lo.x, g.lo.y, g.lo.z};
            node["scale"] = {g.step.x, g.step.y, g.step.z};
        }
        nlohmann::json gmesh = {{"primitives",
                                 {{{"attributes", {{"POSITION", accessor}, {"NORMAL", accessor + 1}}},
                                   {"indices", accessor + 2},
                                   {"mode", 4}}}}};
        if (!meshes[m].name.empty()) node["name"] = meshes[m].name, gmesh["name"] = meshes[m].name;
        nodes.push_back(node);
        gmeshes.push_back(gmesh);
        views.push_back({{"buffer", 0}, {"byteOffset", p.offset}, {"byteLength", p.pbytes}, {"target", kArrayBuffer}});
        views.push_back(
            {{"buffer", 0}, {"byteOffset", p.offset + p.pbytes}, {"byteLength", p.nbytes}, {"target", kArrayBuffer}});
        views.push_back({{"buffer", 0},
                         {"byteOffset", p.offset + p.pbytes + p.nbytes},
                         {"byteLength", p.ibytes},
                         {"target", kElementArrayBuffer}});
        if (quantize) {
            views[view]["byteStride"] = 8;
            views[view + 1]["byteStride"] = 4;
            const Grid16 g = grid16(lo, hi);
            std::array<std::uint16_t, 3> qlo{65535, 65535, 65535}, qhi{0, 0, 0};
            for (const glm::vec3& q : mesh.positions)
                for (int a = 0; a < 3; ++a) {
                    const std::uint16_t v = q16(q[a], g.lo[a], g.step[a]);
                    qlo[a] = std::min(qlo[a], v), qhi[a] = std::max(qhi[a], v);
                }
            accessors.push_back({{"bufferView", view}, {"componentType", kUnsignedShort}, {"count", p.nv},
                                 {"type", "VEC3"}, {"min", qlo}, {"max", qhi}});
            accessors.push_back({{"bufferView", view + 1}, {"componentType", kByte}, {"normalized", true},
                                 {"count", p.nv}, {"type", "VEC3"}});
        } else {
            accessors.push_back({{"bufferView", view}, {"componentType", kFloat}, {"count", p.nv}, {"type", "VEC3"},
                                 {"min", {lo.x, lo.y, lo.z}}, {"max", {hi.x, hi.y, hi.z}}});
            accessors.push_back({{"bufferView", view + 1}, {"componentType", kFloat}, {"count", p.nv}, {"type", "VEC3"}});
        }
        accessors.push_back({{"bufferView", view + 2}, {"componentType", kUnsignedInt}, {"count", p.ni}, {"type", "SCALAR"}});
    }
    if (nodes.empty()) {
        gltf["scenes"] = nlohmann::json::array({nlohmann::json::object()});  // glTF forbids an empty "nodes"
    } else {
        nlohmann::json scene_nodes = nlohmann::json::array();
        for (std::size_t n = 0; n < nodes.size(); ++n) scene_nodes.push_back(n);
        gltf["scenes"] = {{{"nodes", scene_nodes}}};
        gltf["nodes"] = nodes;
        gltf["meshes"] = gmeshes;
        gltf["buffers"] = {{{"byteLength", bin_size}}};
        gltf["bufferViews"] = views;
        gltf["accessors"] = accessors;
        if (quantize) gltf["extensionsUsed"] = gltf["extensionsRequired"] = {kQuantization};
    }
    std::string json = gltf.dump();
    json.resize((json.size() + 3) / 4 * 4, ' ');  // JSON chunk padding is spaces

    for (std::size_t m = 0; m < meshes.size(); ++m) parts[m].fixed = unit_normals(*meshes[m].mesh);
    write_atomically(path, [&](std::ostream& out) {
        const bool bin = !nodes.empty();
        const std::size_t total = 12 + 8 + json.size() + (bin ? 8 + bin_size : 0);
        put_u32(out, kMagic);
        put_u32(out, 2);
        put_u32(out, std::uint32_t(total));
        put_u32(out, std::uint32_t(json.size()));
        put_u32(out, kJson);
        out.write(json.data(), std::streamsize(json.size()));
        if (!bin) return;
        put_u32(out, std::uint32_t(bin_size));
        put_u32(out, kBin);
        const double bin_total = double(bin_size);
        for (std::size_t m = 0; m < meshes.size(); ++m) {
            const Mesh& mesh = *meshes[m].mesh;
            const Part& p = parts[m];
            if (p.nv == 0 || p.ni == 0) continue;
            const std::vector<glm::vec3>& normals = p.fixed.empty() ? mesh.normals : p.fixed;
            if (quantize) {
                // In blocks, so no second copy of the mesh is held.
                const Grid16 g = grid16(p.lo, p.hi);
                std::vector<std::uint16_t> qp;
                std::vector<std::int8_t> qn;
                for (std::size_t b = 0; b < p.nv; b += kBlock) {
                    const std::size_t e = std::min(p.nv, b + kBlock);
                    qp.assign(4 * (e - b), 0);
                    for (std::size_t v = b; v < e; ++v)
                        for (int a = 0; a < 3; ++a) qp[4 * (v - b) + std::size_t(a)] = q16(mesh.positions[v][a], g.lo[a], g.step[a]);
                    out.write(reinterpret_cast<const char*>(qp.data()), std::streamsize(8 * (e - b)));
                }
                if (progress) progress(double(p.offset + p.pbytes) / bin_total);
                for (std::size_t b = 0; b < p.nv; b += kBlock) {
                    const std::size_t e = std::min(p.nv, b + kBlock);
                    qn.assign(4 * (e - b), 0);
                    for (std::size_t v = b; v < e; ++v)
                        for (int a = 0; a < 3; ++a) qn[4 * (v - b) + std::size_t(a)] = q8(normals[v][a]);
                    out.write(reinterpret_cast<const char*>(qn.data()), std::streamsize(4 * (e - b)));
                }
            } else {
                out.write(reinterpret_cast<const char*>(mesh.positions.data()), std::streamsize(p.pbytes));
                if (progress) progress(double(p.offset + p.pbytes) / bin_total);
                out.write(reinterpret_cast<const char*>(normals.data()), std::streamsize(p.nbytes));
            }
            if (progress) progress(double(p.offset + p.pbytes + p.nbytes) / bin_total);
            out.write(reinterpret_cast<const char*>(mesh.indices.data()), std::streamsize(p.ibytes));
            if (progress) progress(double(p.offset + p.pbytes + p.nbytes + p.ibytes) / bin_total);
        }
    });
}

}  // namespace vkiso::io
