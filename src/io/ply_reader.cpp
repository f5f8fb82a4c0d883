// PLY in (Turk's format): the binary files vkiso writes (SPEC §7), other
// binary PLY and ASCII PLY, for measuring and comparing meshes made anywhere.
#include "mesh_readers.hpp"

#include <bit>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace vkiso::io {

namespace {

enum class Type { i8, u8, i16, u16, i32, u32, f32, f64 };

struct Property {
    std::string name;
    Type type = Type::f32;
    bool list = false;
    Type count_type = Type::u8;
};

struct Element {
    std::string name;
    std::size_t count = 0;
    std::vector<Property> properties;
};

std::size_t size_of(Type t) {
    switch (t) {
        case Type::i8: case Type::u8: return 1;
        case Type::i16: case Type::u16: return 2;
        case Type::i32: case Type::u32: case Type::f32: return 4;
        case Type::f64: return 8;
    }
    return 0;
}

class Reader {
public:
    Reader(const std::filesystem::path& path) : path_(path.string()) {
        std::ifstream f(path, std::ios::binary);
        if (!f) throw Error(path_ + ": cannot open the file");
        bytes_.assign(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
    }

    Mesh read() {
        parse_header();
        Mesh mesh;
        for (const Element& e : elements_) {
            if (e.name == "vertex") read_vertices(e, mesh);
            else if (e.name == "face") read_faces(e, mesh);
            else for (std::size_t i = 0; i < e.count; ++i) for (const Property& p : e.properties) skip(p);
        }
        if (!have_vertices_) throw Error(path_ + ": the PLY has no vertex element");
        for (std::uint32_t v : mesh.indices)
            if (v >= mesh.vertex_count())
                throw Error(path_ + ": face index " + std::to_string(v) + " is out of range (" +
                            std::to_string(mesh.vertex_count()) + " vertices)");
        return mesh;
    }

private:
    [[noreturn]] void fail(const std::string& what) const { throw Error(path_ + ": " + what); }

    std::string header_line() {
        const std::size_t end = std::string_view(bytes_.data(), bytes_.size()).find('\n', pos_);
        if (end == std::string_view::npos) fail("the PLY header has no end_header line");
        std::string line(bytes_.data() + pos_, end - pos_);
        pos_ = end + 1;
        if (!line.empty() && line.back() == '\r') line.pop_back();
        return line;
    }

    Type parse_type(const std::string& t) const {
        if (t == "char" || t == "int8") return Type::i8;
        if (t == "uchar" || t == "uint8") return Type::u8;
        if (t == "short" || t == "int16") return Type::i16;
        if (t == "ushort" || t == "uint16") return Type::u16;
        if (t == "int" || t == "int32") return Type::i32;
        if (t == "uint" || t == "uint32") return Type::u32;
        if (t == "float" || t == "float32") return Type::f32;
        if (t == "double" || t == "float64") return Type::f64;
        fail("unknown PLY property type '" + t + "'");
    }

    void parse_header() {
        if (header_line() != "ply") fail("not a PLY file (it does not start with 'ply')");
        for (;;) {
            const std::string line = header_line();
            std::istringstream in(line);
            std::string word;
            in >> word;
            if (word == "end_header") break;
            if (word == "comment" || word == "obj_info" || word.empty()) continue;
            if (word == "format") {
                std::string f;
                in >> f;
                if (f == "ascii") format_ = Format::ascii;
                else if (f == "binary_little_endian") format_ = Format::little;
                else if (f == "binary_big_endian") format_ = Format::big;
                else fail("unknown PLY format '" + f + "'");
            } else if (word == "element") {
                Element e;
                long long count = -1;
                in >> e.name >> count;
                if (!in || count < 0) fail("bad element line '" + line + "'");
                e.count = std::size_t(count);
                elements_.push_back(e);
            } else if (word == "property") {
                if (elements_.empty()) fail("property before any element");
                Property p;
                std::string t;
                in >> t;
                if (t == "list") {
                    std::string ct, it;
                    in >> ct >> it;
                    p.list = true;
                    p.count_type = parse_type(ct);
                    p.type = parse_type(it);
                } else {
                    p.type = parse_type(t);
                }
                in >> p.name;
                if (!in) fail("bad property line '" + line + "'");
                elements_.back().properties.push_back(p);
            } else {
                fail("unexpected PLY header line '" + line + "'");
            }
        }
        if (format_ == Format::none) fail("the PLY header has no format line");
    }

    double value(Type t) {
        if (format_ == Format::ascii) {
            while (pos_ < bytes_.size() && std::isspace(static_cast<unsigned char>(bytes_[pos_]))) ++pos_;
            const std::size_t start = pos_;
            while (pos_ < bytes_.size() && !std::isspace(static_cast<unsigned char>(bytes_[pos_]))) ++pos_;
            if (start == pos_) fail("the file ends early (truncated)");
            const std::string token(bytes_.data() + start, pos_ - start);
            try {
                std::size_t used = 0;
                const double v = std::stod(token, &used);
                if (used != token.size()) throw std::invalid_argument(token);
                return v;
            } catch (const std::exception&) {
                fail("'" + token + "' is not a number");
            }
        }
        const std::size_t n = size_of(t);
        if (pos_ + n > bytes_.size()) fail("the file ends early (truncated)");
        unsigned char b[8];
        std::memcpy(b, bytes_.data() + pos_, n);
        pos_ += n;
        const bool swap = (format_ == Format::big) == (std::endian::native == std::endian::little);
        if (swap)
            for (std::size_t i = 0; i < n / 2; ++i) std::swap(b[i], b[n - 1 - i]);
        switch (t) {
            case Type::i8: { std::int8_t v; std::memcpy(&v, b, 1); return v; }
            case Type::u8: return b[0];
            case Type::i16: { std::int16_t v; std::memcpy(&v, b, 2); return v; }
            case Type::u16: { std::uint16_t v; std::memcpy(&v, b, 2); return v; }
            case Type::i32: { std::int32_t v; std::memcpy(&v, b, 4); return v; }
            case Type::u32: { std::uint32_t v; std::memcpy(&v, b, 4); return v; }
            case Type::f32: { float v; std::memcpy(&v, b, 4); return v; }
            case Type::f64: { double v; std::memcpy(&v, b, 8); return v; }
        }
        return 0;
    }

    std::size_t list_count(const Property& p) {
        const double n = value(p.count_type);
        if (!(n >= 0) || n != std::floor(n)) fail("a list has a bad length");
        return std::size_t(n);
    }

    void skip(const Property& p) {
        const std::size_t n = p.list ? list_count(p) : 1;
        for (std::size_t i = 0; i < n; ++i) value(p.type);
    }

    void read_vertices(const Element& e, Mesh& mesh) {
        have_vertices_ = true;
        int slot[6] = {-1, -1, -1, -1, -1, -1};
        const char* names[6] = {"x", "y", "z", "nx", "ny", "nz"};
        for (std::size_t i = 0; i < e.properties.size(); ++i)
            for (int s = 0; s < 6; ++s)
                if (e.properties[i].name == names[s] && !e.properties[i].list) slot[s] = int(i);
        if (slot[0] < 0 || slot[1] < 0 || slot[2] < 0) fail("the vertex element lacks x, y or z");
        const bool normals = slot[3] >= 0 && slot[4] >= 0 && slot[5] >= 0;
        mesh.positions.resize(e.count);
        mesh.normals.assign(e.count, glm::vec3(0.0f));
        double row[6] = {0, 0, 0, 0, 0, 0};
        for (std::size_t v = 0; v < e.count; ++v) {
            for (std::size_t i = 0; i < e.properties.size(); ++i) {
                const Property& p = e.properties[i];
                if (p.list) { skip(p); continue; }
                const double x = value(p.type);
                for (int s = 0; s < 6; ++s)
                    if (slot[s] == int(i)) row[s] = x;
            }
            for (int s = 0; s < 3; ++s)
                if (!std::isfinite(row[s])) fail("vertex " + std::to_string(v) + " has a coordinate that is not finite");
            mesh.positions[v] = glm::vec3(float(row[0]), float(row[1]), float(row[2]));
            if (normals) mesh.normals[v] = glm::vec3(float(row[3]), float(row[4]), float(row[5]));
        }
    }

    void read_faces(const Element& e, Mesh& mesh) {
        int list = -1;
        for (std::size_t i = 0; i < e.properties.size(); ++i)
            if (e.properties[i].list && (e.properties[i].name == "vertex_indices" || e.properties[i].name == "vertex_index"))
                list = int(i);
        if (list < 0) fail("the face element has no vertex_indices list");
        mesh.indices.reserve(3 * e.count);
        std::vector<std::uint32_t> polygon;
        for (std::size_t f = 0; f < e.count; ++f)
            for (std::size_t i = 0; i < e.properties.size(); ++i) {
                const Property& p = e.properties[i];
                if (int(i) != list) { skip(p); continue; }
                const std::size_t n = list_count(p);
                if (n < 3) fail("face " + std::to_string(f) + " has " + std::to_string(n) + " vertices");
                polygon.clear();
                for (std::size_t k = 0; k < n; ++k) {
                    const double idx = value(p.type);
                    if (!(idx >= 0) || idx != std::floor(idx) || idx > double(UINT32_MAX))
                        fail("face " + std::to_string(f) + " has a bad vertex index");
                    polygon.push_back(std::uint32_t(idx));
                }
                for (std::size_t k = 1; k + 1 < n; ++k) mesh.indices.insert(mesh.indices.end(), {polygon[0], polygon[k], polygon[k + 1]});
            }
    }

    enum class Format { none, ascii, little, big };
    std::string path_;
    std::vector<char> bytes_;
    std::size_t pos_ = 0;
    Format format_ = Format::none;
    std::vector<Element> elements_;
    bool have_vertices_ = false;
};

}  // namespace

Mesh read_ply(const std::filesystem::path& path) { return Reader(path).read(); }

Mesh read_mesh(const std::filesystem::path& path) {
    const std::string ext = path.extension().string();
    if (ext == ".ply" || ext == ".PLY") return read_ply(path);
    throw Error("cannot read '" + path.string() + "': unknown mesh format '" + ext + "' (expected .ply)");
}

}  // namespace vkiso::io
