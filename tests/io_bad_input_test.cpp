// Bad volume files: each one gets a non-zero exit, one line on stderr naming
// the file and what is wrong, and no output file (nothing new in the folder).
#include "cli_runner.hpp"
#include "io_volume_files.hpp"

#include <gtest/gtest.h>

#include <functional>
#include <set>

namespace vkiso {
namespace {

namespace fs = std::filesystem;

std::set<std::string> listing(const fs::path& dir) {
    std::set<std::string> names;
    for (const auto& e : fs::directory_iterator(dir)) names.insert(e.path().filename().string());
    return names;
}

std::string gz_nifti() {
    const Volume v = test::test_field(40, 30, 20);  // big enough that the deflate stream has a middle
    test::NiftiOptions o;
    o.gz = true;
    return test::nifti_bytes(v, v.samples, o);
}

std::string plain_nifti(const test::NiftiOptions& o = {}) {
    const Volume v = test::test_field();
    return test::nifti_bytes(v, v.samples, o);
}

std::string nrrd_head(const std::string& type, const std::string& sizes, const std::string& encoding = "raw") {
    return "NRRD0004\ntype: " + type + "\ndimension: 3\nsizes: " + sizes + "\nendian: little\nencoding: " + encoding +
           "\n\n";
}

std::string mha_head(const std::string& type, const std::string& dims, bool compressed = false) {
    return "ObjectType = Image\nNDims = 3\nDimSize = " + dims + "\nElementType = " + type +
           (compressed ? "\nCompressedData = True" : "") + "\nElementDataFile = LOCAL\n";
}

// Sets a 16-bit little-endian field of a NIfTI-1 header.
std::string with_i16(std::string h, std::size_t at, std::int16_t v) {
    std::memcpy(&h[at], &v, 2);
    return h;
}

struct BadFile {
    const char* label;
    const char* file;  // its name in the scratch folder
    std::function<std::string()> bytes;
    const char* says;        // a word the error must contain
    const char* extra = "";  // more arguments (raw options)
};

std::string repeat(std::size_t n) { return std::string(n, '\x07'); }

// 4 x 4 x 4 float samples: alternately +v and -v when v is given, else a ramp.
std::string f32_samples(float v = 0) {
    std::vector<float> s(64);
    for (std::size_t i = 0; i < s.size(); ++i) s[i] = v != 0 ? (i % 2 ? v : -v) : float(i);
    return test::encode(s, test::Type::f32, false);
}

const BadFile kCases[] = {
    {"nifti_truncated", "t.nii", [] { const auto b = plain_nifti(); return b.substr(0, b.size() - 10); }, "truncated"},
    {"nifti_header_cut", "h.nii", [] { return plain_nifti().substr(0, 200); }, "truncated"},
    {"nifti_extra_data", "x.nii", [] { return plain_nifti() + "junk"; }, "disagree"},
    {"nifti_unknown_type", "u.nii", [] { return with_i16(plain_nifti(), 70, 128); }, "datatype 128"},
    {"nifti_exceeds_memory", "m.nii",
     [] { auto h = plain_nifti(); for (std::size_t at : {42, 44, 46}) h = with_i16(h, at, 32767); return h; }, "memory"},
    {"nifti_not_nifti", "n.nii", [] { return std::string(400, 'a'); }, "not a NIfTI"},
    {"nifti2_dims_overflow", "o.nii",
     [] {
         test::NiftiOptions o;
         o.version = 2;
         auto h = plain_nifti(o);
         const std::int64_t huge = std::int64_t(1) << 40;
         for (std::size_t at : {24, 32, 40}) std::memcpy(&h[at], &huge, 8);
         return h;
     },
     "overflow"},
    {"gzip_corrupt", "c.nii.gz", [] { auto b = gz_nifti(); for (std::size_t i = b.size() / 2; i < b.size() / 2 + 16; ++i) b[i] = char(~b[i]); return b; },
     "corrupt"},
    {"gzip_truncated", "g.nii.gz", [] { const auto b = gz_nifti(); return b.substr(0, b.size() / 2); }, "truncated"},
    {"nrrd_truncated", "t.nrrd", [] { return nrrd_head("short", "4 4 4") + repeat(100); }, "truncated"},
    {"nrrd_extra_data", "x.nrrd", [] { return nrrd_head("uchar", "4 4 4") + repeat(65); }, "disagree"},
    {"nrrd_unknown_type", "u.nrrd", [] { return nrrd_head("quaternion", "4 4 4") + repeat(64); }, "quaternion"},
    {"nrrd_dims_overflow", "o.nrrd", [] { return nrrd_head("float", "4294967296 4294967296 4294967296"); }, "overflow"},
    {"nrrd_exceeds_memory", "m.nrrd", [] { return nrrd_head("double", "100000 100000 100000"); }, "memory"},
    {"nrrd_corrupt_gzip", "c.nrrd", [] { return nrrd_head("uchar", "4 4 4", "gzip") + std::string("\x1f\x8b\x08\x00garbage-garbage", 19); },
     "corrupt"},
    {"nrrd_missing_data_file", "d.nhdr",
     [] { return std::string("NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: raw\ndata file: nowhere.raw\n"); },
     "nowhere.raw"},
    {"nrrd_bad_encoding", "e.nrrd", [] { return nrrd_head("uchar", "2 2 2", "bzip2") + repeat(8); }, "bzip2"},
    {"mha_truncated", "t.mha", [] { return mha_head("MET_FLOAT", "4 4 4") + repeat(255); }, "truncated"},
    {"mha_extra_data", "x.mha", [] { return mha_head("MET_UCHAR", "4 4 4") + repeat(70); }, "disagree"},
    {"mha_unknown_type", "u.mha", [] { return mha_head("MET_LONG_LONG", "4 4 4") + repeat(512); }, "MET_LONG_LONG"},
    {"mha_dims_overflow", "o.mha", [] { return mha_head("MET_FLOAT", "4294967296 4294967296 4294967296"); }, "overflow"},
    {"mha_corrupt_zlib", "c.mha", [] { return mha_head("MET_UCHAR", "4 4 4", true) + std::string("\x78\x9c garbage!", 10); },
     "corrupt"},
    {"raw_wrong_size", "w.raw", [] { return repeat(1001); }, "disagree", "--raw-dims 10,10,10 --raw-type u8"},
    {"raw_truncated", "t.raw", [] { return repeat(1999); }, "truncated", "--raw-dims 10,10,10 --raw-type u16"},
    {"raw_unknown_type", "u.raw", [] { return repeat(1000); }, "u12", "--raw-dims 10,10,10 --raw-type u12"},
    {"raw_dims_overflow", "o.raw", [] { return repeat(8); }, "overflow",
     "--raw-dims 4294967296,4294967296,4294967296 --raw-type u8"},
    {"unknown_extension", "v.xyz", [] { return repeat(8); }, "unknown volume format"},
    // Sizes beyond 64 bits, or beyond what an axis may hold.
    {"raw_dims_max_size_t", "s.raw", [] { return repeat(8); }, "too large",
     "--raw-dims 18446744073709551615,2,2 --raw-type u8"},
    {"nrrd_dims_max_size_t", "s.nrrd", [] { return nrrd_head("uchar", "18446744073709551615 2 2"); }, "too large"},
    {"nrrd_dims_beyond_64_bits", "b.nrrd", [] { return nrrd_head("uchar", "99999999999999999999 2 2"); }, "too large"},
    {"mha_axis_too_long", "a.mha", [] { return mha_head("MET_UCHAR", "8388609 2 2"); }, "too large"},
    {"nifti2_dims_wrap_to_zero", "w.nii",
     [] {
         test::NiftiOptions o;
         o.version = 2;
         auto h = plain_nifti(o);
         const std::int64_t dims[3] = {std::int64_t(1) << 22, std::int64_t(1) << 22, std::int64_t(1) << 20};
         for (int a = 0; a < 3; ++a) std::memcpy(&h[24 + 8 * a], &dims[a], 8);
         return h;
     },
     "too large"},
    // Finite samples and frames whose arithmetic would overflow.
    {"raw_spacing_1e38", "p.raw", [] { return f32_samples(); }, "coordinates",
     "--raw-dims 4,4,4 --raw-type f32 --spacing 1e38,1,1"},
    {"raw_spacing_tiny", "q.raw", [] { return f32_samples(); }, "gradients",
     "--raw-dims 4,4,4 --raw-type f32 --spacing 1,1e-30,1"},
    {"raw_samples_3e38", "e.raw", [] { return f32_samples(3e38f); }, "2^124", "--raw-dims 4,4,4 --raw-type f32"},
    {"raw_samples_f64_beyond_float", "d.raw",
     [] { return test::encode(std::vector<float>(64, 1.0f), test::Type::f64, false).replace(0, 8, std::string("\0\0\0\0\0\0\xf0\x47", 8)); },
     "infinite", "--raw-dims 4,4,4 --raw-type f64"},
    {"mha_origin_1e38", "o.mha",
     [] {
         return "ObjectType = Image\nNDims = 3\nDimSize = 4 4 4\nElementType = MET_FLOAT\nOffset = 1e38 0 0\n"
                "ElementDataFile = LOCAL\n" + f32_samples();
     },
     "coordinates"},
    {"nrrd_origin_beyond_2_60", "o.nrrd",
     [] {
         return "NRRD0004\ntype: float\ndimension: 3\nsizes: 4 4 4\nendian: little\nencoding: raw\n"
                "space dimension: 3\nspace directions: (1,0,0) (0,1,0) (0,0,1)\nspace origin: (0,0,-2e18)\n\n" +
                f32_samples();
     },
     "coordinates"},
};

class RefusesBadFile : public ::testing::TestWithParam<BadFile> {};

TEST_P(RefusesBadFile, WithOneLineNamingTheFileAndNoOutput) {
    const BadFile& c = GetParam();
    const auto dir = test::scratch_dir(std::string("badfile-") + c.label);
    const auto in = dir / c.file;
    test::write_bytes(in, c.bytes());
    const auto before = listing(dir);
    for (const char* cmd : {"extract", "info"}) {
        const std::string out = std::string(cmd) == "extract" ? " -o " + (dir / "out.ply").string() : "";
        const auto r = test::run_cli(std::string(cmd) + " " + in.string() + " " + c.extra + out);
        EXPECT_NE(r.exit_code, 0) << cmd;
        EXPECT_LT(r.exit_code, 128) << cmd << ": killed by a signal";
        EXPECT_TRUE(test::one_line(r.err)) << cmd << ": " << r.err;
        EXPECT_NE(r.err.find(in.string()), std::string::npos) << cmd << ": " << r.err;
        EXPECT_NE(r.err.find(c.says), std::string::npos) << cmd << ": " << r.err;
        EXPECT_EQ(listing(dir), before) << cmd << " left a file behind";
    }
}

INSTANTIATE_TEST_SUITE_P(Cases, RefusesBadFile, ::testing::ValuesIn(kCases),
                         [](const auto& info) { return std::string(info.param.label); });

TEST(RefusesBadFile, AMissingFileIsNamed) {
    const auto dir = test::scratch_dir("missing");
    const auto r = test::run_cli("extract " + (dir / "absent.nii.gz").string() + " -o " + (dir / "o.ply").string());
    EXPECT_NE(r.exit_code, 0);
    EXPECT_TRUE(test::one_line(r.err)) << r.err;
    EXPECT_NE(r.err.find("absent.nii.gz"), std::string::npos) << r.err;
    EXPECT_TRUE(fs::is_empty(dir));
}

}  // namespace
}  // namespace vkiso
