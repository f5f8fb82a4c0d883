#include "objects.hpp"

#include <core/sizes.hpp>

#include <glm/geometric.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <set>

namespace vkiso::objects {

namespace {

struct Definition {
    const char* id;
    std::map<std::string, double> defaults;
};

// The paper's parameters, except the torus: its printed c = 20, a = 42 makes
// a self-intersecting torus far larger than the grid, so the default is the
// ring torus c = 20, a = 8, which fits the 64^3 grid (docs/study.md, "Where we
// differ from the paper").
const std::vector<Definition>& definitions() {
    static const std::vector<Definition> defs = {
        {"sphere", {{"r", 25.0}}},
        {"noisedsph", {{"r", 25.0}, {"noise", 10.0}, {"seed", 1.0}}},
        {"cube", {{"a", 42.0}, {"b", 42.0}, {"c", 42.0}}},
        {"csph", {{"a", 42.0}, {"b", 42.0}, {"c", 42.0}, {"r", 25.0}}},
        {"torus", {{"c", 20.0}, {"a", 8.0}}},
        {"sombrero", {{"a", 12.0}, {"b", 0.25}, {"c", 3.0}}},
    };
    return defs;
}

// Signed Euclidean distance to an axis-aligned box of half-sizes h: exact at
// faces, edges and corners.
double box_distance(const glm::dvec3& p, const glm::dvec3& h) {
    const glm::dvec3 q = glm::abs(p) - h;
    const glm::dvec3 outside = glm::max(q, glm::dvec3(0.0));
    return glm::length(outside) + std::min(std::max(q.x, std::max(q.y, q.z)), 0.0);
}

// splitmix64: a well-mixed 64-bit hash, so each sample's noise depends only on
// (seed, index), never on the order samples are visited in.
std::uint64_t splitmix64(std::uint64_t x) {
    x += 0x9e3779b97f4a7c15ull;
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
    return x ^ (x >> 31);
}

double parse_number(std::string_view text, const std::string& what) {
    double v = 0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
    if (ec != std::errc() || end != text.data() + text.size() || !std::isfinite(v))
        throw Error(what + ": '" + std::string(text) + "' is not a finite number");
    return v;
}

// %g: a field of 1e300 in one short word.
std::string shown(double v) {
    char text[32];
    std::snprintf(text, sizeof text, "%g", v);
    return text;
}

// An object's field with its parameters looked up once, not per sample.
struct Field {
    enum class Kind { sphere, cube, csph, torus, sombrero } kind;
    double r = 0, a = 0, c = 0;
    glm::dvec3 half{0.0};  // cube, csph: the box's half extents
    double b = 0;

    explicit Field(const Object& o) {
        if (o.id == "sphere" || o.id == "noisedsph") kind = Kind::sphere, r = o.param("r");
        else if (o.id == "cube") kind = Kind::cube, half = 0.5 * glm::dvec3(o.param("a"), o.param("b"), o.param("c"));
        else if (o.id == "csph")
            kind = Kind::csph, half = 0.5 * glm::dvec3(o.param("a"), o.param("b"), o.param("c")), r = o.param("r");
        else if (o.id == "torus") kind = Kind::torus, c = o.param("c"), a = o.param("a");
        else if (o.id == "sombrero") kind = Kind::sombrero, a = o.param("a"), b = o.param("b"), c = o.param("c");
        else throw Error("unknown object '" + o.id + "'");
    }

