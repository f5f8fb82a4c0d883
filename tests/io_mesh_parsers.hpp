// The tests' own readers of the mesh files vkiso writes (binary PLY, OBJ,
// binary STL, GLB), written from the format documents, so each writer is
// checked by code that shares nothing with it.
#pragma once

#include <vkiso/vkiso.hpp>

#include <nlohmann/json.hpp>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace vkiso::test {

inline std::string slurp(const std::filesystem::path& p) {
    std::ifstream f(p, std::ios::binary);
    std::stringstream s;
    s << f.rdbuf();
    return s.str();
}

template <typename T>
T take(const std::string& b, std::size_t& at) {
    if (at + sizeof(T) > b.size()) throw std::runtime_error("file too short");
    T v;
    std::memcpy(&v, b.data() + at, sizeof(T));
    at += sizeof(T);
    return v;
}

// Binary little-endian PLY with float x y z nx ny nz and uchar/uint faces.
inline Mesh parse_ply(const std::filesystem::path& p) {
    const std::string b = slurp(p);
    const std::size_t end = b.find("end_header\n");
    if (b.rfind("ply\nformat binary_little_endian 1.0\n", 0) != 0 || end == std::string::npos)
        throw std::runtime_error("not a binary little-endian PLY");
    std::istringstream header(b.substr(0, end));
    std::string line;
    std::size_t nv = 0, nf = 0;
    std::vector<std::string> props;
    while (std::getline(header, line)) {
        std::istringstream w(line);
        std::string a, c, d;
        w >> a >> c >> d;
        if (a == "element" && c == "vertex") nv = std::stoul(d);
        if (a == "element" && c == "face") nf = std::stoul(d);
        if (a == "property" && c == "float") props.push_back(d);
        if (a == "property" && c == "list" && d != "uchar") throw std::runtime_error("face list count is not uchar");
    }
    if (props != std::vector<std::string>{"x", "y", "z", "nx", "ny", "nz"}) throw std::runtime_error("vertex layout");
    std::size_t at = end + 11;
    Mesh m;
    for (std::size_t v = 0; v < nv; ++v) {
        float f[6];
        for (float& x : f) x = take<float>(b, at);
        m.positions.push_back({f[0], f[1], f[2]});
        m.normals.push_back({f[3], f[4], f[5]});
    }
    for (std::size_t t = 0; t < nf; ++t) {
        if (take<std::uint8_t>(b, at) != 3) throw std::runtime_error("face is not a triangle");
        for (int c = 0; c < 3; ++c) m.indices.push_back(take<std::uint32_t>(b, at));
    }
    if (at != b.size()) throw std::runtime_error("bytes after the last face");
    return m;
}

// OBJ with v, vn and f a//a b//b c//c lines.
inline Mesh parse_obj(const std::filesystem::path& p) {
    std::ifstream f(p);
    Mesh m;
    std::string line;
    while (std::getline(f, line)) {
        std::istringstream w(line);
        std::string tag;
        w >> tag;
        if (tag == "v" || tag == "vn") {
            glm::vec3 v;
            std::string x, y, z;
            w >> x >> y >> z;
            v = {std::stof(x), std::stof(y), std::stof(z)};
            (tag == "v" ? m.positions : m.normals).push_back(v);
        } else if (tag == "f") {
            std::string corner;
            int n = 0;
            while (w >> corner) {
                const auto slash = corner.find("//");
                const unsigned long vi = std::stoul(corner.substr(0, slash)), ni = std::stoul(corner.substr(slash + 2));
                if (vi != ni || vi == 0) throw std::runtime_error("OBJ face corner " + corner);
                m.indices.push_back(std::uint32_t(vi - 1));
                ++n;
            }
            if (n != 3) throw std::runtime_error("OBJ face is not a triangle");
        } else if (!tag.empty() && tag[0] != '#') {
            throw std::runtime_error("OBJ line " + line);
        }
    }
    return m;
}

// Binary STL: triangles as corner triplets (unindexed) and facet normals.
struct Stl {
    std::vector<glm::vec3> corners, normals;
    std::string header;
};

inline Stl parse_stl(const std::filesystem::path& p) {
    const std::string b = slurp(p);
    std::size_t at = 80;
    const std::uint32_t n = take<std::uint32_t>(b, at);
    if (b.size() != 84 + 50 * std::size_t(n)) throw std::runtime_error("STL size disagrees with its count");
    Stl s;
    s.header = b.substr(0, 80);
    for (std::uint32_t t = 0; t < n; ++t) {
        float f[12];
        for (float& x : f) x = take<float>(b, at);
        s.normals.push_back({f[0], f[1], f[2]});
        for (int c = 0; c < 3; ++c) s.corners.push_back({f[3 + 3 * c], f[4 + 3 * c], f[5 + 3 * c]});
        if (take<std::uint16_t>(b, at) != 0) throw std::runtime_error("STL attribute word is not zero");
    }
    return s;
}

// A GLB's JSON chunk and BIN chunk.
struct Glb {
    nlohmann::json json;
    std::string bin;
};

inline Glb parse_glb(const std::filesystem::path& p) {
    const std::string b = slurp(p);
    std::size_t at = 0;
    if (take<std::uint32_t>(b, at) != 0x46546C67 || take<std::uint32_t>(b, at) != 2) throw std::runtime_error("GLB magic");
    if (take<std::uint32_t>(b, at) != b.size()) throw std::runtime_error("GLB length");
    Glb g;
    while (at < b.size()) {
        const std::uint32_t len = take<std::uint32_t>(b, at), type = take<std::uint32_t>(b, at);
        if (len % 4 || at + len > b.size()) throw std::runtime_error("GLB chunk");
        if (type == 0x4E4F534A) g.json = nlohmann::json::parse(b.substr(at, len));
        if (type == 0x004E4942) g.bin = b.substr(at, len);
        at += len;
    }
    return g;
}

}  // namespace vkiso::test
