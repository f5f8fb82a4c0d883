// glTF 2.0 binary (https://registry.khronos.org/glTF/specs/2.0/glTF-2.0.html):
// a 12-byte header, a JSON chunk and a BIN chunk, each padded to 4 bytes.
#include <io/atomic_file.hpp>
#include "mesh_writers.hpp"

#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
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
constexpr int kFloat = 5126, kUnsignedInt = 5125;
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

}  // namespace

void write_glb(const Mesh& mesh, const std::filesystem::path& path, const ProgressFn& progress,
               const MeshFileNotes& notes) {
    if (mesh.normals.size() != mesh.positions.size())
        throw Error("cannot write '" + path.string() + "': mesh has a normal count unlike its vertex count");
    for (std::uint32_t i : mesh.indices)
        if (i >= mesh.vertex_count()) throw Error("cannot write '" + path.string() + "': mesh index out of range");
    const std::size_t nv = mesh.vertex_count(), ni = mesh.indices.size();
    const std::size_t vbytes = 12 * nv, ibytes = 4 * ni;
    const std::size_t bin_size = 2 * vbytes + ibytes;  // every part is a multiple of 4 already
    if (bin_size + 4096 > std::numeric_limits<std::uint32_t>::max())
        throw Error("cannot write '" + path.string() + "': the mesh is over glTF binary's 4 GiB limit");

    nlohmann::json gltf = {{"asset", {{"version", "2.0"}, {"generator", "vkiso"}}}, {"scene", 0}};
    if (!notes.space.empty()) gltf["asset"]["extras"] = {{"vkiso", {{"space", notes.space}}}};
    if (nv == 0 || ni == 0) {
        gltf["scenes"] = nlohmann::json::array({nlohmann::json::object()});  // glTF forbids an empty "nodes"
    } else {
        glm::vec3 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
        for (const glm::vec3& p : mesh.positions) lo = glm::min(lo, p), hi = glm::max(hi, p);
        gltf["scenes"] = {{{"nodes", {0}}}};
        gltf["nodes"] = {{{"mesh", 0}}};
        gltf["meshes"] = {{{"primitives",
                            {{{"attributes", {{"POSITION", 0}, {"NORMAL", 1}}}, {"indices", 2}, {"mode", 4}}}}}};
        gltf["buffers"] = {{{"byteLength", bin_size}}};
        gltf["bufferViews"] = {
            {{"buffer", 0}, {"byteOffset", 0}, {"byteLength", vbytes}, {"target", kArrayBuffer}},
            {{"buffer", 0}, {"byteOffset", vbytes}, {"byteLength", vbytes}, {"target", kArrayBuffer}},
            {{"buffer", 0}, {"byteOffset", 2 * vbytes}, {"byteLength", ibytes}, {"target", kElementArrayBuffer}}};
        gltf["accessors"] = {
            {{"bufferView", 0}, {"componentType", kFloat}, {"count", nv}, {"type", "VEC3"},
             {"min", {lo.x, lo.y, lo.z}}, {"max", {hi.x, hi.y, hi.z}}},
            {{"bufferView", 1}, {"componentType", kFloat}, {"count", nv}, {"type", "VEC3"}},
            {{"bufferView", 2}, {"componentType", kUnsignedInt}, {"count", ni}, {"type", "SCALAR"}}};
    }
    std::string json = gltf.dump();
    json.resize((json.size() + 3) / 4 * 4, ' ');  // JSON chunk padding is spaces

    const std::vector<glm::vec3> fixed = unit_normals(mesh);
    const std::vector<glm::vec3>& normals = fixed.empty() ? mesh.normals : fixed;
    write_atomically(path, [&](std::ostream& out) {
        const bool bin = nv != 0 && ni != 0;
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
        out.write(reinterpret_cast<const char*>(mesh.positions.data()), std::streamsize(vbytes));
        if (progress) progress(double(vbytes) / bin_total);
        out.write(reinterpret_cast<const char*>(normals.data()), std::streamsize(vbytes));
        if (progress) progress(double(2 * vbytes) / bin_total);
        out.write(reinterpret_cast<const char*>(mesh.indices.data()), std::streamsize(ibytes));
        if (progress) progress(1.0);
    });
}

}  // namespace vkiso::io
