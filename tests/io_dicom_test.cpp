// DICOM series (issue 28): series written by tests/write_dicom.py (pydicom,
// then GDCM's gdcmconv for the compressed transfer syntaxes) are read back
// sample for sample, in every syntax, shuffled, two in a folder, with a
// missing slice, tilted, rescaled, and as one enhanced multi-frame file.
#include "cli_runner.hpp"
#include "io_volume_files.hpp"

#include <io/volume/volume_readers.hpp>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

namespace vkiso {
namespace {

namespace fs = std::filesystem;
using test::floats_of;
using test::run_cli;
using test::run_shell;
using test::scratch_dir;

constexpr const char* kCh2 = "/usr/share/mricron/templates/ch2.nii.gz";

// A series to write: the samples (x fastest) and the JSON spec the script
// takes (tests/write_dicom.py documents its fields).
struct SeriesSpec {
    std::array<std::size_t, 3> dims{};
    std::string dtype = "uint16";
    std::vector<std::int64_t> samples;
    nlohmann::json extra = nlohmann::json::object();
};

bool have_writer() {
    return run_shell("/usr/bin/python3 -c 'import pydicom, numpy' && command -v gdcmconv").exit_code == 0;
}

void write_series(const fs::path& out, const SeriesSpec& s, const fs::path& scratch) {
    const fs::path raw = scratch / (out.filename().string() + ".raw");
    {
        std::ofstream f(raw, std::ios::binary);
        for (std::int64_t v : s.samples) {
            if (s.dtype == "uint8") { const auto x = std::uint8_t(v); f.write(reinterpret_cast<const char*>(&x), 1); }
            else if (s.dtype == "int8") { const auto x = std::int8_t(v); f.write(reinterpret_cast<const char*>(&x), 1); }
            else if (s.dtype == "uint16") { const auto x = std::uint16_t(v); f.write(reinterpret_cast<const char*>(&x), 2); }
            else if (s.dtype == "int16") { const auto x = std::int16_t(v); f.write(reinterpret_cast<const char*>(&x), 2); }
            else { const auto x = std::int32_t(v); f.write(reinterpret_cast<const char*>(&x), 4); }
        }
    }
    nlohmann::json j = {{"out", out.string()},
                        {"raw", raw.string()},
                        {"dims", s.dims},
                        {"dtype", s.dtype},
                        {"iop", {1, 0, 0, 0, 1, 0}},
                        {"ipp0", {-10, -20, 30}},
                        {"step", {0, 0, 2.5}},
                        {"spacing", {0.5, 0.75}},
                        {"series_uid", "1.2.826.0.1.3680043.8.498.10"}};
    j.update(s.extra);
    const fs::path spec = scratch / (out.filename().string() + ".json");
    std::ofstream(spec) << j.dump();
    const auto r = run_shell("/usr/bin/python3 " VKISO_TESTS_DIR "/write_dicom.py " + spec.string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
}

SeriesSpec random_series(std::array<std::size_t, 3> dims, std::string dtype, std::int64_t lo, std::int64_t hi,
                         unsigned seed) {
    SeriesSpec s;
    s.dims = dims;
    s.dtype = std::move(dtype);
    std::mt19937 rng(seed);
    std::uniform_int_distribution<std::int64_t> d(lo, hi);
    s.samples.resize(dims[0] * dims[1] * dims[2]);
    for (auto& v : s.samples) v = d(rng);
    return s;
}

// The default frame (IOP 1,0,0,0,1,0): LPS x and y become RAS -x, -y, so
// the reader flips x and y; sample (i, j, k) of the file is at
// (nx-1-i, ny-1-j, k) in memory.
// The samples stay as each file stores them (rows and columns); only the
// slices are ordered, by position.
double file_sample_at(const SeriesSpec& s, std::size_t i, std::size_t j, std::size_t k) {
    return double(s.samples[(k * s.dims[1] + j) * s.dims[0] + i]);
}

// The volume's index-to-world matrix (RAS) as columns and translation.
void expect_frame(const Volume& v, glm::dvec3 x, glm::dvec3 y, glm::dvec3 z, glm::dvec3 t) {
    const glm::dmat4 m = index_to_world(v.unchecked_view());
    const glm::dvec3 want[4] = {x, y, z, t};
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 3; ++r) EXPECT_NEAR(m[c][r], want[c][r], 1e-9) << "column " << c << " row " << r;
}

void expect_samples(const Volume& v, const SeriesSpec& s, double slope = 1, double inter = 0) {
    ASSERT_EQ(v.nx, s.dims[0]);
    ASSERT_EQ(v.ny, s.dims[1]);
    ASSERT_EQ(v.nz, s.dims[2]);
    for (std::size_t k = 0; k < v.nz; ++k)
        for (std::size_t j = 0; j < v.ny; ++j)
            for (std::size_t i = 0; i < v.nx; ++i)
                ASSERT_EQ(double(v.at(i, j, k)), double(float(file_sample_at(s, i, j, k) * slope + inter)))
                    << i << "," << j << "," << k;
}

class Dicom : public ::testing::Test {
protected:
    void SetUp() override {
        if (!have_writer()) GTEST_SKIP() << "needs /usr/bin/python3 with pydicom and numpy, and gdcmconv (libgdcm-tools)";
        dir_ = scratch_dir(::testing::UnitTest::GetInstance()->current_test_info()->name());
    }
    void TearDown() override {
        if (!dir_.empty()) fs::remove_all(dir_);
    }
    fs::path dir_;
};

TEST_F(Dicom, EveryTransferSyntaxReadsTheSameSamples) {
    // 40 x 36: JPEG 2000 (OpenJPEG) wants a few resolution levels' worth.
    const SeriesSpec s = random_series({40, 36, 5}, "uint16", 0, 4095, 1);
    for (const std::string syntax : {"explicit", "implicit", "big", "rle", "jpeg", "jpegls", "j2k"}) {
        SCOPED_TRACE(syntax);
        SeriesSpec t = s;
        t.extra = {{"syntax", syntax}, {"bits_stored", 12}};
        write_series(dir_ / syntax, t, dir_);
        const io::VolumeFile f = io::read_volume_file(dir_ / syntax);
        EXPECT_EQ(f.volume.type, SampleType::u16);
        EXPECT_EQ(f.stored, io::StoredType::u16);
        EXPECT_NE(f.format.find("DICOM"), std::string::npos) << f.format;
        expect_samples(f.volume, s);
        // LPS rows and columns along +x and +y are RAS -x and -y, from (10, 20, 30).
        expect_frame(f.volume, {-0.75, 0, 0}, {0, -0.5, 0}, {0, 0, 2.5}, {10, 20, 30});
    }
}

TEST_F(Dicom, ShuffledFileNamesAreSortedByPosition) {
    SeriesSpec s = random_series({6, 5, 9}, "int16", -2000, 2000, 2);
    s.extra = {{"shuffle", 7}, {"step", {0, 0, -1.5}}};  // descending positions, names shuffled
    write_series(dir_ / "s", s, dir_);
    const io::VolumeFile f = io::read_volume_file(dir_ / "s");
    ASSERT_EQ(f.volume.type, SampleType::i16);
    // Sorted along the normal (+z): slice k of the file is at 30 - 1.5 k, so
    // memory plane k holds file slice nz-1-k.
    for (std::size_t k = 0; k < 9; ++k)
        for (std::size_t j = 0; j < 5; ++j)
            for (std::size_t i = 0; i < 6; ++i)
                ASSERT_EQ(f.volume.at(i, j, k), float(file_sample_at(s, i, j, 8 - k)));
    expect_frame(f.volume, {-0.75, 0, 0}, {0, -0.5, 0}, {0, 0, 1.5}, {10, 20, 30 - 8 * 1.5});
    // Any one file reads the whole series.
    const io::VolumeFile one = io::read_volume_file(dir_ / "s" / "IM00003.dcm");
    EXPECT_EQ(one.volume.nz, 9u);
    EXPECT_EQ(one.volume.typed, f.volume.typed);
}

TEST_F(Dicom, IntegerRescaleGivesExactIntegers) {
    // u16 12 bits, slope 1, intercept -1024 (CT): i16, exactly.
    SeriesSpec ct = random_series({7, 6, 4}, "uint16", 0, 4095, 3);
    ct.extra = {{"bits_stored", 12}, {"slope", 1}, {"intercept", -1024}};
    write_series(dir_ / "ct", ct, dir_);
    const io::VolumeFile f = io::read_volume_file(dir_ / "ct");
    EXPECT_EQ(f.stored, io::StoredType::u16);
    EXPECT_EQ(f.volume.type, SampleType::i16);
    expect_samples(f.volume, ct, 1, -1024);
    // Slope 2 on 14 bits stays within u16 but not i16: u16.
    SeriesSpec u = random_series({7, 6, 4}, "uint16", 0, 16383, 4);
    u.extra = {{"bits_stored", 14}, {"slope", 4}, {"intercept", 3}};
    write_series(dir_ / "u", u, dir_);
    const io::VolumeFile g = io::read_volume_file(dir_ / "u");
    EXPECT_EQ(g.volume.type, SampleType::u16);
    expect_samples(g.volume, u, 4, 3);
}

TEST_F(Dicom, FractionalOrPerSliceRescaleGivesFloats) {
    SeriesSpec s = random_series({5, 4, 3}, "int16", -1000, 1000, 5);
    s.extra = {{"slope", 0.25}, {"intercept", -7.5}};
    write_series(dir_ / "frac", s, dir_);
    const io::VolumeFile f = io::read_volume_file(dir_ / "frac");
    EXPECT_EQ(f.volume.type, SampleType::f32);
    expect_samples(f.volume, s, 0.25, -7.5);
    // Slopes that differ between slices (PET): each slice its own, f32.
    SeriesSpec p = random_series({5, 4, 3}, "uint16", 0, 30000, 6);
    p.extra = {{"slopes", {1, 2, 3}}, {"intercepts", {0, 0, 0}}};
    write_series(dir_ / "pet", p, dir_);
    const io::VolumeFile g = io::read_volume_file(dir_ / "pet");
    EXPECT_EQ(g.volume.type, SampleType::f32);
    for (std::size_t k = 0; k < 3; ++k)
        EXPECT_EQ(g.volume.at(1, 2, k), float(file_sample_at(p, 1, 2, k) * double(k + 1)));
}

TEST_F(Dicom, TwoSeriesInAFolderAreRefusedWithoutSeries) {
    SeriesSpec a = random_series({5, 4, 3}, "uint16", 0, 100, 7);
    a.extra = {{"series_uid", "1.2.3.100"}, {"prefix", "A"}, {"description", "first"}};
    SeriesSpec b = random_series({6, 4, 4}, "uint16", 0, 100, 8);
    b.extra = {{"series_uid", "1.2.3.200"}, {"prefix", "B"}, {"description", "second"}, {"out", (dir_ / "two").string()}};
    write_series(dir_ / "two", a, dir_);
    b.extra["out"] = (dir_ / "two").string();
    write_series(dir_ / "two_b", b, dir_);
    try {
        io::read_volume_file(dir_ / "two");
        FAIL() << "two series were read without --series";
    } catch (const Error& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("1.2.3.100"), std::string::npos) << m;
        EXPECT_NE(m.find("1.2.3.200"), std::string::npos) << m;
        EXPECT_NE(m.find("--series"), std::string::npos) << m;
        EXPECT_TRUE(test::one_line(m + "\n")) << m;
    }
    EXPECT_EQ(io::read_volume_file(dir_ / "two", nullptr, {}, "1.2.3.200").volume.nx, 6u);
    EXPECT_EQ(io::read_volume_file(dir_ / "two", nullptr, {}, "1.2.3.100").volume.nx, 5u);
    // A file of a series reads its own series.
    EXPECT_EQ(io::read_volume_file(dir_ / "two" / "B00001.dcm").volume.nz, 4u);
    const auto list = io::list_dicom_series(dir_ / "two");
    ASSERT_EQ(list.size(), 2u);
    EXPECT_EQ(list[0].uid, "1.2.3.100");
    EXPECT_EQ(list[0].description, "first");
    EXPECT_EQ(list[1].slices, 4u);
    EXPECT_THROW(io::read_volume_file(dir_ / "two", nullptr, {}, "9.9"), Error);
}

TEST_F(Dicom, AMissingSliceIsRefusedNamingTheGap) {
    SeriesSpec s = random_series({5, 4, 6}, "uint16", 0, 100, 9);
    s.extra = {{"skip", {3}}};
    write_series(dir_ / "gap", s, dir_);
    try {
        io::read_volume_file(dir_ / "gap");
        FAIL() << "a series with a missing slice was read";
    } catch (const Error& e) {
        const std::string m = e.what();
        // Slices 2 and 4 are at 35 and 40 mm, 5 mm apart; the gap is 2.5 mm.
        EXPECT_NE(m.find("35 mm"), std::string::npos) << m;
        EXPECT_NE(m.find("40 mm"), std::string::npos) << m;
        EXPECT_NE(m.find("2.5 mm"), std::string::npos) << m;
        EXPECT_NE(m.find("missing"), std::string::npos) << m;
    }
}

TEST_F(Dicom, AGantryTiltIsAnObliqueFrame) {
    SeriesSpec s = random_series({6, 5, 4}, "int16", -100, 100, 10);
    // Rows along LPS x, columns along y tilted by 15 degrees about x; slices
    // step along z (not along the normal): a sheared frame.
    const double c = std::cos(15 * M_PI / 180), sn = std::sin(15 * M_PI / 180);
    s.extra = {{"iop", {1, 0, 0, 0, c, -sn}}, {"step", {0, 0, 2}}, {"ipp0", {1, 2, 3}}};
    write_series(dir_ / "tilt", s, dir_);
    const io::VolumeFile f = io::read_volume_file(dir_ / "tilt");
    // Index to world, RAS: columns are (-0.75, 0, 0), (0, -0.5c, -0.5 s), (0, 0, 2); origin (-1, -2, 3).
    const std::array<std::array<double, 4>, 4> expected = {{{-0.75, 0, 0, -1},
                                                            {0, -0.5 * c, 0, -2},
                                                            {0, -0.5 * sn, 2, 3},
                                                            {0, 0, 0, 1}}};
    for (int r = 0; r < 4; ++r)
        for (int q = 0; q < 4; ++q)
            EXPECT_NEAR(f.world.matrix[r][q], expected[r][q], 1e-6) << r << "," << q;
}

TEST_F(Dicom, EnhancedMultiFrameFileIsRead) {
    SeriesSpec s = random_series({6, 5, 7}, "uint16", 0, 4000, 11);
    s.extra = {{"multiframe", true}, {"shuffle", 5}, {"bits_stored", 12}, {"slope", 1}, {"intercept", -1000}};
    write_series(dir_ / "mf", s, dir_);
    const io::VolumeFile f = io::read_volume_file(dir_ / "mf" / "IM.dcm");
    EXPECT_EQ(f.volume.type, SampleType::i16);
    expect_samples(f.volume, s, 1, -1000);
    // And compressed (each frame a fragment of its own), through the folder.
    for (const std::string syntax : {"jpegls", "rle", "j2k"}) {
        SCOPED_TRACE(syntax);
        SeriesSpec t = random_series({40, 36, 3}, "uint16", 0, 4000, 12);  // OpenJPEG wants some size
        t.extra = s.extra;
        t.extra["syntax"] = syntax;
        write_series(dir_ / ("mf" + syntax), t, dir_);
        expect_samples(io::read_volume_file(dir_ / ("mf" + syntax)).volume, t, 1, -1000);
    }
}

TEST_F(Dicom, PlanesReadOnlyTheirSlices) {
    const SeriesSpec s = random_series({5, 4, 8}, "uint16", 0, 1000, 12);
    write_series(dir_ / "p", s, dir_);
    const io::VolumeFile whole = io::read_volume_file(dir_ / "p");
    const io::VolumeFile head = io::read_volume_planes(dir_ / "p", nullptr, {});
    EXPECT_EQ(head.volume.type, SampleType::u16);
    EXPECT_EQ(head.grid[2], 8u);
    EXPECT_EQ(head.volume.size(), 0u);
    const io::VolumeFile part = io::read_volume_planes(dir_ / "p", nullptr, {2, 5});
    ASSERT_EQ(part.volume.nz, 3u);
    for (std::size_t k = 0; k < 3; ++k)
        for (std::size_t j = 0; j < 4; ++j)
            for (std::size_t i = 0; i < 5; ++i) ASSERT_EQ(part.volume.at(i, j, k), whole.volume.at(i, j, k + 2));
    // The last slice's pixel data cut short: the whole series is refused, a
    // span without it still reads (its pixels are never decoded).
    const fs::path last = dir_ / "p" / "IM00007.dcm";
    fs::resize_file(last, fs::file_size(last) - 10);
    EXPECT_THROW(io::read_volume_file(dir_ / "p"), Error);
    EXPECT_EQ(io::read_volume_planes(dir_ / "p", nullptr, {0, 3}).volume.nz, 3u);
}

TEST_F(Dicom, BadInputIsOneLineError) {
    const fs::path empty = dir_ / "empty";
    fs::create_directories(empty);
    std::ofstream(empty / "junk.dcm") << "not dicom at all";
    try {
        io::read_volume_file(empty);
        FAIL();
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("no DICOM images"), std::string::npos) << e.what();
    }
    EXPECT_THROW(io::read_volume_file(empty / "junk.dcm"), Error);
    // One slice is not a volume.
    SeriesSpec s = random_series({5, 4, 1}, "uint16", 0, 100, 13);
    write_series(dir_ / "one", s, dir_);
    EXPECT_THROW(io::read_volume_file(dir_ / "one"), Error);
    // Slices of different sizes in one series.
    SeriesSpec a = random_series({5, 4, 2}, "uint16", 0, 100, 14), b = random_series({6, 4, 2}, "uint16", 0, 100, 15);
    b.extra = {{"prefix", "B"}, {"ipp0", {-10, -20, 40}}, {"out", (dir_ / "mixed").string()}};
    write_series(dir_ / "mixed", a, dir_);
    write_series(dir_ / "mixed_b", b, dir_);
    try {
        io::read_volume_file(dir_ / "mixed");
        FAIL();
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("different sizes"), std::string::npos) << e.what();
    }
}

