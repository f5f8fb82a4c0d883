// The tests' own writers of volume files (NIfTI-1/2, NRRD, MetaImage, raw),
// written from the format documents independently of src/io's readers, so a
// round trip checks the readers against the formats, not against themselves.
#pragma once

#include <core/samples.hpp>
#include <vkiso/vkiso.hpp>

#include <zlib.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace vkiso::test {

enum class Type { u8, i8, u16, i16, u32, i32, f32, f64 };
inline constexpr Type kAllTypes[] = {Type::u8, Type::i8, Type::u16, Type::i16, Type::u32, Type::i32, Type::f32, Type::f64};
inline const char* type_name(Type t) {
    static const char* names[] = {"u8", "i8", "u16", "i16", "u32", "i32", "f32", "f64"};
    return names[int(t)];
}
inline std::size_t type_size(Type t) {
    static const std::size_t sizes[] = {1, 1, 2, 2, 4, 4, 4, 8};
    return sizes[int(t)];
}

// The samples of a volume of any type as floats (their exact values).
inline std::vector<float> floats_of(const VolumeView& v) {
    std::vector<float> out(v.size());
    copy_as_float(v, 0, v.size(), out.data());
    return out;
}

// The in-memory type a reader keeps samples stored as `t` in (no scaling).
inline SampleType kept_type(Type t) {
    switch (t) {
        case Type::u8: return SampleType::u8;
        case Type::i8: return SampleType::i8;
        case Type::u16: return SampleType::u16;
        case Type::i16: return SampleType::i16;
        default: return SampleType::f32;
    }
}

// The samples of `v` stored as `t` in the given byte order (values must fit `t`).
inline std::string encode(const std::vector<float>& samples, Type t, bool big_endian) {
    std::string out;
    out.reserve(samples.size() * type_size(t));
    auto put = [&](auto x) {
        char b[sizeof x];
        std::memcpy(b, &x, sizeof x);
        if (big_endian) std::reverse(b, b + sizeof x);
        out.append(b, sizeof x);
    };
    for (float s : samples) switch (t) {
        case Type::u8: put(std::uint8_t(s)); break;
        case Type::i8: put(std::int8_t(s)); break;
        case Type::u16: put(std::uint16_t(s)); break;
        case Type::i16: put(std::int16_t(s)); break;
        case Type::u32: put(std::uint32_t(s)); break;
        case Type::i32: put(std::int32_t(s)); break;
        case Type::f32: put(float(s)); break;
        case Type::f64: put(double(s)); break;
        }
    return out;
}

inline std::string gzip(const std::string& data) {
    z_stream z{};
    if (deflateInit2(&z, 6, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY) != Z_OK) throw std::runtime_error("deflateInit2");
    std::string out(deflateBound(&z, uLong(data.size())) + 64, '\0');
    z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data()));
    z.avail_in = uInt(data.size());
    z.next_out = reinterpret_cast<Bytef*>(out.data());
    z.avail_out = uInt(out.size());
    if (deflate(&z, Z_FINISH) != Z_STREAM_END) throw std::runtime_error("deflate");
    out.resize(z.total_out);
    deflateEnd(&z);
    return out;
}

inline std::string zlib_compress(const std::string& data) {
    uLongf size = compressBound(uLong(data.size()));
    std::string out(size, '\0');
    if (compress(reinterpret_cast<Bytef*>(out.data()), &size, reinterpret_cast<const Bytef*>(data.data()),
                 uLong(data.size())) != Z_OK)
        throw std::runtime_error("compress");
    out.resize(size);
    return out;
}

inline void write_bytes(const std::filesystem::path& p, const std::string& bytes) {
    std::ofstream f(p, std::ios::binary);
    f.write(bytes.data(), std::streamsize(bytes.size()));
    if (!f) throw std::runtime_error("cannot write " + p.string());
}

// A small integer-valued field that fits every type: a ball of high values in
// a ramp, distinct enough that a transposed or flipped read shows.
inline Volume test_field(std::size_t nx = 9, std::size_t ny = 7, std::size_t nz = 6) {
    Volume v;
    v.nx = nx, v.ny = ny, v.nz = nz;
    v.samples.resize(v.size());
    for (std::size_t k = 0; k < nz; ++k)
        for (std::size_t j = 0; j < ny; ++j)
            for (std::size_t i = 0; i < nx; ++i) {
                const double dx = double(i) - 4, dy = double(j) - 3, dz = double(k) - 2.5;
                const double r = std::sqrt(dx * dx + dy * dy + dz * dz);
                v.samples[v.index(i, j, k)] = float(std::round(200 - 30 * r) + double(i % 3));
            }
    return v;
}

