// NRRD (https://teem.sourceforge.net/nrrd/format.html), NRRD0001-0005, 3-D
// scalar volumes. Supported: attached (.nrrd) or single detached data files
// (.nhdr `data file:`), `raw` and `gzip` encodings, `endian`, `line skip`,
// `byte skip` (-1 for raw), `spacings`, `space`/`space dimension`,
// `space directions` and `space origin`. Refused with a message: other
// encodings (ascii, hex, bzip2), multi-file data (LIST, patterns), dimensions
// other than 3, 64-bit integers and blocks.
//
// World coordinates: `space directions` and `space origin` in the file's
// `space`, turned into RAS (world_frame.hpp); else `spacings` with origin 0.
#include <io/file_bytes.hpp>
#include "header_text.hpp"
#include "volume_formats.hpp"
#include "world_frame.hpp"

#include <map>
#include <optional>

namespace vkiso::io {

namespace {

std::optional<StoredType> nrrd_type(const std::string& t) {
    static const std::pair<const char*, StoredType> kTypes[] = {
        {"signed char", StoredType::i8},     {"int8", StoredType::i8},
        {"int8_t", StoredType::i8},          {"uchar", StoredType::u8},
        {"unsigned char", StoredType::u8},   {"uint8", StoredType::u8},
        {"uint8_t", StoredType::u8},         {"short", StoredType::i16},
        {"short int", StoredType::i16},      {"signed short", StoredType::i16},
        {"signed short int", StoredType::i16}, {"int16", StoredType::i16},
        {"int16_t", StoredType::i16},        {"ushort", StoredType::u16},
        {"unsigned short", StoredType::u16}, {"unsigned short int", StoredType::u16},
        {"uint16", StoredType::u16},         {"uint16_t", StoredType::u16},
        {"int", StoredType::i32},            {"signed int", StoredType::i32},
        {"int32", StoredType::i32},          {"int32_t", StoredType::i32},
        {"uint", StoredType::u32},           {"unsigned int", StoredType::u32},
        {"uint32", StoredType::u32},         {"uint32_t", StoredType::u32},
        {"float", StoredType::f32},          {"double", StoredType::f64},
    };
    for (const auto& [n, type] : kTypes)
        if (t == n) return type;
    return std::nullopt;
}

// Splits `text` at its first blank line: the header's lines and where the
// attached data begins (npos when there is no blank line).
std::vector<std::string_view> header_lines(std::string_view text, std::size_t& data_start) {
    std::vector<std::string_view> lines;
    std::size_t pos = 0;
    data_start = std::string_view::npos;
    while (pos < text.size()) {
        std::size_t end = text.find('\n', pos);
        const std::size_t next = end == std::string_view::npos ? text.size() : end + 1;
        if (end == std::string_view::npos) end = text.size();
        std::string_view line = text.substr(pos, end - pos);
        if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
        pos = next;
        if (line.empty()) {
            data_start = pos;
            break;
        }
        lines.push_back(line);
    }
    return lines;
}

// A "(x,y,z)" vector or "none".
std::optional<std::array<double, 3>> vector_or_none(std::string_view w, const std::string& name,
                                                    std::string_view field) {
    if (w == "none") return std::nullopt;
    const auto v = parse_doubles(w, 3, name, field);
    return std::array<double, 3>{v[0], v[1], v[2]};
}

// The words of "space directions": vectors "(a,b,c)" may hold spaces inside.
std::vector<std::string> vectors(std::string_view text) {
    std::vector<std::string> out;
    std::string current;
    int depth = 0;
    for (char c : text) {
        if (c == '(') ++depth;
        if (c == ')') --depth;
        if ((c == ' ' || c == '\t') && depth == 0) {
            if (!current.empty()) out.push_back(current), current.clear();
        } else {
            current += c;
        }
    }
    if (!current.empty()) out.push_back(current);
    return out;
}

// The sign that turns each of the space's world axes into RAS's: NRRD's
// named spaces (right-anterior-superior, ..., and their three-letter
// forms; LPI and the other orders of R/L, A/P, S/I letters too). The
// spaces with no anatomy (scanner-xyz, 3D-right-handed, 3D-left-handed)
// are taken as they are; `note` says so.
std::array<double, 3> ras_signs(const std::string& space, const std::string& name, std::string& note) {
    const std::string s = lower_case(space);
    if (s == "scanner-xyz" || s == "3d-right-handed" || s == "3d-left-handed") {
        note = " (no anatomical axes: taken as RAS)";
        return {1, 1, 1};
    }
    std::string code;
    if (s.size() == 3) {
        code = s;
    } else {
        // "left-posterior-superior" -> "lps"
        std::size_t at = 0;
        while (at < s.size()) {
            code += s[at];
            at = s.find('-', at);
            if (at == std::string::npos) break;
            ++at;
        }
    }
    std::array<double, 3> signs{};
    static constexpr const char* kAxes[3] = {"rl", "ap", "si"};
    for (int w = 0; w < 3 && code.size() == 3; ++w) {
        if (code[w] == kAxes[w][0]) signs[w] = 1;
        else if (code[w] == kAxes[w][1]) signs[w] = -1;
    }
    if (signs[0] == 0 || signs[1] == 0 || signs[2] == 0)
        throw Error(name + ": NRRD space '" + space + "' is not one vkiso knows (RAS, LAS, LPS, their long names, "
                    "scanner-xyz, 3D-right-handed, 3D-left-handed)");
    return signs;
}

}  // namespace

VolumeFile parse_nrrd(std::string_view bytes, const std::string& name, const std::filesystem::path& dir,
                      const ProgressFn& progress, const PlaneSpan* planes, const MappedFile* mapped) {
    if (bytes.substr(0, 7) != "NRRD000" || bytes.size() < 8 || bytes[7] < '1' || bytes[7] > '5')
        throw Error(name + ": not a NRRD file (no NRRD0001-NRRD0005 magic)");
    std::size_t data_start = 0;
    std::vector<std::string_view> lines = header_lines(bytes, data_start);
    std::map<std::string, std::string> fields;
    for (std::size_t l = 1; l < lines.size(); ++l) {
        const std::string_view line = lines[l];
        if (line.front() == '#') continue;
        const std::size_t colon = line.find(": ");
        if (line.find(":=") != std::string_view::npos && (colon == std::string_view::npos || line.find(":=") < colon))
            continue;  // key/value pairs are metadata vkiso has no use for
        if (colon == std::string_view::npos)
            throw Error(name + ": NRRD header line " + std::to_string(l + 1) + " is not 'field: value'");
        std::string key = lower_case(line.substr(0, colon));
        if (key == "datafile") key = "data file";
        if (key == "lineskip") key = "line skip";
        if (key == "byteskip") key = "byte skip";
        if (fields.count(key)) throw Error(name + ": NRRD field '" + key + "' is given twice");
        fields[key] = std::string(trim(line.substr(colon + 2)));
    }
    auto field = [&](const std::string& key) -> const std::string* {
        const auto it = fields.find(key);
        return it == fields.end() ? nullptr : &it->second;
    };
    auto required = [&](const std::string& key) -> const std::string& {
        const std::string* v = field(key);
        if (!v) throw Error(name + ": NRRD header has no '" + key + "' field");
        return *v;
    };

    const std::string type_name = lower_case(required("type"));
    const auto type = nrrd_type(type_name);
    if (!type) throw Error(name + ": unsupported NRRD type '" + type_name + "'");
    if (parse_integer(required("dimension"), name, "dimension") != 3)
        throw Error(name + ": NRRD dimension is " + required("dimension") + "; only 3-D volumes are supported");
    const auto size_words = words(required("sizes"));
    if (size_words.size() != 3) throw Error(name + ": NRRD sizes must give 3 numbers");
    const std::array<std::size_t, 3> dims = {parse_size(size_words[0], name, "sizes"),
                                             parse_size(size_words[1], name, "sizes"),
                                             parse_size(size_words[2], name, "sizes")};
    const Extent extent = checked_extent(dims, *type, name, {}, held_planes(planes));

    const std::string encoding = lower_case(required("encoding"));
    const bool gzip = encoding == "gzip" || encoding == "gz";
    if (!gzip && encoding != "raw")
        throw Error(name + ": NRRD encoding '" + encoding + "' is not supported (raw and gzip are)");
    bool big_endian = false;
    if (const std::string* e = field("endian")) {
        const std::string endian = lower_case(*e);
        if (endian != "little" && endian != "big") throw Error(name + ": NRRD endian '" + endian + "' is not little or big");
        big_endian = endian == "big";
    } else if (stored_size(*type) > 1) {
        throw Error(name + ": NRRD header has no 'endian' field, needed for " + type_name + " samples");
    }

    std::array<std::array<double, 3>, 3> axes{};
    std::string source;
    std::array<double, 3> origin{};
    FrameField frame_field{name, "space directions", "vector"};
    if (const std::string* directions = field("space directions")) {
        if (const std::string* sd = field("space dimension"); sd && parse_integer(*sd, name, "space dimension") != 3)
            throw Error(name + ": NRRD space dimension is " + *sd + "; only 3 is supported");
        const auto v = vectors(*directions);
        if (v.size() != 3) throw Error(name + ": NRRD space directions must give 3 vectors");
        for (int a = 0; a < 3; ++a) {
            const auto d = vector_or_none(v[a], name, "space directions");
            if (!d) throw Error(name + ": NRRD space direction of axis " + "xyz"[a] + " is 'none'");
            axes[a] = *d;
        }
        if (const std::string* o = field("space origin")) {
            const auto p = parse_doubles(*o, 3, name, "space origin");
            origin = {p[0], p[1], p[2]};
        }
        const std::string* space = field("space");
        std::string note;
        if (space) {
            const std::array<double, 3> signs = ras_signs(*space, name, note);
            for (int w = 0; w < 3; ++w) {
                for (auto& axis : axes) axis[w] *= signs[w];
                origin[w] *= signs[w];
            }
        } else {
            note = " (no space given: taken as RAS)";
        }
        source = "space directions" + (space ? " (" + *space + ")" : std::string()) + note;
    } else if (const std::string* spacings = field("spacings")) {
        const auto s = parse_doubles(*spacings, 3, name, "spacings");
        for (int a = 0; a < 3; ++a) axes[a][a] = s[a];
        source = "spacings, origin 0";
        frame_field = {name, "spacings", "spacing"};
    } else {
        for (int a = 0; a < 3; ++a) axes[a][a] = 1.0;
        source = "no spacing given: 1, origin 0";
    }
    const SampleLayout layout{dims, *type, big_endian, {}, world_frame(axes, origin, dims, frame_field)};

    // Where the data is: after the blank line, or in a detached file.
    std::optional<DataFile> detached;
    std::string_view data;
    std::string data_name = name;
    if (const std::string* file = field("data file")) {
        if (words(*file).size() != 1 || *file == "LIST")
            throw Error(name + ": NRRD data split over several files is not supported");
        detached.emplace(map_data_file(*file, dir, name));
        data_name = detached->name;
        data = detached->file.bytes();
    } else {
        if (data_start == std::string_view::npos) throw Error(name + ": NRRD header has no data after it (no blank line, no 'data file')");
        data = bytes.substr(data_start);
    }
    if (const std::string* skip = field("line skip")) {
        for (std::size_t n = parse_size(*skip, name, "line skip"); n > 0; --n) {
            const std::size_t nl = data.find('\n');
            if (nl == std::string_view::npos) throw Error(data_name + ": truncated: fewer lines than 'line skip' says");
            data.remove_prefix(nl + 1);
        }
    }
    long long byte_skip = 0;
    if (const std::string* skip = field("byte skip")) byte_skip = parse_integer(*skip, name, "byte skip");
    if (byte_skip < -1) throw Error(name + ": NRRD byte skip " + std::to_string(byte_skip) + " is invalid");
    if (gzip && header_only(planes)) return volume_file(place_samples({}, layout, planes, name, {}), layout, "NRRD", source, gzip);
    std::string inflated;
    if (gzip) {
        if (byte_skip < 0) throw Error(name + ": NRRD byte skip -1 is only allowed with raw encoding");
        std::size_t want;
        if (__builtin_add_overflow(extent.bytes, std::size_t(byte_skip), &want) || want == SIZE_MAX)
            throw Error(name + ": NRRD byte skip plus the data size overflows");
        std::string compressed;
        inflated = inflate(readable(data, detached ? &detached->file : mapped, compressed, name), want + 1, data_name,
                           progress);
        data = inflated;
    }
    if (byte_skip == -1) {
        // The data is the last bytes of the file, whatever precedes it.
        if (data.size() < extent.bytes) require_data_size(data.size(), extent.bytes, data_name);
        data = data.substr(data.size() - extent.bytes);
    } else {
        if (std::size_t(byte_skip) > data.size())
            throw Error(data_name + ": truncated: shorter than NRRD byte skip " + std::to_string(byte_skip));
        data.remove_prefix(std::size_t(byte_skip));
    }
    require_data_size(data.size(), extent.bytes, data_name);
    const MappedFile* holder = gzip ? nullptr : detached ? &detached->file : mapped;  // where `data` lies
    Volume volume = place_samples(data, layout, planes, name, gzip ? ProgressFn{} : progress, holder);
    if (progress) progress(1.0);
    return volume_file(std::move(volume), layout, "NRRD", source, gzip);
}

}  // namespace vkiso::io
