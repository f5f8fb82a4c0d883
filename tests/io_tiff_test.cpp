// TIFF stacks (issue 28): multi-page files and folders of slices of every
// sample type, stripped or tiled, uncompressed or compressed, read back as
// the samples written; spacing from --spacing, ImageJ's description and the
// resolution tags; stacks that do not hold together refused by name. The
// files are written here with libtiff's own writer, not the reader's code.
#include "cli_runner.hpp"
#include "io_volume_files.hpp"

#include <io/volume/volume_formats.hpp>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <tiffio.h>

#include <algorithm>
#include <optional>
#include <random>

namespace vkiso {
namespace {

using test::Type;

struct TiffOptions {
    static TiffOptions of(Type type, std::uint16_t compression = COMPRESSION_NONE) {
        TiffOptions o;
        o.type = type, o.compression = compression;
        return o;
    }
    Type type = Type::u8;
    std::uint16_t compression = COMPRESSION_NONE;
    std::uint16_t predictor = PREDICTOR_NONE;
    bool tiled = false;
    bool big_endian = false;
    std::uint32_t rows_per_strip = 3;  // several strips, the last one short
    std::uint16_t samples_per_pixel = 1;
    std::string description;  // ImageDescription, if any
    std::optional<std::array<float, 2>> resolution;
    std::uint16_t resolution_unit = RESUNIT_NONE;
};

std::pair<std::uint16_t, std::uint16_t> bits_and_format(Type t) {
    switch (t) {
        case Type::u8: return {8, SAMPLEFORMAT_UINT};
        case Type::i8: return {8, SAMPLEFORMAT_INT};
        case Type::u16: return {16, SAMPLEFORMAT_UINT};
        case Type::i16: return {16, SAMPLEFORMAT_INT};
        case Type::u32: return {32, SAMPLEFORMAT_UINT};
        case Type::i32: return {32, SAMPLEFORMAT_INT};
        case Type::f32: return {32, SAMPLEFORMAT_IEEEFP};
        case Type::f64: return {64, SAMPLEFORMAT_IEEEFP};
    }
    return {0, 0};
}

// Writes the current page: `samples` (width * height, row 0 first).
void write_page(TIFF* tif, std::uint32_t width, std::uint32_t height, const std::vector<float>& samples,
                const TiffOptions& o) {
    const auto [bits, format] = bits_and_format(o.type);
    TIFFSetField(tif, TIFFTAG_IMAGEWIDTH, width);
    TIFFSetField(tif, TIFFTAG_IMAGELENGTH, height);
    TIFFSetField(tif, TIFFTAG_BITSPERSAMPLE, bits);
    TIFFSetField(tif, TIFFTAG_SAMPLEFORMAT, format);
    TIFFSetField(tif, TIFFTAG_SAMPLESPERPIXEL, o.samples_per_pixel);
    TIFFSetField(tif, TIFFTAG_PHOTOMETRIC, o.samples_per_pixel == 3 ? PHOTOMETRIC_RGB : PHOTOMETRIC_MINISBLACK);
    TIFFSetField(tif, TIFFTAG_PLANARCONFIG, PLANARCONFIG_CONTIG);
    TIFFSetField(tif, TIFFTAG_COMPRESSION, o.compression);
    if (o.predictor != PREDICTOR_NONE) TIFFSetField(tif, TIFFTAG_PREDICTOR, o.predictor);
    if (!o.description.empty()) TIFFSetField(tif, TIFFTAG_IMAGEDESCRIPTION, o.description.c_str());
    if (o.resolution) {
        TIFFSetField(tif, TIFFTAG_XRESOLUTION, (*o.resolution)[0]);
        TIFFSetField(tif, TIFFTAG_YRESOLUTION, (*o.resolution)[1]);
        TIFFSetField(tif, TIFFTAG_RESOLUTIONUNIT, o.resolution_unit);
    }
    std::vector<float> values;  // every sample of a pixel the same
    for (float s : samples) values.insert(values.end(), o.samples_per_pixel, s);
    const std::string bytes = test::encode(values, o.type, false);  // native (little) order: libtiff swaps
    const std::size_t pixel = test::type_size(o.type) * o.samples_per_pixel, row = width * pixel;
    if (!o.tiled) {
        TIFFSetField(tif, TIFFTAG_ROWSPERSTRIP, o.rows_per_strip);
        for (std::uint32_t first = 0, s = 0; first < height; first += o.rows_per_strip, ++s) {
            const std::uint32_t rows = std::min(o.rows_per_strip, height - first);
            ASSERT_GE(TIFFWriteEncodedStrip(tif, s, const_cast<char*>(bytes.data()) + first * row, tmsize_t(rows * row)), 0);
        }
    } else {
        const std::uint32_t tile = 16;
        TIFFSetField(tif, TIFFTAG_TILEWIDTH, tile);
        TIFFSetField(tif, TIFFTAG_TILELENGTH, tile);
        std::vector<char> buf(tile * tile * pixel);
        for (std::uint32_t y = 0; y < height; y += tile)
            for (std::uint32_t x = 0; x < width; x += tile) {
                std::fill(buf.begin(), buf.end(), 0);
                for (std::uint32_t r = 0; r < tile && y + r < height; ++r)
                    std::memcpy(buf.data() + r * tile * pixel, bytes.data() + (y + r) * row + x * pixel,
                                std::min(tile, width - x) * pixel);
                ASSERT_GE(TIFFWriteEncodedTile(tif, TIFFComputeTile(tif, x, y, 0, 0), buf.data(), tmsize_t(buf.size())), 0);
            }
    }
    ASSERT_TRUE(TIFFWriteDirectory(tif));
}

std::vector<float> plane_of(const Volume& v, std::size_t k) {
    const std::size_t n = v.nx * v.ny;
    return {v.samples.begin() + std::ptrdiff_t(k * n), v.samples.begin() + std::ptrdiff_t((k + 1) * n)};
}

// Every plane of `v` a page of one file.
void write_tiff(const std::filesystem::path& p, const Volume& v, const TiffOptions& o = {}) {
    TIFF* tif = TIFFOpen(p.c_str(), o.big_endian ? "wb" : "wl");
    ASSERT_NE(tif, nullptr) << p;
    for (std::size_t k = 0; k < v.nz; ++k) write_page(tif, std::uint32_t(v.nx), std::uint32_t(v.ny), plane_of(v, k), o);
    TIFFClose(tif);
}

// Plane k of `v` as the file `names[k]` in `dir`, written in a shuffled order.
void write_folder(const std::filesystem::path& dir, const Volume& v, const std::vector<std::string>& names,
                  const TiffOptions& o = {}) {
    std::vector<std::size_t> order(v.nz);
    for (std::size_t k = 0; k < v.nz; ++k) order[k] = k;
    std::shuffle(order.begin(), order.end(), std::mt19937(7));
    for (std::size_t k : order) {
        Volume plane;
        plane.nx = v.nx, plane.ny = v.ny, plane.nz = 1;
        plane.samples = plane_of(v, k);
        write_tiff(dir / names[k], plane, o);
    }
}

Volume for_type(Volume v, Type t) {
    if (t == Type::i8)
        for (float& s : v.samples) s -= 100;
    if (t == Type::i16 || t == Type::i32 || t == Type::f32 || t == Type::f64)
        for (float& s : v.samples) s = s * 3 - 450;
    return v;
}

// Samples 1 to 200 that differ along every axis (a transposed or reordered
// read shows), so they fit every type after for_type.
Volume field(std::size_t nx, std::size_t ny, std::size_t nz) {
    Volume v;
    v.nx = nx, v.ny = ny, v.nz = nz;
    v.samples.resize(v.size());
    for (std::size_t k = 0; k < nz; ++k)
        for (std::size_t j = 0; j < ny; ++j)
            for (std::size_t i = 0; i < nx; ++i) v.samples[v.index(i, j, k)] = float((i * 7 + j * 13 + k * 29) % 200 + 1);
    return v;
}

// A field wider than a tile of 16, so tiles are cut at both edges.
Volume stack_field() { return field(37, 21, 5); }

void expect_samples(const io::VolumeFile& f, const Volume& want, Type stored, const std::string& what) {
    EXPECT_EQ(f.format, "TIFF") << what;
    EXPECT_EQ(f.volume.nx, want.nx) << what;
    EXPECT_EQ(f.volume.ny, want.ny) << what;
    EXPECT_EQ(f.volume.nz, want.nz) << what;
    EXPECT_EQ(f.volume.type, test::kept_type(stored)) << what;
    EXPECT_EQ(io::stored_type_name(f.stored), test::type_name(stored)) << what;
    EXPECT_EQ(test::floats_of(f.volume), want.samples) << what;
}

std::string error_of(const std::function<void()>& read) {
    try {
        read();
    } catch (const Error& e) {
        return e.what();
    }
    return "(no error)";
}

class TiffEveryType : public ::testing::TestWithParam<Type> {};

TEST_P(TiffEveryType, RoundTripsStrippedOrTiledUncompressedLzwDeflateOrPackBits) {
    const Type type = GetParam();
    const auto dir = test::scratch_dir(std::string("tiff-") + test::type_name(type));
    const Volume want = for_type(stack_field(), type);
    for (std::uint16_t compression : {COMPRESSION_NONE, COMPRESSION_LZW, COMPRESSION_ADOBE_DEFLATE, COMPRESSION_PACKBITS})
        for (bool tiled : {false, true})
            for (bool big : {false, true}) {
                TiffOptions o;
                o.type = type, o.compression = compression, o.tiled = tiled, o.big_endian = big;
                const auto p = dir / ("c" + std::to_string(compression) + (tiled ? "t" : "s") + (big ? "b" : "l") + ".tif");
                write_tiff(p, want, o);
                const io::VolumeFile f = io::read_volume_file(p);
                expect_samples(f, want, type, p.string());
                EXPECT_EQ(f.volume.spacing, glm::vec3(1.0f)) << p;
                EXPECT_EQ(f.volume.origin, glm::vec3(0.0f)) << p;
            }
}

INSTANTIATE_TEST_SUITE_P(Types, TiffEveryType, ::testing::ValuesIn(test::kAllTypes),
                         [](const auto& info) { return std::string(test::type_name(info.param)); });

TEST(Tiff, ReadsAHorizontalPredictorAndTheTiffExtension) {
    const auto dir = test::scratch_dir("tiff-predictor");
    for (Type type : {Type::u16, Type::i16}) {
        const Volume want = for_type(stack_field(), type);
        TiffOptions o;
        o.type = type, o.compression = COMPRESSION_LZW, o.predictor = PREDICTOR_HORIZONTAL;
        const auto p = dir / (std::string(test::type_name(type)) + ".TIFF");
        write_tiff(p, want, o);
        expect_samples(io::read_volume_file(p), want, type, p.string());
    }
    const Volume want = stack_field();
    TiffOptions o;
    o.type = Type::f32, o.compression = COMPRESSION_ADOBE_DEFLATE, o.predictor = PREDICTOR_FLOATINGPOINT;
    write_tiff(dir / "f.tiff", want, o);
    expect_samples(io::read_volume_file(dir / "f.tiff"), want, Type::f32, "floating-point predictor");
}

TEST(Tiff, NaturalOrderComparesRunsOfDigitsAsNumbers) {
    EXPECT_TRUE(io::natural_less("s2.tif", "s10.tif"));
    EXPECT_FALSE(io::natural_less("s10.tif", "s2.tif"));
    EXPECT_TRUE(io::natural_less("a9b2", "a9b10"));
    EXPECT_TRUE(io::natural_less("s1.tif", "t0.tif"));
    EXPECT_TRUE(io::natural_less("s01.tif", "s1.tif"));  // equal numbers: by name, so the order is total
    EXPECT_FALSE(io::natural_less("s1.tif", "s01.tif"));
    EXPECT_TRUE(io::natural_less("s_99", "s_100"));
    EXPECT_TRUE(io::natural_less("s1", "s1.tif"));
}

TEST(TiffFolder, ReadsItsSlicesInNaturalNameOrder) {
    const auto dir = test::scratch_dir("tiff-folder");
    Volume want = field(9, 7, 12);
    std::vector<std::string> names;
    for (int k = 1; k <= 12; ++k) names.push_back("s" + std::to_string(k) + ".tif");
    names[11] = "s12.TIFF";
    write_folder(dir, want, names, TiffOptions::of(Type::u16, COMPRESSION_ADOBE_DEFLATE));
    test::write_bytes(dir / "notes.txt", "not a slice");
    test::write_bytes(dir / ".hidden.tif", "not a slice either");
    ASSERT_TRUE(io::tiff_stack_in(dir));
    const io::VolumeFile f = io::read_volume_file(dir);
    expect_samples(f, want, Type::u16, dir.string());
    EXPECT_NE(f.frame.find("folder of 12 slices"), std::string::npos) << f.frame;
    EXPECT_FALSE(io::tiff_stack_in(dir / "s1.tif"));
    EXPECT_FALSE(io::tiff_stack_in(dir / "nothing-here"));
}

TEST(TiffFolder, ReadsOnlyTheSlicesOfAPlaneSpan) {
    const auto dir = test::scratch_dir("tiff-folder-span");
    const Volume whole = field(9, 7, 6);
    write_folder(dir, whole, {"a1.tif", "a2.tif", "a3.tif", "a4.tif", "a5.tif", "a6.tif"});
    const io::VolumeFile header = io::read_volume_planes(dir, nullptr, {0, 0});
    EXPECT_EQ(header.grid, (std::array<std::size_t, 3>{9, 7, 6}));
    EXPECT_EQ(header.volume.nz, 0u);
    test::write_bytes(dir / "a6.tif", "broken");  // outside the span: never read
    const io::VolumeFile part = io::read_volume_planes(dir, nullptr, {2, 4});
    EXPECT_EQ(part.volume.nz, 2u);
    EXPECT_EQ(test::floats_of(part.volume),
              std::vector<float>(whole.samples.begin() + 2 * 63, whole.samples.begin() + 4 * 63));
    EXPECT_NE(error_of([&] { io::read_volume_file(dir); }).find("a6.tif"), std::string::npos);
}

TEST(Tiff, ReadsOnlyThePagesOfAPlaneSpan) {
    const auto dir = test::scratch_dir("tiff-span");
    const Volume whole = stack_field();
    for (bool tiled : {false, true}) {
        TiffOptions o;
        o.type = Type::f64, o.tiled = tiled, o.compression = COMPRESSION_LZW;
        write_tiff(dir / "v.tif", whole, o);
        const std::size_t plane = whole.nx * whole.ny;
        for (std::size_t begin = 0; begin <= whole.nz; ++begin)
            for (std::size_t end = begin; end <= whole.nz; ++end) {
                const io::VolumeFile part = io::read_volume_planes(dir / "v.tif", nullptr, {begin, end});
                EXPECT_EQ(part.grid[2], whole.nz);
                EXPECT_EQ(part.volume.nz, end - begin);
                EXPECT_EQ(part.volume.type, SampleType::f32);
                EXPECT_EQ(test::floats_of(part.volume),
                          std::vector<float>(whole.samples.begin() + std::ptrdiff_t(begin * plane),
                                             whole.samples.begin() + std::ptrdiff_t(end * plane)));
            }
        EXPECT_NE(error_of([&] { io::read_volume_planes(dir / "v.tif", nullptr, {3, 6}); }).find("planes"),
                  std::string::npos);
    }
}

TEST(TiffSpacing, ComesFromImageJAndTheResolutionTagsUnlessSpacingIsGiven) {
    const auto dir = test::scratch_dir("tiff-spacing");
    const Volume v = stack_field();
    TiffOptions ij;
    ij.description = "ImageJ=1.53t\nimages=5\nslices=5\nunit=micron\nspacing=2.5\nloop=false\n";
    ij.resolution = std::array<float, 2>{2.0f, 4.0f};  // pixels per micron
    write_tiff(dir / "ij.tif", v, ij);
    io::VolumeFile f = io::read_volume_file(dir / "ij.tif");
    EXPECT_EQ(f.volume.spacing, glm::vec3(0.5f, 0.25f, 2.5f));
    EXPECT_EQ(f.volume.origin, glm::vec3(0.0f));
    EXPECT_NE(f.frame.find("ImageJ spacing"), std::string::npos) << f.frame;
    EXPECT_NE(f.frame.find("resolution tags"), std::string::npos) << f.frame;
    EXPECT_NE(f.frame.find("micron"), std::string::npos) << f.frame;

    // --spacing alone (no --raw-dims) overrides the file's.
    const io::RawOptions given = io::parse_raw_options("", "", "3,4,5");
    ASSERT_NE(io::given(given), nullptr);
    EXPECT_TRUE(given.type.empty());
    f = io::read_volume_file(dir / "ij.tif", io::given(given));
    EXPECT_EQ(f.volume.spacing, glm::vec3(3.0f, 4.0f, 5.0f));
    EXPECT_NE(f.frame.find("--spacing"), std::string::npos) << f.frame;
    EXPECT_EQ(io::read_volume_planes(dir / "ij.tif", io::given(given), {1, 2}).volume.spacing, glm::vec3(3, 4, 5));

    // Resolution in centimetres without ImageJ: x and y, z is 1.
    TiffOptions cm;
    cm.resolution = std::array<float, 2>{8.0f, 8.0f}, cm.resolution_unit = RESUNIT_CENTIMETER;
    write_tiff(dir / "cm.tif", v, cm);
    f = io::read_volume_file(dir / "cm.tif");
    EXPECT_EQ(f.volume.spacing, glm::vec3(0.125f, 0.125f, 1.0f));
    EXPECT_NE(f.frame.find("cm"), std::string::npos) << f.frame;

    // Dots per inch without ImageJ is a print resolution, not a spacing.
    TiffOptions dpi;
    dpi.resolution = std::array<float, 2>{72.0f, 72.0f}, dpi.resolution_unit = RESUNIT_INCH;
    write_tiff(dir / "dpi.tif", v, dpi);
    f = io::read_volume_file(dir / "dpi.tif");
    EXPECT_EQ(f.volume.spacing, glm::vec3(1.0f));
    EXPECT_NE(f.frame.find("ignored"), std::string::npos) << f.frame;

    // A folder takes its spacing from its first slice.
    std::filesystem::create_directories(dir / "folder");
    write_folder(dir / "folder", v, {"z1.tif", "z2.tif", "z3.tif", "z4.tif", "z5.tif"}, ij);
    EXPECT_EQ(io::read_volume_file(dir / "folder").volume.spacing, glm::vec3(0.5f, 0.25f, 2.5f));
    EXPECT_EQ(io::read_volume_file(dir / "folder", io::given(given)).volume.spacing, glm::vec3(3, 4, 5));

    // Other formats have their own frame: --spacing alone is refused there.
    test::write_nifti(dir / "v.nii", test::placed_field(), test::nifti_placed(test::placed_field(), 1, Type::i16, false, false));
    const std::string e = error_of([&] { io::read_volume_file(dir / "v.nii", io::given(given)); });
    EXPECT_NE(e.find("--spacing"), std::string::npos) << e;
    EXPECT_NE(e.find("v.nii"), std::string::npos) << e;
}

TEST(TiffRefuses, PagesOrSlicesOfMixedSizeOrTypeNamingThem) {
    const auto dir = test::scratch_dir("tiff-mixed");
    const Volume v = field(9, 7, 3);
    {
        TIFF* tif = TIFFOpen((dir / "size.tif").c_str(), "w");
        write_page(tif, 9, 7, plane_of(v, 0), {});
        write_page(tif, 9, 7, plane_of(v, 1), {});
        write_page(tif, 7, 9, plane_of(v, 2), {});
        TIFFClose(tif);
    }
    std::string e = error_of([&] { io::read_volume_file(dir / "size.tif"); });
    EXPECT_NE(e.find("size.tif page 3"), std::string::npos) << e;
    EXPECT_NE(e.find("7x9"), std::string::npos) << e;
    {
        TIFF* tif = TIFFOpen((dir / "type.tif").c_str(), "w");
        write_page(tif, 9, 7, plane_of(v, 0), {});
        write_page(tif, 9, 7, plane_of(v, 1), TiffOptions::of(Type::u16));
        TIFFClose(tif);
    }
    e = error_of([&] { io::read_volume_file(dir / "type.tif"); });
    EXPECT_NE(e.find("type.tif page 2"), std::string::npos) << e;
    EXPECT_NE(e.find("u16"), std::string::npos) << e;

    std::filesystem::create_directories(dir / "folder");
    write_folder(dir / "folder", v, {"s1.tif", "s2.tif", "s3.tif"});
    Volume other = field(10, 7, 1);
    write_tiff(dir / "folder" / "s2.tif", other);
    e = error_of([&] { io::read_volume_file(dir / "folder"); });
    EXPECT_NE(e.find("s2.tif is 10x7 u8"), std::string::npos) << e;
    write_tiff(dir / "folder" / "s2.tif", field(9, 7, 1), TiffOptions::of(Type::f32));
    e = error_of([&] { io::read_volume_file(dir / "folder"); });
    EXPECT_NE(e.find("s2.tif is 9x7 f32"), std::string::npos) << e;
    EXPECT_EQ(e.find('\n'), std::string::npos) << e;

    // A folder's slice of several pages.
    write_tiff(dir / "folder" / "s2.tif", field(9, 7, 2));
    e = error_of([&] { io::read_volume_file(dir / "folder"); });
    EXPECT_NE(e.find("s2.tif: a slice of several pages"), std::string::npos) << e;
}

TEST(TiffRefuses, ColourNamingTheFileAndPage) {
    const auto dir = test::scratch_dir("tiff-rgb");
    TiffOptions o;
    o.samples_per_pixel = 3;
    write_tiff(dir / "rgb.tif", stack_field(), o);
    const std::string e = error_of([&] { io::read_volume_file(dir / "rgb.tif"); });
    EXPECT_NE(e.find("rgb.tif page 1"), std::string::npos) << e;
    EXPECT_NE(e.find("3 samples per pixel"), std::string::npos) << e;
}

TEST(TiffRefuses, AnImageJHyperstack) {
    const auto dir = test::scratch_dir("tiff-hyper");
    TiffOptions o;
    o.description = "ImageJ=1.53t\nimages=4\nchannels=2\nslices=2\nhyperstack=true\n";
    write_tiff(dir / "h.tif", field(9, 7, 4), o);
    const std::string e = error_of([&] { io::read_volume_file(dir / "h.tif"); });
    EXPECT_NE(e.find("hyperstack of 2 channels"), std::string::npos) << e;
}

TEST(TiffRefuses, ASinglePage) {
    const auto dir = test::scratch_dir("tiff-single");
    write_tiff(dir / "one.tif", field(9, 7, 1));
    std::string e = error_of([&] { io::read_volume_file(dir / "one.tif"); });
    EXPECT_NE(e.find("one.tif: a single page"), std::string::npos) << e;
    std::filesystem::create_directories(dir / "folder");
    write_tiff(dir / "folder" / "only.tif", field(9, 7, 1));
    e = error_of([&] { io::read_volume_file(dir / "folder"); });
    EXPECT_NE(e.find("a single .tif or .tiff slice"), std::string::npos) << e;
}

// Every cut of a file is refused with one line naming it, never a crash;
// and so is every file with one byte changed, unless it still reads.
TEST(TiffRefuses, TruncatedOrCorruptFilesWithOneLineNamingThem) {
    const auto dir = test::scratch_dir("tiff-truncated");
    const Volume v = stack_field();
    for (std::uint16_t compression : {COMPRESSION_NONE, COMPRESSION_ADOBE_DEFLATE, COMPRESSION_LZW})
        for (bool tiled : {false, true}) {
            TiffOptions o;
            o.type = Type::i16, o.compression = compression, o.tiled = tiled;
            write_tiff(dir / "whole.tif", v, o);
            std::ifstream in(dir / "whole.tif", std::ios::binary);
            const std::string bytes((std::istreambuf_iterator<char>(in)), {});
            const std::size_t step = std::max<std::size_t>(1, bytes.size() / 97);
            for (std::size_t cut = 0; cut < bytes.size(); cut += step) {
                test::write_bytes(dir / "cut.tif", bytes.substr(0, cut));
                const std::string e = error_of([&] { io::read_volume_file(dir / "cut.tif"); });
                EXPECT_NE(e, "(no error)") << "cut at " << cut << " of " << bytes.size();
                EXPECT_NE(e.find("cut.tif"), std::string::npos) << e;
                EXPECT_EQ(e.find('\n'), std::string::npos) << e;
            }
            for (std::size_t at = 0; at < bytes.size(); at += step) {
                std::string changed = bytes;
                changed[at] = char(changed[at] ^ 0x5a);
                try {
                    io::parse_tiff(changed, "changed.tif");
                } catch (const Error& e) {
                    EXPECT_NE(std::string(e.what()).find("changed.tif"), std::string::npos) << e.what();
                    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
                }
            }
        }
    EXPECT_NE(error_of([&] { io::parse_tiff("II*\0", "tiny.tif"); }).find("tiny.tif"), std::string::npos);
    EXPECT_NE(error_of([&] { io::parse_tiff("P5 not a tiff", "pgm.tif"); }).find("not a TIFF"), std::string::npos);
}

// The fuzzer's seeds (tests/fuzz/corpus/tiff/, written with tifffile and
// tiffcp) hold the corpus's grid: sample (i, j, k) = i + 10 j + 100 k on
// 4 x 3 x 2, spacing (0.5, 2) in x and y where the file gives it, z 3 with ImageJ's.
TEST(TiffCorpus, SeedsHoldTheCorpusGrid) {
    int seeds = 0;
    for (const auto& e : std::filesystem::directory_iterator(std::filesystem::path(VKISO_TESTS_DIR) / "fuzz/corpus/tiff")) {
        const std::string file = e.path().filename().string();
        if (file.rfind("valid-", 0) != 0) continue;
        ++seeds;
        const Volume v = io::read_volume(e.path());
        ASSERT_EQ(v.nx, 4u) << file;
        ASSERT_EQ(v.ny, 3u) << file;
        ASSERT_EQ(v.nz, 2u) << file;
        for (std::size_t k = 0; k < 2; ++k)
            for (std::size_t j = 0; j < 3; ++j)
                for (std::size_t i = 0; i < 4; ++i) ASSERT_EQ(v.at(i, j, k), float(i + 10 * j + 100 * k)) << file;
        const bool imagej = file.find("imagej") != std::string::npos, cm = file.find("-cm") != std::string::npos;
        EXPECT_EQ(v.spacing, imagej ? glm::vec3(0.5f, 2.0f, 3.0f) : cm ? glm::vec3(0.5f, 2.0f, 1.0f) : glm::vec3(1.0f)) << file;
    }
    EXPECT_GE(seeds, 5);
}

constexpr const char* kCh2 = "/usr/share/mricron/templates/ch2.nii.gz";

TEST(TiffRealData, Ch2WrittenAsATiffStackReadsAsItsNifti) {
    if (!std::filesystem::exists(kCh2)) GTEST_SKIP() << kCh2 << " is missing: install mricron-data";
    const Volume ch2 = io::read_volume(kCh2);
    ASSERT_EQ(ch2.type, SampleType::u8);
    Volume as_floats = ch2;
    as_floats.samples = test::floats_of(ch2);
    const auto dir = test::scratch_dir("tiff-ch2");
    TiffOptions o;
    o.compression = COMPRESSION_ADOBE_DEFLATE, o.rows_per_strip = 32;
    write_tiff(dir / "ch2.tif", as_floats, o);
    std::filesystem::create_directories(dir / "slices");
    std::vector<std::string> names;
    for (std::size_t k = 0; k < ch2.nz; ++k) names.push_back("ch2_" + std::to_string(k) + ".tif");
    write_folder(dir / "slices", as_floats, names);
    for (const auto& p : {dir / "ch2.tif", dir / "slices"}) {
        const io::VolumeFile f = io::read_volume_file(p);
        EXPECT_EQ(f.volume.type, SampleType::u8) << p;
        EXPECT_EQ(f.volume.nx, ch2.nx);
        EXPECT_EQ(f.volume.ny, ch2.ny);
        EXPECT_EQ(f.volume.nz, ch2.nz);
        EXPECT_TRUE(f.volume.typed == ch2.typed) << p;
    }
}

TEST(TiffCli, ExtractAndInfoReadAStackAndAFolder) {
    const auto dir = test::scratch_dir("tiff-cli");
    const Volume v = field(9, 7, 6);
    write_tiff(dir / "stack.tif", v);
    std::filesystem::create_directories(dir / "slices");
    write_folder(dir / "slices", v, {"1.tif", "2.tif", "3.tif", "4.tif", "5.tif", "6.tif"});
    test::write_nrrd(dir / "v.nrrd", v, {Type::u8, false, false, false, false});
    const auto want = nlohmann::json::parse(
        test::run_cli("extract -q " + (dir / "v.nrrd").string() + " --iso 150.5 --device cpu --json").out);
    for (const auto& in : {dir / "stack.tif", dir / "slices"}) {
        const auto r = test::run_cli("extract -q " + in.string() + " --iso 150.5 --device cpu --json -o " +
                                     (dir / "x.ply").string());
        ASSERT_EQ(r.exit_code, 0) << r.err;
        const auto j = nlohmann::json::parse(r.out);
        EXPECT_EQ(j["triangles"], want["triangles"]) << in;
        EXPECT_GT(j["triangles"].get<long>(), 0);
        EXPECT_TRUE(std::filesystem::exists(dir / "x.ply"));
        const auto info = test::run_cli("info -q " + in.string());
        ASSERT_EQ(info.exit_code, 0) << info.err;
        EXPECT_NE(info.out.find("TIFF, u8"), std::string::npos) << info.out;
    }
    const auto spaced = test::run_cli("info -q --json --spacing 2,3,4 " + (dir / "stack.tif").string());
    ASSERT_EQ(spaced.exit_code, 0) << spaced.err;
    EXPECT_EQ(nlohmann::json::parse(spaced.out)["spacing"], nlohmann::json({2.0, 3.0, 4.0}));
    const auto refused = test::run_cli("info -q --spacing 2,3,4 " + (dir / "v.nrrd").string());
    EXPECT_NE(refused.exit_code, 0);
    EXPECT_TRUE(test::one_line(refused.err)) << refused.err;
    EXPECT_NE(refused.err.find("--spacing"), std::string::npos) << refused.err;
}

}  // namespace
}  // namespace vkiso