// ch2 as a DICOM series, sample for sample against its NIfTI, and the
// timing the issue asks for: the series against the same samples from an
// uncompressed NIfTI.
TEST_F(Dicom, Ch2SeriesEqualsItsNifti) {
    if (!fs::exists(kCh2)) GTEST_SKIP() << kCh2 << " is missing: install mricron-data (scripts/install-deps.sh)";
    const fs::path nii = dir_ / "ch2.nii";
    ASSERT_EQ(run_shell("gzip -dc " + std::string(kCh2) + " > " + nii.string()).exit_code, 0);
    const io::VolumeFile n = io::read_volume_file(nii);
    const Volume& v = n.volume;
    ASSERT_EQ(v.frame, glm::dmat4(1.0));  // RAS with positive steps: spacing and origin hold it
    SeriesSpec s;
    s.dims = {v.nx, v.ny, v.nz};
    s.dtype = v.type == SampleType::u8 ? "uint8" : v.type == SampleType::i16 ? "int16" : "uint16";
    ASSERT_TRUE(v.type == SampleType::u8 || v.type == SampleType::i16 || v.type == SampleType::u16);
    const std::vector<float> values = floats_of(v);
    s.samples.assign(values.begin(), values.end());
    // RAS +x, +y are LPS -x, -y: rows along LPS (-1, 0, 0), columns (0, -1, 0).
    s.extra = {{"iop", {-1, 0, 0, 0, -1, 0}},
               {"ipp0", {-v.origin.x, -v.origin.y, v.origin.z}},
               {"step", {0, 0, v.spacing.z}},
               {"spacing", {v.spacing.y, v.spacing.x}},
               {"shuffle", 1}};
    write_series(dir_ / "ch2", s, dir_);
    const io::VolumeFile d = io::read_volume_file(dir_ / "ch2");
    EXPECT_EQ(d.volume.type, v.type);
    EXPECT_EQ(d.volume.typed, v.typed);
    EXPECT_EQ(d.volume.spacing, v.spacing);
    EXPECT_EQ(d.volume.origin, v.origin);

    using Clock = std::chrono::steady_clock;
    auto best = [](auto&& read) {
        double b = 1e9;
        for (int r = 0; r < 7; ++r) {
            const auto t = Clock::now();
            read();
            b = std::min(b, std::chrono::duration<double>(Clock::now() - t).count());
        }
        return b;
    };
    const double nifti_s = best([&] { io::read_volume_file(nii); });
    const double dicom_s = best([&] { io::read_volume_file(dir_ / "ch2"); });
    std::printf("ch2 %zux%zux%zu %s: uncompressed NIfTI %.2f ms, DICOM series of %zu files %.2f ms (%.2fx), best of 7\n",
                v.nx, v.ny, v.nz, std::string(sample_type_name(v.type)).c_str(), nifti_s * 1e3, v.nz,
                dicom_s * 1e3, dicom_s / nifti_s);
}

