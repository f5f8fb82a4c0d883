// NRRD (https://teem.sourceforge.net/nrrd/format.html), NRRD0001-0005, 3-D
// scalar volumes. Supported: attached (.nrrd) or single detached data files
// (.nhdr `data file:`), `raw` and `gzip` encodings, `endian`, `line skip`,
// `byte skip` (-1 for raw), `spacings`, `space`/`space dimension`,
// `space directions` and `space origin`. Refused with a message: other
// encodings (ascii, hex, bzip2), multi-file data (LIST, patterns), dimensions
// other than 3 and 4, 64-bit integers and blocks.
//
// Time series (issue 28): `dimension: 4` with one axis that is not spatial
// (its space direction `none`, or only a time step in a `...-time` space, or,
// without space directions, a kind other than domain/space): the other three
// axes are the grid, that axis the volume index. Wherever it lies (last: the
// volumes one after another; first: interleaved, as vector data), one
// volume's samples are gathered, a z-plane at a time.
//
// World coordinates: `space directions` and `space origin` in the file's
// `space`, turned into RAS (world_frame.hpp); else `spacings` with origin 0.
#include <io/file_bytes.hpp>
#include "header_text.hpp"
#include "volume_formats.hpp"
#include "world_frame.hpp"

#include <algorithm>
#include <cstring>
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

// Where volume `frame` of a 4-D file lies: its non-spatial axis, of `frames` entries.
struct SeriesAxis {
    std::size_t axis = 3, frames = 1, frame = 0;
    std::size_t byte_skip = 0;  // -1 (raw only) is given as SIZE_MAX
    bool gzip = false;
};

// Volume `s.frame` of a 4-D file's samples `data` (after any line skip;
// byte skip still to come), its planes `planes`. With the volumes one after
// another (the time axis last), a volume is a 3-D file's samples at an
// offset; else each file z-plane holds that plane of every volume, and the
// volume's samples are picked out of it, a plane at a time.
Volume frame_of_series(std::string_view data, const SampleLayout& layout, const SeriesAxis& s, const PlaneSpan* planes,
                       const std::string& name, const std::string& data_name, const MappedFile* holder,
                       const ProgressFn& progress) {
    const std::size_t size = stored_size(layout.type), nx = layout.dims[0], ny = layout.dims[1];
    const std::size_t plane = nx * ny * size, frame_bytes = plane * layout.dims[2];  // checked_extent checked these
    std::size_t all;
    if (__builtin_mul_overflow(frame_bytes, s.frames, &all)) throw Error(name + ": the NRRD data size overflows");
    const PlaneSpan span = stored_planes(layout, planes, name);
    // A block: one file z-plane of the volume's, and beside it (interleaved) those of the others.
    const bool last_axis = s.axis == 3;
    const std::size_t block = last_axis ? plane : plane * s.frames, base = last_axis ? s.frame * frame_bytes : 0;
    // Strides, in samples, of x, y and the volume index within a block.
    const std::size_t T = s.frames;
    const std::size_t sx = s.axis == 0 ? T : 1, sy = s.axis == 0 ? T * nx : s.axis == 1 ? nx * T : nx;
    const std::size_t st = last_axis ? 0 : s.axis == 0 ? 1 : s.axis == 1 ? nx : nx * ny;
    std::string out((span.end - span.begin) * plane, '\0');
    auto pick = [&](const char* from, std::size_t k) {  // block `from` holds file plane span.begin + k
        char* to = out.data() + k * plane;
        if (sx == 1 && sy == nx) return void(std::memcpy(to, from + s.frame * st * size, plane));
        for (std::size_t y = 0; y < ny; ++y)
            for (std::size_t x = 0; x < nx; ++x)
                std::memcpy(to + (y * nx + x) * size, from + (x * sx + y * sy + s.frame * st) * size, size);
    };
    SampleLayout part = layout;  // the planes `out` holds, as a grid of their own
    part.dims[2] = span.end - span.begin;
    if (!s.gzip) {
        if (s.byte_skip == SIZE_MAX) {  // the data is the last bytes of the file
            if (data.size() < all) require_data_size(data.size(), all, data_name);
            data = data.substr(data.size() - all);
        } else {
            if (s.byte_skip > data.size())
                throw Error(data_name + ": truncated: shorter than NRRD byte skip " + std::to_string(s.byte_skip));
            data.remove_prefix(s.byte_skip);
        }
        require_data_size(data.size(), all, data_name);
        if (last_axis) return place_samples(data.substr(base, frame_bytes), layout, planes, name, progress, holder);
        std::string piece(block, '\0');
        for (std::size_t k = span.begin; k < span.end; ++k) {
            const std::string_view from = data.substr(k * block, block);
            if (holder && holder->holds(from)) holder->read(from, piece.data(), data_name);
            else std::memcpy(piece.data(), from.data(), block);
            pick(piece.data(), k - span.begin);
            if (progress) progress(0.5 * double(k + 1 - span.begin) / double(span.end - span.begin));
        }
        return place_samples(out, part, nullptr, name, {}, nullptr);
    }
    // A gzip stream: inflated up to the last plane needed (on to its end when
    // that is the data's end, to check its size), each block picked as it fills.
    std::string compressed;
    const std::string_view stream = readable(data, holder, compressed, name);
    const std::size_t first = base + span.begin * block, last = base + span.end * block;
    std::string piece;
    piece.reserve(block);
    std::size_t k = 0;
    const std::size_t inflated = inflate_data(stream, data_name, s.byte_skip, all, first, last, last == all,
                                              [&](const char* p, std::size_t n) {
        while (n) {
            const std::size_t take = std::min(n, block - piece.size());
            piece.append(p, take);
            p += take, n -= take;
            if (piece.size() == block) pick(piece.data(), k++), piece.clear();
        }
    }, progress);
    if (inflated < s.byte_skip)
        throw Error(data_name + ": truncated: shorter than NRRD byte skip " + std::to_string(s.byte_skip));
    if (last == all || inflated < s.byte_skip + last) require_data_size(inflated - s.byte_skip, all, data_name);
    return place_samples(out, part, nullptr, name, {}, nullptr);
}

}  // namespace