// The test field with a spacing and origin that no default could fake.
inline Volume placed_field() {
    Volume v = test_field();
    v.spacing = {0.5f, 1.25f, 2.0f};
    v.origin = {-10.5f, 3.0f, 7.25f};
    return v;
}

struct NiftiOptions {
    int version = 1;
    Type type = Type::i16;
    bool big_endian = false;
    bool gz = false;
    double slope = 0, inter = 0;  // stored; 0 = no scaling
    int qform_code = 0, sform_code = 0;
    double quatern[3] = {0, 0, 0}, qfac = 1;
    double pixdim[3] = {1, 1, 1};
    double qoffset[3] = {0, 0, 0};
    double srow[3][4] = {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}};
    // dim[0] and dim[4..7]: a time series of dim[4] volumes (the samples
    // given to nifti_bytes then hold every volume, one after another).
    std::int64_t dim0 = 3;
    std::int64_t more_dims[4] = {1, 1, 1, 1};
};

inline int nifti_code(Type t) {
    static const int codes[] = {2, 256, 512, 4, 768, 8, 16, 64};
    return codes[int(t)];
}

// NIfTI options whose sform places `v` (its spacing and origin), each axis
// stepping `sign` times its spacing (-1: the file's samples run backwards).
inline NiftiOptions nifti_placed(const Volume& v, int version, Type type, bool big_endian, bool gz,
                                 std::array<int, 3> sign = {1, 1, 1}) {
    NiftiOptions o;
    o.version = version, o.type = type, o.big_endian = big_endian, o.gz = gz;
    o.sform_code = 2;
    for (int a = 0; a < 3; ++a) {
        for (int c = 0; c < 3; ++c) o.srow[a][c] = a == c ? sign[a] * v.spacing[a] : 0.0;
        o.srow[a][3] = v.origin[a];
        o.pixdim[a] = v.spacing[a];
    }
    return o;
}

// `stored` are the values as stored (before scl_slope/scl_inter).
inline std::string nifti_bytes(const Volume& v, const std::vector<float>& stored, const NiftiOptions& o) {
    const bool one = o.version == 1;
    const std::size_t vox = one ? 352 : 544;  // header plus the 4 extension bytes
    std::string h(vox, '\0');
    auto put = [&](std::size_t at, auto x) {
        char b[sizeof x];
        std::memcpy(b, &x, sizeof x);
        if (o.big_endian) std::reverse(b, b + sizeof x);
        std::memcpy(&h[at], b, sizeof x);
    };
    const std::int64_t dims[8] = {o.dim0, std::int64_t(v.nx), std::int64_t(v.ny), std::int64_t(v.nz),
                                  o.more_dims[0], o.more_dims[1], o.more_dims[2], o.more_dims[3]};
    const double pix[8] = {o.qfac, o.pixdim[0], o.pixdim[1], o.pixdim[2], 1, 1, 1, 1};
    if (one) {
        put(0, std::int32_t(348));
        for (int d = 0; d < 8; ++d) put(40 + 2 * d, std::int16_t(dims[d]));
        put(70, std::int16_t(nifti_code(o.type)));
        put(72, std::int16_t(8 * type_size(o.type)));
        for (int d = 0; d < 8; ++d) put(76 + 4 * d, float(pix[d]));
        put(108, float(vox));
        put(112, float(o.slope));
        put(116, float(o.inter));
        put(252, std::int16_t(o.qform_code));
        put(254, std::int16_t(o.sform_code));
        for (int q = 0; q < 3; ++q) put(256 + 4 * q, float(o.quatern[q]));
        for (int q = 0; q < 3; ++q) put(268 + 4 * q, float(o.qoffset[q]));
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 4; ++c) put(280 + 16 * r + 4 * c, float(o.srow[r][c]));
        std::memcpy(&h[344], "n+1\0", 4);
    } else {
        put(0, std::int32_t(540));
        std::memcpy(&h[4], "n+2\0\r\n\032\n", 8);
        put(12, std::int16_t(nifti_code(o.type)));
        put(14, std::int16_t(8 * type_size(o.type)));
        for (int d = 0; d < 8; ++d) put(16 + 8 * d, std::int64_t(dims[d]));
        for (int d = 0; d < 8; ++d) put(104 + 8 * d, double(pix[d]));
        put(168, std::int64_t(vox));
        put(176, o.slope);
        put(184, o.inter);
        put(344, std::int32_t(o.qform_code));
        put(348, std::int32_t(o.sform_code));
        for (int q = 0; q < 3; ++q) put(352 + 8 * q, o.quatern[q]);
        for (int q = 0; q < 3; ++q) put(376 + 8 * q, o.qoffset[q]);
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 4; ++c) put(400 + 32 * r + 8 * c, o.srow[r][c]);
    }
    std::string file = h + encode(stored, o.type, o.big_endian);
    return o.gz ? gzip(file) : file;
}

