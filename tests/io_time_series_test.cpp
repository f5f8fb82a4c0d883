// Time series (issue 28): a 4-D NIfTI (dim[4] volumes) and a 4-D NRRD (one
// axis not spatial, wherever it lies) read one volume at a time, each as the
// 3-D file of that volume reads; `extract --volume all` writes one mesh per
// volume, each the bytes `extract` writes of that 3-D file, on cpu and on
// lavapipe alike.
#include "cli_runner.hpp"
#include "gpu_test_env.hpp"
#include "io_volume_files.hpp"

#include <io/volume/volume_readers.hpp>

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

namespace vkiso {
namespace {

constexpr std::size_t kFrames = 4;

// Volume t of the series: the test field, brighter by 9 per volume, so each
// volume's surface differs.
Volume frame_field(std::size_t t) {
    Volume v = test::placed_field();
    for (float& s : v.samples) s += float(9 * t);
    return v;
}

// Every volume's samples, one volume after another.
std::vector<float> series_samples(std::size_t frames = kFrames) {
    std::vector<float> all;
    for (std::size_t t = 0; t < frames; ++t) {
        const Volume v = frame_field(t);
        all.insert(all.end(), v.samples.begin(), v.samples.end());
    }
    return all;
}

test::NiftiOptions series_options(int version, test::Type type, bool gz, bool big_endian = false) {
    test::NiftiOptions o = test::nifti_placed(test::placed_field(), version, type, big_endian, gz);
    o.dim0 = 4;
    o.more_dims[0] = std::int64_t(kFrames);
    return o;
}

void write_series_nifti(const std::filesystem::path& p, const test::NiftiOptions& o) {
    test::write_bytes(p, test::nifti_bytes(test::placed_field(), series_samples(std::size_t(o.more_dims[0])), o));
}

std::string read_text(const std::filesystem::path& p) {
    std::ifstream f(p, std::ios::binary);
    std::stringstream s;
    s << f.rdbuf();
    return s.str();
}

void expect_frame(const io::VolumeFile& f, std::size_t t, const std::string& what) {
    const Volume want = frame_field(t);
    EXPECT_EQ(f.frames, kFrames) << what;
    ASSERT_EQ(f.volume.nx, want.nx) << what;
    ASSERT_EQ(f.volume.nz, want.nz) << what;
    EXPECT_EQ(test::floats_of(f.volume), want.samples) << what << " volume " << t;
}

TEST(TimeSeries, NiftiVolumesReadAsTheir3dFiles) {
    const auto dir = test::scratch_dir("ts-nifti");
    struct Case {
        int version;
        test::Type type;
        bool gz, big_endian;
        double slope;
    };
    for (const Case& c : {Case{1, test::Type::i16, false, false, 0}, Case{1, test::Type::u16, true, true, 0},
                          Case{2, test::Type::f64, false, true, 0}, Case{2, test::Type::f64, true, false, 0},
                          Case{1, test::Type::i16, true, false, 1}}) {
        test::NiftiOptions o = series_options(c.version, c.type, c.gz, c.big_endian);
        o.slope = c.slope;  // a scaled file: converted to f32, through the other gzip path
        const auto series = dir / (std::string("s") + test::type_name(c.type) + (c.gz ? ".nii.gz" : ".nii"));
        write_series_nifti(series, o);
        const std::string what = series.filename().string() + " v" + std::to_string(c.version);
        for (std::size_t t = 0; t < kFrames; ++t) {
            const io::VolumeFile f = io::read_volume_file(series, nullptr, {}, {}, t);
            expect_frame(f, t, what);
            // The same frame (matrix) as the 3-D file of that volume.
            test::NiftiOptions o3 = o;
            o3.dim0 = 3, o3.more_dims[0] = 1;
            const auto single = dir / ("one" + std::string(c.gz ? ".nii.gz" : ".nii"));
            test::write_nifti(single, frame_field(t), o3);
            const io::VolumeFile one = io::read_volume_file(single);
            EXPECT_EQ(f.world.matrix, one.world.matrix) << what;
            EXPECT_EQ(f.volume.type, one.volume.type) << what;
            EXPECT_EQ(one.frames, 1u);
            // Some planes of volume t: those planes of it.
            const io::VolumeFile part = io::read_volume_planes(series, nullptr, {2, 4}, {}, t);
            const std::vector<float> all = test::floats_of(f.volume), some = test::floats_of(part.volume);
            const std::size_t plane = f.volume.nx * f.volume.ny;
            EXPECT_EQ(some, std::vector<float>(all.begin() + 2 * plane, all.begin() + 4 * plane)) << what;
        }
        // The header alone needs no volume, and says how many there are.
        EXPECT_EQ(io::read_volume_planes(series, nullptr, {}).frames, kFrames);
    }
}

TEST(TimeSeries, RefusalsNameTheSeries) {
    const auto dir = test::scratch_dir("ts-refuse");
    const auto series = dir / "s.nii";
    write_series_nifti(series, series_options(1, test::Type::i16, false));
    auto message = [](auto&& read) -> std::string {
        try {
            read();
        } catch (const Error& e) {
            return e.what();
        }
        return "(no error)";
    };
    const std::string none = message([&] { io::read_volume_file(series); });
    EXPECT_NE(none.find("time series of 4 volumes"), std::string::npos) << none;
    EXPECT_NE(none.find("--volume T"), std::string::npos) << none;
    EXPECT_NE(none.find("all"), std::string::npos) << none;
    const std::string beyond = message([&] { io::read_volume_file(series, nullptr, {}, {}, 4); });
    EXPECT_NE(beyond.find("volume 4 asked for"), std::string::npos) << beyond;
    EXPECT_NE(beyond.find("0 to 3"), std::string::npos) << beyond;
    // Axes 5 to 7 beyond 1: refused, naming the axis.
    test::NiftiOptions o = series_options(1, test::Type::i16, false);
    o.dim0 = 5, o.more_dims[0] = 2, o.more_dims[1] = 2;
    test::write_bytes(dir / "five.nii", test::nifti_bytes(test::placed_field(), series_samples(4), o));
    const std::string five = message([&] { io::read_volume_file(dir / "five.nii", nullptr, {}, {}, 0); });
    EXPECT_NE(five.find("dim[5] is 2"), std::string::npos) << five;
    // A 3-D file: volume 0 is the file, volume 1 is refused.
    test::write_nifti(dir / "three.nii", frame_field(0), test::nifti_placed(test::placed_field(), 1, test::Type::i16, false, false));
    EXPECT_EQ(io::read_volume_file(dir / "three.nii", nullptr, {}, {}, 0).volume.size(), frame_field(0).size());
    const std::string three = message([&] { io::read_volume_file(dir / "three.nii", nullptr, {}, {}, 1); });
    EXPECT_NE(three.find("one volume"), std::string::npos) << three;
    test::write_metaimage(dir / "m.mha", frame_field(0), {});
    EXPECT_NE(message([&] { io::read_volume_file(dir / "m.mha", nullptr, {}, {}, 2); }).find("one volume"), std::string::npos);
    // A gzipped series cut short: the volumes before the cut read, the last does not.
    const std::string whole = test::nifti_bytes(test::placed_field(), series_samples(), series_options(1, test::Type::i16, false));
    test::write_bytes(dir / "cut.nii.gz", test::gzip(whole.substr(0, whole.size() - 10)));
    expect_frame(io::read_volume_file(dir / "cut.nii.gz", nullptr, {}, {}, 1), 1, "cut");
    EXPECT_NE(message([&] { io::read_volume_file(dir / "cut.nii.gz", nullptr, {}, {}, 3); }).find("truncated"),
              std::string::npos);
    // And a plain one: no volume reads.
    test::write_bytes(dir / "cut.nii", whole.substr(0, whole.size() - 10));
    EXPECT_NE(message([&] { io::read_volume_file(dir / "cut.nii", nullptr, {}, {}, 0); }).find("truncated"),
              std::string::npos);
}

// A 4-D NRRD whose axis `time_axis` (0: first, interleaved; 3: last) holds
// the volumes; `how`: "none" (its space direction), "kinds" (no space
// directions; spacings), "rast" (a -time space, the axis stepping in time).
void write_series_nrrd(const std::filesystem::path& p, std::size_t time_axis, const std::string& how, bool gz,
                       bool detached = false) {
    const Volume v = test::placed_field();
    const std::array<std::size_t, 3> n = {v.nx, v.ny, v.nz};
    std::vector<float> samples(v.size() * kFrames);
    std::array<std::size_t, 4> sizes{};
    for (std::size_t a = 0, s = 0; a < 4; ++a) sizes[a] = a == time_axis ? kFrames : n[s++];
    for (std::size_t t = 0; t < kFrames; ++t) {
        const Volume f = frame_field(t);
        for (std::size_t k = 0; k < v.nz; ++k)
            for (std::size_t j = 0; j < v.ny; ++j)
                for (std::size_t i = 0; i < v.nx; ++i) {
                    std::array<std::size_t, 4> at{};
                    const std::size_t xyz[3] = {i, j, k};
                    for (std::size_t a = 0, s = 0; a < 4; ++a) at[a] = a == time_axis ? t : xyz[s++];
                    samples[at[0] + sizes[0] * (at[1] + sizes[1] * (at[2] + sizes[2] * at[3]))] = f.at(i, j, k);
                }
    }
    std::string h = "NRRD0004\ntype: short\ndimension: 4\nsizes:";
    for (std::size_t s : sizes) h += " " + std::to_string(s);
    h += "\nendian: little\nencoding: " + std::string(gz ? "gzip" : "raw") + "\n";
    char vec[3][64];
    for (int a = 0; a < 3; ++a)
        std::snprintf(vec[a], sizeof vec[a], how == "rast" ? "(%s%.9g%s,0)" : "(%s%.9g%s)",
                      a == 0 ? "" : a == 1 ? "0," : "0,0,", double(v.spacing[a]), a == 0 ? ",0,0" : a == 1 ? ",0" : "");
    std::string dirs, kinds, spacings;
    for (std::size_t a = 0, s = 0; a < 4; ++a) {
        const bool time = a == time_axis;
        dirs += std::string(a ? " " : "") + (time ? (how == "rast" ? "(0,0,0,2.5)" : "none") : vec[s]);
        kinds += std::string(a ? " " : "") + (time ? (time_axis == 0 ? "vector" : "time") : "domain");
        spacings += std::string(a ? " " : "") + (time ? "nan" : std::to_string(v.spacing[s]));
        if (!time) ++s;
    }
    char origin[128];
    if (how == "kinds") {
        h += "spacings: " + spacings + "\nkinds: " + kinds + "\n";
    } else {
        std::snprintf(origin, sizeof origin, how == "rast" ? "(%.9g,%.9g,%.9g,0)" : "(%.9g,%.9g,%.9g)", double(v.origin.x),
                      double(v.origin.y), double(v.origin.z));
        h += std::string("space: ") + (how == "rast" ? "RAST" : "right-anterior-superior") + "\nspace directions: " + dirs +
             "\nspace origin: " + origin + "\n";
    }
    std::string data = test::encode(samples, test::Type::i16, false);
    if (gz) data = test::gzip(data);
    if (detached) {
        test::write_bytes(p.parent_path() / (p.filename().string() + ".raw"), data);
        test::write_bytes(p, h + "data file: " + p.filename().string() + ".raw\n");
    } else {
        test::write_bytes(p, h + "\n" + data);
    }
}

TEST(TimeSeries, NrrdVolumesWhereverTheAxisLies) {
    const auto dir = test::scratch_dir("ts-nrrd");
    test::write_nrrd(dir / "one.nrrd", frame_field(0), {test::Type::i16});
    const io::VolumeFile one = io::read_volume_file(dir / "one.nrrd");
    for (std::size_t axis : {0u, 1u, 2u, 3u})
        for (const std::string how : {"none", "kinds", "rast"})
            for (bool gz : {false, true})
                for (bool detached : {false, true}) {
                    const auto p = dir / (std::string("s") + (detached ? ".nhdr" : ".nrrd"));
                    write_series_nrrd(p, axis, how, gz, detached);
                    const std::string what = "axis " + std::to_string(axis) + " " + how + (gz ? " gzip" : "") +
                                             (detached ? " detached" : "");
                    for (std::size_t t = 0; t < kFrames; ++t) {
                        const io::VolumeFile f = io::read_volume_file(p, nullptr, {}, {}, t);
                        expect_frame(f, t, what);
                        if (how != "kinds") {
                            EXPECT_EQ(f.world.matrix, one.world.matrix) << what;
                        }
                        const io::VolumeFile part = io::read_volume_planes(p, nullptr, {1, 3}, {}, t);
                        const std::vector<float> all = test::floats_of(f.volume), some = test::floats_of(part.volume);
                        const std::size_t plane = f.volume.nx * f.volume.ny;
                        EXPECT_EQ(some, std::vector<float>(all.begin() + plane, all.begin() + 3 * plane)) << what;
                    }
                    EXPECT_EQ(io::read_volume_planes(p, nullptr, {}).frames, kFrames) << what;
                }
    // No axis that is not spatial, or two: refused.
    test::write_bytes(dir / "flat.nrrd", "NRRD0004\ntype: short\ndimension: 4\nsizes: 2 2 2 2\nendian: little\n"
                                         "encoding: raw\nspace directions: (1,0,0) (0,1,0) (0,0,1) (1,1,1)\n\n" +
                                             std::string(32, '\0'));
    try {
        io::read_volume_file(dir / "flat.nrrd", nullptr, {}, {}, 0);
        ADD_FAILURE() << "a 4-D NRRD with four spatial axes read";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("exactly one axis that is not spatial"), std::string::npos) << e.what();
    }
}

// --- the command line --------------------------------------------------------

TEST(TimeSeriesCli, VolumeAllWritesEachVolumesExtract) {
    const auto dir = test::scratch_dir("ts-cli");
    const auto series = dir / "s.nii.gz";
    write_series_nifti(series, series_options(1, test::Type::i16, true));
    const std::string iso = " --iso 150.5 -q ";
    for (const std::string device : {"cpu", "lavapipe"}) {
        const auto r = test::run_cli("extract " + series.string() + iso + "--device " + device + " --volume all --json -o " +
                                     (dir / (device + "-{t}.ply")).string());
        ASSERT_EQ(r.exit_code, 0) << r.err;
        const auto j = nlohmann::json::parse(r.out);
        EXPECT_EQ(j["frames"], kFrames);
        ASSERT_EQ(j["volumes"].size(), kFrames);
        for (std::size_t t = 0; t < kFrames; ++t) {
            EXPECT_EQ(j["volumes"][t]["volume"], t);
            EXPECT_GT(j["volumes"][t]["triangles"].get<std::size_t>(), 0u);
            // The 3-D file of volume t, in the same frame: the same bytes.
            test::NiftiOptions o3 = series_options(1, test::Type::i16, true);
            o3.dim0 = 3, o3.more_dims[0] = 1;
            const auto single = dir / ("one-" + std::to_string(t) + ".nii.gz");
            test::write_nifti(single, frame_field(t), o3);
            const auto want = dir / ("one-" + std::to_string(t) + ".ply");
            const auto r3 = test::run_cli("extract " + single.string() + iso + "--device cpu --json -o " + want.string());
            ASSERT_EQ(r3.exit_code, 0) << r3.err;
            const auto j3 = nlohmann::json::parse(r3.out);
            EXPECT_EQ(j["volumes"][t]["triangles"], j3["triangles"]);
            EXPECT_DOUBLE_EQ(j["volumes"][t]["area"].get<double>(), j3["area"].get<double>());
            EXPECT_DOUBLE_EQ(j["volumes"][t]["volume_below_iso"].get<double>(), j3["volume_below_iso"].get<double>());
            const std::string got = read_text(dir / (device + "-" + std::to_string(t) + ".ply"));
            EXPECT_FALSE(got.empty());
            EXPECT_TRUE(got == read_text(want)) << device << " volume " << t;
            // --volume T: that volume alone, the same bytes.
            const auto pick = dir / "pick.ply";
            const auto rt = test::run_cli("extract " + series.string() + iso + "--device " + device + " --volume " +
                                          std::to_string(t) + " -o " + pick.string());
            ASSERT_EQ(rt.exit_code, 0) << rt.err;
            EXPECT_TRUE(read_text(pick) == read_text(want)) << device << " --volume " << t;
        }
    }
}

TEST(TimeSeriesCli, RefusalsWriteNothing) {
    const auto dir = test::scratch_dir("ts-cli-refuse");
    const auto series = dir / "s.nii";
    write_series_nifti(series, series_options(1, test::Type::i16, false));
    const std::string base = "extract " + series.string() + " --iso 150.5 -q --device cpu ";
    auto r = test::run_cli(base + "-o " + (dir / "m.ply").string());
    EXPECT_NE(r.exit_code, 0);
    EXPECT_NE(r.err.find("4 volumes"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("--volume"), std::string::npos) << r.err;
    r = test::run_cli(base + "--volume 4 -o " + (dir / "m.ply").string());
    EXPECT_NE(r.exit_code, 0);
    EXPECT_NE(r.err.find("0 to 3"), std::string::npos) << r.err;
    r = test::run_cli(base + "--volume all -o " + (dir / "m.ply").string());
    EXPECT_NE(r.exit_code, 0);
    EXPECT_NE(r.err.find("{t}"), std::string::npos) << r.err;
    r = test::run_cli(base + "--volume x -o " + (dir / "m.ply").string());
    EXPECT_NE(r.exit_code, 0);
    // All or none: a volume that cannot be read leaves no file of the others.
    const std::string whole = test::nifti_bytes(test::placed_field(), series_samples(), series_options(1, test::Type::i16, false));
    test::write_bytes(dir / "cut.nii.gz", test::gzip(whole.substr(0, whole.size() - 10)));
    r = test::run_cli("extract " + (dir / "cut.nii.gz").string() + " --iso 150.5 -q --device cpu --volume all -o " +
                      (dir / "f-{t}.ply").string());
    EXPECT_NE(r.exit_code, 0);
    EXPECT_NE(r.err.find("truncated"), std::string::npos) << r.err;
    std::size_t left = 0;
    for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir)) ++left;
    EXPECT_EQ(left, 2u) << "only the two inputs";  // s.nii, cut.nii.gz
}

TEST(TimeSeriesCli, InfoShowsTheSeries) {
    const auto dir = test::scratch_dir("ts-info");
    const auto series = dir / "s.nii";
    write_series_nifti(series, series_options(1, test::Type::i16, false));
    auto r = test::run_cli("info " + series.string() + " --json -q");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["frames"], kFrames);
    EXPECT_TRUE(j["volume"].is_null());
    EXPECT_FALSE(j.contains("min"));
    EXPECT_EQ(j["dims"], nlohmann::json({9, 7, 6}));
    r = test::run_cli("info " + series.string() + " --json -q --volume 2");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["volume"], 2);
    const Volume v2 = frame_field(2);
    EXPECT_EQ(j["max"].get<double>(), *std::max_element(v2.samples.begin(), v2.samples.end()));
    r = test::run_cli("info " + series.string() + " -q");
    EXPECT_NE(r.out.find("4 volumes"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace vkiso