VolumeFile parse_nrrd(std::string_view bytes, const std::string& name, const std::filesystem::path& dir,
                      const ProgressFn& progress, const PlaneSpan* planes, const MappedFile* mapped,
                      FrameChoice frame) {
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
    const long long dimension = parse_integer(required("dimension"), name, "dimension");
    if (dimension != 3 && dimension != 4)
        throw Error(name + ": NRRD dimension is " + required("dimension") +
                    "; only 3-D volumes (and 4-D time series) are supported");
    const std::size_t nd = std::size_t(dimension);
    const auto size_words = words(required("sizes"));
    if (size_words.size() != nd) throw Error(name + ": NRRD sizes must give " + std::to_string(nd) + " numbers");
    std::vector<std::size_t> sizes;
    for (const auto& w : size_words) sizes.push_back(parse_size(w, name, "sizes"));
    // A space "...-time" (RAST, scanner-xyz-time, ...) has a fourth world axis, time.
    std::string space_name;
    bool time_space = false;
    if (const std::string* space = field("space")) {
        space_name = *space;
        const std::string s = lower_case(*space);
        if (s.size() > 5 && s.compare(s.size() - 5, 5, "-time") == 0) space_name.resize(s.size() - 5), time_space = true;
        else if (s.size() == 4 && s[3] == 't') space_name.resize(3), time_space = true;
    }
    const std::size_t space_dim = time_space ? 4 : 3;
    const std::string* directions = field("space directions");
    std::vector<std::optional<std::vector<double>>> steps(nd);  // each axis's space direction
    if (directions) {
        if (const std::string* sd = field("space dimension"); sd && parse_integer(*sd, name, "space dimension") != long(space_dim))
            throw Error(name + ": NRRD space dimension is " + *sd + "; only 3 is supported (4 with a '-time' space)");
        const auto v = vectors(*directions);
        if (v.size() != nd) throw Error(name + ": NRRD space directions must give " + std::to_string(nd) + " vectors");
        for (std::size_t a = 0; a < nd; ++a)
            if (v[a] != "none") steps[a] = parse_doubles(v[a], space_dim, name, "space directions");
    }
    // The axis that is not spatial, of a 4-D file.
    std::optional<std::size_t> time_axis;
    if (nd == 4) {
        std::vector<std::size_t> found;
        if (directions) {
            for (std::size_t a = 0; a < nd; ++a)
                if (!steps[a] || (space_dim == 4 && (*steps[a])[0] == 0 && (*steps[a])[1] == 0 && (*steps[a])[2] == 0))
                    found.push_back(a);
        } else if (const std::string* kinds = field("kinds")) {
            const auto k = words(*kinds);
            if (k.size() != nd) throw Error(name + ": NRRD kinds must give " + std::to_string(nd) + " words");
            for (std::size_t a = 0; a < nd; ++a)
                if (const std::string kind = lower_case(k[a]); kind != "domain" && kind != "space") found.push_back(a);
        } else {
            throw Error(name + ": NRRD dimension 4 with neither 'space directions' nor 'kinds' to say which axis is "
                        "not spatial (a time series needs one)");
        }
        if (found.size() != 1)
            throw Error(name + ": NRRD dimension 4 needs exactly one axis that is not spatial (space direction "
                        "'none', or a kind other than domain/space); this file has " + std::to_string(found.size()));
        time_axis = found[0];
    }
    std::array<std::size_t, 3> spatial{};  // the grid's x, y, z: the file's axes but the time axis
    for (std::size_t a = 0, n = 0; a < nd; ++a)
        if (a != time_axis) spatial[n++] = a;
    const std::array<std::size_t, 3> dims = {sizes[spatial[0]], sizes[spatial[1]], sizes[spatial[2]]};
    const std::size_t frames = time_axis ? sizes[*time_axis] : 1;
    if (frames == 0) throw Error(name + ": NRRD sizes: the time axis has 0 volumes");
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
    if (directions) {
        for (int a = 0; a < 3; ++a) {
            const auto& d = steps[spatial[a]];
            if (!d) throw Error(name + ": NRRD space direction of axis " + "xyz"[a] + " is 'none'");
            if (space_dim == 4 && (*d)[3] != 0)
                throw Error(name + ": NRRD space direction of axis " + "xyz"[a] + " steps in time");
            axes[a] = {(*d)[0], (*d)[1], (*d)[2]};
        }
        if (const std::string* o = field("space origin")) {
            const auto p = parse_doubles(*o, space_dim, name, "space origin");
            origin = {p[0], p[1], p[2]};
        }
        const std::string* space = field("space");
        std::string note;
        if (space) {
            const std::array<double, 3> signs = ras_signs(space_name, name, note);
            for (int w = 0; w < 3; ++w) {
                for (auto& axis : axes) axis[w] *= signs[w];
                origin[w] *= signs[w];
            }
        } else {
            note = " (no space given: taken as RAS)";
        }
        source = "space directions" + (space ? " (" + *space + ")" : std::string()) + note;
    } else if (const std::string* spacings = field("spacings")) {
        const auto w = words(*spacings);
        if (w.size() != nd) throw Error(name + ": NRRD spacings must give " + std::to_string(nd) + " numbers");
        for (int a = 0; a < 3; ++a) axes[a][a] = parse_doubles(w[spatial[a]], 1, name, "spacings")[0];
        source = "spacings, origin 0";
        frame_field = {name, "spacings", "spacing"};
    } else {
        for (int a = 0; a < 3; ++a) axes[a][a] = 1.0;
        source = "no spacing given: 1, origin 0";
    }
    const SampleLayout layout{dims, *type, big_endian, {}, world_frame(axes, origin, frame_field)};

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
    const std::size_t t = pick_frame(frames, frame, planes, name);
    if (gzip && header_only(planes))
        return volume_file(place_samples({}, layout, planes, name, {}), layout, "NRRD", source, gzip, frames);
    if (frames > 1) {
        if (gzip && byte_skip < 0) throw Error(name + ": NRRD byte skip -1 is only allowed with raw encoding");
        Volume volume = frame_of_series(data, layout, {*time_axis, frames, t, std::size_t(byte_skip), gzip}, planes,
                                        name, data_name, detached ? &detached->file : mapped, progress);
        if (progress) progress(1.0);
        return volume_file(std::move(volume), layout, "NRRD", source, gzip, frames);
    }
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
