// MetaImage (ITK's MetaIO, https://itk.org/Wiki/ITK/MetaIO/Documentation),
// 3-D single-channel images: .mha with ElementDataFile = LOCAL, .mhd with one
// separate data file; raw or CompressedData (zlib); either byte order;
// HeaderSize (-1: the data is the file's last bytes).
//
// World coordinates: Offset (or Origin, Position) and ElementSpacing, rotated
// by TransformMatrix (or Rotation, Orientation): its triplets are the index
// axes' directions, as ITK writes them, in ITK's LPS world, which is turned
// into RAS (world_frame.hpp). AnatomicalOrientation describes what the
// matrix already says; `vkiso info` shows it.
#include <io/file_bytes.hpp>
#include "header_text.hpp"
#include "volume_formats.hpp"
#include "world_frame.hpp"

#include <map>
#include <optional>

namespace vkiso::io {

namespace {

std::optional<StoredType> met_type(const std::string& t) {
    static const std::pair<const char*, StoredType> kTypes[] = {
        {"MET_UCHAR", StoredType::u8},  {"MET_CHAR", StoredType::i8},   {"MET_USHORT", StoredType::u16},
        {"MET_SHORT", StoredType::i16}, {"MET_UINT", StoredType::u32},  {"MET_INT", StoredType::i32},
        {"MET_FLOAT", StoredType::f32}, {"MET_DOUBLE", StoredType::f64},
    };
    for (const auto& [n, type] : kTypes)
        if (t == n) return type;
    return std::nullopt;
}

bool truth(const std::string& v, const std::string& name, const std::string& key) {
    const std::string l = lower_case(v);
    if (l == "true" || l == "1") return true;
    if (l == "false" || l == "0") return false;
    throw Error(name + ": MetaImage " + key + " '" + v + "' is not True or False");
}

}  // namespace

VolumeFile parse_metaimage(std::string_view bytes, const std::string& name, const std::filesystem::path& dir,
                           const ProgressFn& progress, const PlaneSpan* planes, const MappedFile* mapped) {
    // "Key = Value" lines up to ElementDataFile, which ends the header.
    std::map<std::string, std::string> fields;
    std::size_t pos = 0, data_start = std::string_view::npos;
    while (pos < bytes.size()) {
        std::size_t end = bytes.find('\n', pos);
        const std::size_t next = end == std::string_view::npos ? bytes.size() : end + 1;
        if (end == std::string_view::npos) end = bytes.size();
        const std::string_view line = trim(bytes.substr(pos, end - pos));
        pos = next;
        if (line.empty()) continue;
        const std::size_t eq = line.find('=');
        if (eq == std::string_view::npos)
            throw Error(name + ": MetaImage header line '" + std::string(line.substr(0, 40)) + "' is not 'Key = Value'");
        const std::string key(trim(line.substr(0, eq)));
        fields[key] = std::string(trim(line.substr(eq + 1)));
        if (key == "ElementDataFile") {
            data_start = pos;
            break;
        }
        if (fields.size() > 1000) throw Error(name + ": not a MetaImage header (no ElementDataFile)");
    }
    auto field = [&](const std::string& key) -> const std::string* {
        const auto it = fields.find(key);
        return it == fields.end() ? nullptr : &it->second;
    };
    auto required = [&](const std::string& key) -> const std::string& {
        const std::string* v = field(key);
        if (!v) throw Error(name + ": MetaImage header has no " + key);
        return *v;
    };
    if (data_start == std::string_view::npos) throw Error(name + ": MetaImage header has no ElementDataFile");
    if (const std::string* o = field("ObjectType"); o && lower_case(*o) != "image")
        throw Error(name + ": MetaImage ObjectType '" + *o + "' is not Image");
    if (parse_integer(required("NDims"), name, "NDims") != 3)
        throw Error(name + ": MetaImage NDims is " + required("NDims") + "; only 3-D volumes are supported");
    if (const std::string* c = field("ElementNumberOfChannels"); c && parse_integer(*c, name, "ElementNumberOfChannels") != 1)
        throw Error(name + ": MetaImage has " + *c + " channels per element; only 1 is supported");
    const auto d = words(required("DimSize"));
    if (d.size() != 3) throw Error(name + ": MetaImage DimSize must give 3 numbers");
    const std::array<std::size_t, 3> dims = {parse_size(d[0], name, "DimSize"), parse_size(d[1], name, "DimSize"),
                                             parse_size(d[2], name, "DimSize")};
    const std::string& type_name = required("ElementType");
    const auto type = met_type(type_name);
    if (!type) throw Error(name + ": unsupported MetaImage ElementType '" + type_name + "'");
    const Extent extent = checked_extent(dims, *type, name, {}, held_planes(planes));

    bool big_endian = false;
    if (const std::string* b = field("BinaryDataByteOrderMSB")) big_endian = truth(*b, name, "BinaryDataByteOrderMSB");
    if (const std::string* b = field("ElementByteOrderMSB")) big_endian = truth(*b, name, "ElementByteOrderMSB");
    const bool compressed = field("CompressedData") && truth(*field("CompressedData"), name, "CompressedData");

    std::array<double, 3> spacing{1, 1, 1}, origin{0, 0, 0};
    if (const std::string* s = field("ElementSpacing") ? field("ElementSpacing") : field("ElementSize")) {
        const auto v = parse_doubles(*s, 3, name, "ElementSpacing");
        spacing = {v[0], v[1], v[2]};
    }
    for (const char* key : {"Offset", "Origin", "Position"})
        if (const std::string* o = field(key)) {
            const auto v = parse_doubles(*o, 3, name, key);
            origin = {v[0], v[1], v[2]};
            break;
        }
    std::array<std::array<double, 3>, 3> axes{};
    for (int a = 0; a < 3; ++a) axes[a][a] = 1.0;
    std::string source = "ElementSpacing and Offset";
    for (int a = 0; a < 3; ++a)
        if (spacing[a] == 0)
            throw Error(name + ": ElementSpacing: spacing " + std::to_string(a + 1) + " (axis " + "xyz"[a] +
                        ") is zero (singular frame)");
    FrameField frame_field{name, "ElementSpacing", "spacing"};
    for (const char* key : {"TransformMatrix", "Rotation", "Orientation"})
        if (const std::string* m = field(key)) {
            frame_field = {name, key, "row"};
            const auto v = parse_doubles(*m, 9, name, key);
            for (int a = 0; a < 3; ++a)
                for (int w = 0; w < 3; ++w) axes[a][w] = v[3 * a + w];
            source += " with " + std::string(key);
            break;
        }
    for (int a = 0; a < 3; ++a)
        for (int w = 0; w < 3; ++w) axes[a][w] *= spacing[a];
    flip_lps_ras(axes, origin);
    source += " (LPS)";
    if (const std::string* o = field("AnatomicalOrientation")) source += ", AnatomicalOrientation " + *o;
    const SampleLayout layout{dims, *type, big_endian, {}, world_frame(axes, origin, frame_field)};

    const std::string& file = required("ElementDataFile");
    std::optional<DataFile> separate;
    std::string_view data;
    std::string data_name = name;
    if (file == "LOCAL") {
        data = bytes.substr(data_start);
    } else {
        if (file == "LIST" || words(file).size() != 1)
            throw Error(name + ": MetaImage data split over several files is not supported");
        separate.emplace(map_data_file(file, dir, name));
        data_name = separate->name;
        data = separate->file.bytes();
    }
    if (const std::string* h = field("HeaderSize")) {
        const long long skip = parse_integer(*h, name, "HeaderSize");
        if (skip == -1 && !compressed) {
            if (data.size() < extent.bytes) require_data_size(data.size(), extent.bytes, data_name);
            data = data.substr(data.size() - extent.bytes);
        } else if (skip < 0) {
            throw Error(name + ": MetaImage HeaderSize " + *h + " is invalid here");
        } else if (std::size_t(skip) > data.size()) {
            throw Error(data_name + ": truncated: shorter than HeaderSize " + *h);
        } else {
            data.remove_prefix(std::size_t(skip));
        }
    }
    if (compressed && header_only(planes))
        return volume_file(place_samples({}, layout, planes, name, {}), layout, "MetaImage", source, compressed);
    std::string inflated;
    if (compressed) {
        std::string zlib;
        inflated = inflate(readable(data, separate ? &separate->file : mapped, zlib, name), extent.bytes + 1, data_name,
                           progress);
        data = inflated;
    }
    require_data_size(data.size(), extent.bytes, data_name);

    const MappedFile* holder = compressed ? nullptr : separate ? &separate->file : mapped;  // where `data` lies
    Volume volume = place_samples(data, layout, planes, name, compressed ? ProgressFn{} : progress, holder);
    if (progress) progress(1.0);
    return volume_file(std::move(volume), layout, "MetaImage", source, compressed);
}

}  // namespace vkiso::io
