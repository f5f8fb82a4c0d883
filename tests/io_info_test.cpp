// vkiso info and the statistics behind it: what a file holds, its value
// quantiles and Otsu's threshold.
#include "cli_runner.hpp"
#include "io_volume_files.hpp"

#include <io/volume/volume_stats.hpp>

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

namespace vkiso {
namespace {

Volume ramp(std::size_t n) {
    Volume v;
    v.nx = n, v.ny = 1, v.nz = 1;
    for (std::size_t i = 0; i < n; ++i) v.samples.push_back(float(i));
    return v;
}

TEST(VolumeStats, QuantilesInterpolateBetweenOrderStatistics) {
    // 0, 1, ..., 100 in a shuffled order: the p-quantile is 100 p exactly.
    Volume v = ramp(101);
    std::shuffle(v.samples.begin(), v.samples.end(), std::mt19937(7));
    const io::VolumeStats st = io::volume_stats(v);
    for (std::size_t q = 0; q < io::kQuantileLevels.size(); ++q)
        EXPECT_DOUBLE_EQ(st.quantiles[q], 100 * io::kQuantileLevels[q]);
    EXPECT_EQ(st.min, 0.0f);
    EXPECT_EQ(st.max, 100.0f);
    EXPECT_DOUBLE_EQ(st.mean, 50.0);
    // Between order statistics: 0..3 has its median at 1.5.
    EXPECT_DOUBLE_EQ(io::volume_stats(ramp(4)).quantiles[3], 1.5);
}

TEST(VolumeStats, OtsuSplitsTwoClassesMidwayBetweenThem) {
    // Dark samples 10..29 and bright ones 200..219 in unequal numbers: any
    // split between the classes separates them; ours is the midpoint of the
    // gap, where no sample lies.
    Volume v;
    v.nx = 3000, v.ny = 1, v.nz = 1;
    for (int s = 0; s < 3000; ++s) v.samples.push_back(s % 3 ? float(10 + s % 20) : float(200 + s % 20));
    EXPECT_DOUBLE_EQ(io::volume_stats(v).otsu, (29.0 + 200.0) / 2);
    // A constant volume has no split.
    Volume flat = ramp(10);
    for (float& s : flat.samples) s = 4;
    EXPECT_DOUBLE_EQ(io::volume_stats(flat).otsu, 4.0);
}

// Otsu by brute force, straight from its definition: every split of the
// sorted distinct values into a low and a high class, the one with the
// largest between-class variance w0 w1 (m0 - m1)^2 (the first on a tie),
// placed midway between the classes. On data whose distinct values are
// further apart than a 256th of the range, every value has its own histogram
// bin, so the binned Otsu must choose the same split.
TEST(VolumeStats, OtsuMatchesABruteForceOverEverySplit) {
    for (std::uint32_t seed = 1; seed <= 20; ++seed) {
        std::mt19937 rng(seed);
        std::normal_distribution<double> dark(60.0 + seed, 15.0), bright(170.0 - seed, 25.0);
        const double scale = seed % 2 ? 1.0 : 0.37, offset = seed % 3 ? 0.0 : -40.0;
        Volume v;
        v.nx = 1500, v.ny = 1, v.nz = 1;
        for (std::size_t s = 0; s < v.nx; ++s) {
            const double x = std::clamp(std::round(s % (2 + seed % 3) ? dark(rng) : bright(rng)), 0.0, 255.0);
            v.samples.push_back(float(offset + scale * x));
        }
        v.samples[0] = float(offset), v.samples[1] = float(offset + scale * 255);  // the full range: one value a bin
        std::vector<double> values(v.samples.begin(), v.samples.end());
        std::sort(values.begin(), values.end());
        const double n = double(values.size());
        double best = -1, want = 0;
        for (std::size_t k = 1; k < values.size(); ++k) {
            if (values[k] == values[k - 1]) continue;  // split between values[k - 1] and values[k]
            double s0 = 0, s1 = 0;
            for (std::size_t i = 0; i < k; ++i) s0 += values[i];
            for (std::size_t i = k; i < values.size(); ++i) s1 += values[i];
            const double w0 = double(k), w1 = n - w0, m0 = s0 / w0, m1 = s1 / w1;
            const double between = w0 * w1 * (m0 - m1) * (m0 - m1);
            if (between > best * (1 + 1e-12)) best = between, want = 0.5 * (values[k - 1] + values[k]);
        }
        EXPECT_NEAR(io::volume_stats(v).otsu, want, 1e-9 * (1 + std::abs(want))) << "seed " << seed;
    }
}

TEST(Info, PrintsDimensionsTypeSpacingOriginRangeQuantilesAndOtsuAsJson) {
    const auto dir = test::scratch_dir("info");
    Volume v = test::test_field();
    v.spacing = {0.5f, 0.75f, 2};
    v.origin = {1, 2, 3};
    test::write_metaimage(dir / "v.mha", v, {test::Type::i16, true, false, false});
    const auto r = test::run_cli("info --json " + (dir / "v.mha").string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(r.err.empty()) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["format"], "MetaImage");
    EXPECT_EQ(j["type"], "i16");
    EXPECT_EQ(j["dims"], nlohmann::json({9, 7, 6}));
    EXPECT_EQ(j["spacing"], nlohmann::json({0.5, 0.75, 2.0}));
    EXPECT_EQ(j["origin"], nlohmann::json({1.0, 2.0, 3.0}));
    const io::VolumeStats st = io::volume_stats(v);
    EXPECT_EQ(j["min"].get<float>(), st.min);
    EXPECT_EQ(j["max"].get<float>(), st.max);
    EXPECT_EQ(j["quantiles"]["0.5"].get<double>(), st.quantiles[3]);
    EXPECT_EQ(j["otsu"].get<double>(), st.otsu);
    EXPECT_GT(st.otsu, st.min);
    EXPECT_LT(st.otsu, st.max);
}

TEST(Info, PrintsReadableTextWithoutJson) {
    const auto dir = test::scratch_dir("info-text");
    test::write_nrrd(dir / "v.nrrd", test::test_field(), {});
    const auto r = test::run_cli("info " + (dir / "v.nrrd").string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    for (const char* word : {"NRRD", "f32", "9 x 7 x 6", "spacing", "origin", "Otsu"})
        EXPECT_NE(r.out.find(word), std::string::npos) << word << " in " << r.out;
}

}  // namespace
}  // namespace vkiso