inline void write_nifti(const std::filesystem::path& p, const Volume& v, const NiftiOptions& o) {
    write_bytes(p, nifti_bytes(v, v.samples, o));
}

inline const char* nrrd_type(Type t) {
    static const char* names[] = {"uchar", "signed char", "ushort", "short", "uint", "int", "float", "double"};
    return names[int(t)];
}

struct NrrdOptions {
    Type type = Type::f32;
    bool big_endian = false;
    bool gzip = false;
    bool detached = false;    // .nhdr with a separate data file
    bool directions = true;   // space directions + space origin, else spacings
};

inline void write_nrrd(const std::filesystem::path& p, const Volume& v, const NrrdOptions& o) {
    std::string h = "NRRD0004\n# written by vkiso's tests\ntype: " + std::string(nrrd_type(o.type)) +
                    "\ndimension: 3\nsizes: " + std::to_string(v.nx) + " " + std::to_string(v.ny) + " " +
                    std::to_string(v.nz) + "\nendian: " + (o.big_endian ? "big" : "little") +
                    "\nencoding: " + (o.gzip ? "gzip" : "raw") + "\n";
    char line[256];
    if (o.directions) {
        std::snprintf(line, sizeof line,
                      "space: right-anterior-superior\nspace directions: (%.9g,0,0) (0,%.9g,0) (0,0,%.9g)\n"
                      "space origin: (%.9g,%.9g,%.9g)\n",
                      v.spacing.x, v.spacing.y, v.spacing.z, v.origin.x, v.origin.y, v.origin.z);
    } else {
        std::snprintf(line, sizeof line, "spacings: %.9g %.9g %.9g\n", v.spacing.x, v.spacing.y, v.spacing.z);
    }
    h += line;
    h += "kinds: domain domain domain\nvkiso test:=a key/value pair\n";
    std::string data = encode(v.samples, o.type, o.big_endian);
    if (o.gzip) data = gzip(data);
    if (o.detached) {
        const auto raw = p.filename().string() + (o.gzip ? ".raw.gz" : ".raw");
        write_bytes(p.parent_path() / raw, data);
        write_bytes(p, h + "data file: " + raw + "\n");
    } else {
        write_bytes(p, h + "\n" + data);
    }
}

inline const char* met_type(Type t) {
    static const char* names[] = {"MET_UCHAR", "MET_CHAR", "MET_USHORT", "MET_SHORT",
                                  "MET_UINT",  "MET_INT",  "MET_FLOAT",  "MET_DOUBLE"};
    return names[int(t)];
}

struct MetaOptions {
    Type type = Type::u16;
    bool big_endian = false;
    bool compressed = false;
    bool separate = false;  // .mhd with a separate data file
};

// In ITK's LPS world, as ITK writes a volume whose RAS frame is v's spacing
// and origin: x and y step backwards from the negated origin.
inline void write_metaimage(const std::filesystem::path& p, const Volume& v, const MetaOptions& o) {
    std::string data = encode(v.samples, o.type, o.big_endian);
    if (o.compressed) data = zlib_compress(data);
    char head[512];
    std::snprintf(head, sizeof head,
                  "ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOrderMSB = %s\n"
                  "CompressedData = %s\n%sTransformMatrix = -1 0 0 0 -1 0 0 0 1\nOffset = %.9g %.9g %.9g\n"
                  "CenterOfRotation = 0 0 0\nElementSpacing = %.9g %.9g %.9g\nDimSize = %zu %zu %zu\n"
                  "ElementType = %s\n",
                  o.big_endian ? "True" : "False", o.compressed ? "True" : "False",
                  o.compressed ? ("CompressedDataSize = " + std::to_string(data.size()) + "\n").c_str() : "",
                  -v.origin.x, -v.origin.y, v.origin.z, v.spacing.x, v.spacing.y, v.spacing.z, v.nx, v.ny, v.nz,
                  met_type(o.type));
    if (o.separate) {
        const auto raw = p.stem().string() + (o.compressed ? ".zraw" : ".raw");
        write_bytes(p.parent_path() / raw, data);
        write_bytes(p, std::string(head) + "ElementDataFile = " + raw + "\n");
    } else {
        write_bytes(p, std::string(head) + "ElementDataFile = LOCAL\n" + data);
    }
}

}  // namespace vkiso::test