    double operator()(const glm::dvec3& p) const {
        switch (kind) {
        case Kind::sphere: return glm::length(p) - r;
        case Kind::cube: return box_distance(p, half);
        case Kind::csph: return std::max(box_distance(p, half), r - glm::length(p));
        case Kind::torus: {
            const double ring = c - std::sqrt(p.x * p.x + p.y * p.y);
            return std::sqrt(ring * ring + p.z * p.z) - a;
        }
        case Kind::sombrero: {
            const double rr = p.x * p.x + p.z * p.z;
            return p.y - a * std::cos(b * rr) / (c + rr);
        }
        }
        return 0.0;  // unreachable: every Kind is handled
    }
};

}  // namespace

const std::vector<std::string>& object_ids() {
    static const std::vector<std::string> ids = [] {
        std::vector<std::string> v;
        for (const auto& d : definitions()) v.push_back(d.id);
        return v;
    }();
    return ids;
}

double Object::field(const glm::dvec3& p) const { return Field(*this)(p); }

Object parse_object(std::string_view spec) {
    const std::size_t colon = spec.find(':');
    const std::string id(spec.substr(0, colon));
    const auto def = std::find_if(definitions().begin(), definitions().end(),
                                  [&](const Definition& d) { return id == d.id; });
    if (def == definitions().end())
        throw Error("unknown object '" + id + "'; expected sphere, noisedsph, cube, csph, torus or sombrero");
    Object object{id, def->defaults};
    bool abc_given = false, b_or_c_given = false;
    std::set<std::string> given;  // a key given twice is refused, as the command line refuses a repeated flag
    if (colon != std::string_view::npos) {
        // Every piece between commas is an item, so "r=1," and "sphere:" are
        // refused rather than read as fewer parameters.
        std::string_view rest = spec.substr(colon + 1);
        for (bool more = true; more;) {
            const std::size_t comma = rest.find(',');
            const std::string_view item = rest.substr(0, comma);
            more = comma != std::string_view::npos;
            rest = more ? rest.substr(comma + 1) : std::string_view();
            const std::size_t eq = item.find('=');
            if (eq == std::string_view::npos)
                throw Error("object '" + id + "': parameter '" + std::string(item) + "' is not key=value");
            const std::string key(item.substr(0, eq));
            if (!object.params.count(key)) {
                std::string keys;
                for (const auto& [k, unused] : def->defaults) keys += (keys.empty() ? "" : ", ") + k;
                throw Error("object '" + id + "' has no parameter '" + key + "'; it takes " + keys);
            }
            if (!given.insert(key).second) throw Error("object '" + id + "': parameter " + key + " is given twice");
            object.params[key] = parse_number(item.substr(eq + 1), "object '" + id + "' parameter " + key);
            if (key == "a") abc_given = true;
            if (key == "b" || key == "c") b_or_c_given = true;
        }
    }
    // `a` alone sets all three sides of a cube.
    if ((id == "cube" || id == "csph") && abc_given && !b_or_c_given)
        object.params["b"] = object.params["c"] = object.params["a"];
    for (const auto& [key, value] : object.params)
        if (key != "seed" && key != "noise" && !(value > 0.0) && !(id == "sombrero" && key == "a"))
            throw Error("object '" + id + "' parameter " + key + " must be positive");
    if (id == "noisedsph" && object.params["noise"] < 0.0)
        throw Error("object 'noisedsph' parameter noise must not be negative");
    return object;
}

Volume sample_object(const Object& object, std::array<std::size_t, 3> dims) {
    return sample_object_planes(object, dims, 0, dims[2]);
}

Volume sample_object_planes(const Object& object, std::array<std::size_t, 3> dims, std::size_t k_begin, std::size_t k_end) {
    const std::string grid = "grid " + std::to_string(dims[0]) + "x" + std::to_string(dims[1]) + "x" + std::to_string(dims[2]);
    if (!(k_begin < k_end && k_end <= dims[2]))
        throw Error("planes [" + std::to_string(k_begin) + ", " + std::to_string(k_end) + ") are not a range of the " + grid);
    Volume v;
    v.nx = dims[0];
    v.ny = dims[1];
    v.nz = k_end - k_begin;
    // The grid's sizes first (every axis of 2 samples or more), then the
    // planes' memory as an extraction holds them (sampling is for
    // extracting); a slab of one plane is the grid's too.
    checked_sample_count(dims, grid);
    require_memory(checked_mul(v.nx * v.ny * v.nz, sizeof(float) + 2 * sizeof(std::uint32_t), grid, "the extraction's memory"),
                   grid, "extracting it");
    v.samples.resize(v.size());
    const glm::dvec3 centre(0.5 * double(dims[0] - 1), 0.5 * double(dims[1] - 1), 0.5 * double(dims[2] - 1));
    const Field field(object);
    const bool noised = object.id == "noisedsph";
    const double amplitude = noised ? object.param("noise") / 100.0 * object.param("r") : 0.0;
    const std::uint64_t seed = noised ? std::uint64_t(std::llround(object.param("seed"))) : 0;
    for (std::size_t k = k_begin; k < k_end; ++k)
        for (std::size_t j = 0; j < v.ny; ++j)
            for (std::size_t i = 0; i < v.nx; ++i) {
                double f = field(glm::dvec3(double(i), double(j), double(k)) - centre);
                if (noised) {
                    // Uniform in [-amplitude, amplitude], from the top 53 bits;
                    // the index is the whole grid's, so a slab's noise is the grid's.
                    const std::uint64_t index = i + dims[0] * (j + dims[1] * k);
                    const std::uint64_t h = splitmix64(seed * 0x100000001b3ull ^ splitmix64(index));
                    f += amplitude * (2.0 * (double(h >> 11) * 0x1.0p-53) - 1.0);
                }
                // Beyond float's range the cast is undefined; Volume::validate
                // would refuse the sample anyway.
                if (!(std::abs(f) <= double(kMaxSample)))
                    throw Error("object '" + object.id + "' on the " + grid + ": its field is " + shown(f) +
                                " at sample (" + std::to_string(i) + ", " + std::to_string(j) + ", " +
                                std::to_string(k) + "), beyond the +-2^124 samples are limited to");
                v.samples[v.index(i, j, k - k_begin)] = float(f);
            }
    return v;
}

std::array<std::size_t, 3> parse_grid(std::string_view text) {
    std::array<std::size_t, 3> dims{};
    std::vector<std::string_view> parts;
    for (std::size_t start = 0;;) {
        const std::size_t comma = text.find(',', start);
        parts.push_back(text.substr(start, comma - start));
        if (comma == std::string_view::npos) break;
        start = comma + 1;
    }
    if (parts.size() != 1 && parts.size() != 3)
        throw Error("grid '" + std::string(text) + "': expected N or NX,NY,NZ");
    for (std::size_t a = 0; a < 3; ++a) {
        const std::string_view p = parts[parts.size() == 1 ? 0 : a];
        std::size_t n = 0;
        const auto [end, ec] = std::from_chars(p.data(), p.data() + p.size(), n);
        if (ec == std::errc::result_out_of_range)
            throw Error("grid '" + std::string(text) + "': '" + std::string(p) + "' is too large");
        if (ec != std::errc() || end != p.data() + p.size())
            throw Error("grid '" + std::string(text) + "': '" + std::string(p) + "' is not a whole number");
        if (n < 2) throw Error("grid '" + std::string(text) + "': every axis needs at least 2 samples");
        dims[a] = n;
    }
    return dims;
}

}  // namespace vkiso::objects
