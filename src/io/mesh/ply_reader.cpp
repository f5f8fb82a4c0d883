// PLY in (Turk's format): the binary files vkiso writes (SPEC §7), other
// binary PLY and ASCII PLY, for measuring and comparing meshes made anywhere.
#include <io/file_bytes.hpp>
#include "mesh_readers.hpp"

#include <bit>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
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

// The header's counts are claims: every allocation and loop is sized from
// what the bytes left can hold (at least one byte per binary value, two
// characters per ASCII value), so a short file that claims billions of
// elements or list entries is refused at once, not after gigabytes.
// A count as a short word: 4000000000, 1e+300.
std::string shown(double v) {
    char text[32];
    std::snprintf(text, sizeof text, "%.15g", v);
    return text;
}

class Reader {
public:
    Reader(std::string_view bytes, const std::string& name) : path_(name), bytes_(bytes) {}

    Mesh read() {
        parse_header();
        Mesh mesh;
        for (const Element& e : elements_) {
            if (e.name == "vertex") read_vertices(e, mesh);
            else if (e.name == "face") read_faces(e, mesh);
            else if (check_count(e, -1) > 0)  // records of no properties take no bytes: nothing to skip
                for (std::size_t i = 0; i < e.count; ++i) for (const Property& p : e.properties) skip(p);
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
                std::string count;
                in >> e.name >> count;
                if (!in) fail("bad element line '" + line + "'");
                std::uint64_t n = 0;
                const auto [end, ec] = std::from_chars(count.data(), count.data() + count.size(), n);
                if (!count.empty() && count[0] == '-') fail("element '" + e.name + "' has a negative count " + count);
                if (ec == std::errc::result_out_of_range) fail("element '" + e.name + "' count " + count + " is too large");
                if (ec != std::errc() || end != count.data() + count.size()) fail("bad element line '" + line + "'");
                e.count = std::size_t(n);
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

    // How many values of `per_value` bytes (binary) the rest of the file can
    // hold at most; ASCII values take 2 characters ("0 "), the last maybe 1.
    std::size_t room(std::size_t per_value) const {
        const std::size_t left = bytes_.size() - pos_;
        return format_ == Format::ascii ? (left + 1) / 2 : left / per_value;
    }

    // The fewest bytes (binary) or values (ASCII) one record of `e` takes:
    // scalars, list counts, and `min_entries` entries of list `list` (-1: none).
    std::size_t min_record(const Element& e, int list, std::size_t min_entries) const {
        std::size_t n = 0;
        for (std::size_t i = 0; i < e.properties.size(); ++i) {
            const Property& p = e.properties[i];
            const bool ascii = format_ == Format::ascii;
            n += ascii ? 1 : size_of(p.list ? p.count_type : p.type);
            if (int(i) == list) n += min_entries * (ascii ? 1 : size_of(p.type));
        }
        return n;
    }

    // Refuses a count the rest of the file cannot hold; returns the record's
    // minimum size (0 when a record takes no bytes at all).
    std::size_t check_count(const Element& e, int list, std::size_t min_entries = 0) const {
        const std::size_t per = min_record(e, list, min_entries);
        if (per == 0) return 0;
        const std::size_t most = format_ == Format::ascii ? room(1) / per : room(per);
        if (e.count > most)
            fail("truncated: the header claims " + std::to_string(e.count) + " " + e.name + " elements but the " +
                 std::to_string(bytes_.size() - pos_) + " bytes left hold at most " + std::to_string(most));
        return per;
    }

    std::size_t list_count(const Property& p) {
        const double n = value(p.count_type);
        if (!(n >= 0) || n != std::floor(n)) fail("a list has a bad length");
        if (n > double(room(size_of(p.type))))
            fail("truncated: a list claims " + shown(n) + " entries but only " +
                 std::to_string(bytes_.size() - pos_) + " bytes are left");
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
        check_count(e, -1);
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
        check_count(e, list, 3);  // a face has at least 3 vertices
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
    std::string_view bytes_;
    std::size_t pos_ = 0;
    Format format_ = Format::none;
    std::vector<Element> elements_;
    bool have_vertices_ = false;
};

}  // namespace

Mesh parse_ply(std::string_view bytes, const std::string& name) { return Reader(bytes, name).read(); }

Mesh read_ply(const std::filesystem::path& path) {
    const std::string bytes = read_file(path);  // refuses a file larger than memory
    return parse_ply(bytes, path.string());
}

}  // namespace vkiso::io