TEST_F(Dicom, CliExtractsAndListsSeries) {
    SeriesSpec a = random_series({8, 8, 6}, "uint16", 0, 1000, 16);
    a.extra = {{"series_uid", "1.2.3.300"}, {"prefix", "A"}, {"description", "alpha"}};
    write_series(dir_ / "cli", a, dir_);
    const auto one = run_cli("extract " + (dir_ / "cli").string() + " --iso 500 -q -o " + (dir_ / "x.ply").string() +
                             " --device cpu --json");
    ASSERT_EQ(one.exit_code, 0) << one.err;
    EXPECT_TRUE(fs::exists(dir_ / "x.ply"));
    const auto info_one = run_cli("info -q " + (dir_ / "cli").string());
    ASSERT_EQ(info_one.exit_code, 0) << info_one.err;
    EXPECT_NE(info_one.out.find("DICOM"), std::string::npos) << info_one.out;

    SeriesSpec b = random_series({8, 8, 3}, "uint16", 0, 1000, 17);
    b.extra = {{"series_uid", "1.2.3.400"}, {"prefix", "B"}, {"description", "beta"}, {"out", (dir_ / "cli").string()}};
    write_series(dir_ / "cli_b", b, dir_);
    const auto info = run_cli("info -q " + (dir_ / "cli").string());
    ASSERT_EQ(info.exit_code, 0) << info.err;
    EXPECT_NE(info.out.find("1.2.3.300"), std::string::npos) << info.out;
    EXPECT_NE(info.out.find("1.2.3.400"), std::string::npos) << info.out;
    EXPECT_NE(info.out.find("beta"), std::string::npos) << info.out;
    const auto refused = run_cli("extract " + (dir_ / "cli").string() + " --iso 500 -q -o " +
                                 (dir_ / "y.ply").string() + " --device cpu");
    EXPECT_NE(refused.exit_code, 0);
    EXPECT_NE(refused.err.find("--series"), std::string::npos) << refused.err;
    const auto chosen = run_cli("extract " + (dir_ / "cli").string() + " --series 1.2.3.400 --iso 500 -q -o " +
                                (dir_ / "y.ply").string() + " --device cpu --json");
    ASSERT_EQ(chosen.exit_code, 0) << chosen.err;
    const auto info_chosen = run_cli("info -q --json --series 1.2.3.400 " + (dir_ / "cli").string());
    ASSERT_EQ(info_chosen.exit_code, 0) << info_chosen.err;
    EXPECT_EQ(nlohmann::json::parse(info_chosen.out)["dims"][2], 3);
}

}  // namespace
}  // namespace vkiso
