// The paper's objects: centred, signed, parameterised, reproducible.
#include <objects/objects.hpp>

#include <gtest/gtest.h>

#include <cmath>

namespace vkiso {
namespace {

TEST(Objects, SphereIsTheSignedDistanceAroundTheGridCentre) {
    const Volume v = objects::sample_object(objects::parse_object("sphere"), {64, 64, 64});
    // Index 31.5 is the centre: sample (31, 31, 31) is sqrt(3)/2 away from it.
    EXPECT_NEAR(v.at(31, 31, 31), std::sqrt(3.0) / 2 - 25.0, 1e-5);
    EXPECT_NEAR(v.at(0, 31, 31), std::sqrt(31.5 * 31.5 + 0.5) - 25.0, 1e-4);
}

TEST(Objects, ParametersOverrideTheDefaults) {
    const auto t = objects::parse_object("torus:c=20,a=8");
    EXPECT_EQ(t.param("c"), 20.0);
    EXPECT_EQ(t.param("a"), 8.0);
    const auto c = objects::parse_object("cube:a=30");
    EXPECT_EQ(c.param("b"), 30.0);  // `a` alone sets all three sides
    EXPECT_EQ(objects::parse_object("cube:a=30,b=20").param("c"), 42.0);
}

TEST(Objects, CubeDistanceIsExactAtFacesEdgesAndCorners) {
    const auto cube = objects::parse_object("cube");
    EXPECT_DOUBLE_EQ(cube.field({0, 0, 0}), -21.0);
    EXPECT_DOUBLE_EQ(cube.field({24, 0, 0}), 3.0);
    EXPECT_DOUBLE_EQ(cube.field({24, 25, 0}), 5.0);
    EXPECT_NEAR(cube.field({22, 22, 22}), std::sqrt(3.0), 1e-12);
}

TEST(Objects, CubeMinusSphereIsOutsideAtTheCentre) {
    const auto csph = objects::parse_object("csph");
    EXPECT_DOUBLE_EQ(csph.field({0, 0, 0}), 25.0);
    EXPECT_LT(csph.field({20, 20, 20}), 0.0);  // a cube corner, beyond the sphere
}

TEST(Objects, NoiseIsSeededAndReproducible) {
    const auto a = objects::sample_object(objects::parse_object("noisedsph:seed=3"), {20, 20, 20});
    const auto b = objects::sample_object(objects::parse_object("noisedsph:seed=3"), {20, 20, 20});
    const auto c = objects::sample_object(objects::parse_object("noisedsph:seed=4"), {20, 20, 20});
    EXPECT_EQ(a.samples, b.samples);
    EXPECT_NE(a.samples, c.samples);
    const auto clean = objects::sample_object(objects::parse_object("sphere"), {20, 20, 20});
    double max_dev = 0;
    for (std::size_t s = 0; s < a.size(); ++s) max_dev = std::max(max_dev, double(std::abs(a.samples[s] - clean.samples[s])));
    EXPECT_LE(max_dev, 2.5 + 1e-5);  // 10 % of r = 25
    EXPECT_GT(max_dev, 2.0);
}

TEST(Objects, BadSpecsAreRefusedByName) {
    EXPECT_THROW(objects::parse_object("teapot"), Error);
    EXPECT_THROW(objects::parse_object("sphere:q=1"), Error);
    EXPECT_THROW(objects::parse_object("sphere:r=-1"), Error);
    EXPECT_THROW(objects::parse_object("sphere:r"), Error);
    EXPECT_THROW(objects::parse_grid("0"), Error);
    EXPECT_THROW(objects::parse_grid("4,4"), Error);
}

// As the command line refuses a repeated flag: r=1,r=2 is not "the last one
// wins", and an empty item is not "no item".
TEST(Objects, ARepeatedParameterOrAnEmptyItemIsRefused) {
    for (const char* spec : {"sphere:r=1,r=2", "torus:c=20,a=8,c=21", "sphere:r=1,", "sphere:", "sphere:,r=1"}) {
        try {
            objects::parse_object(spec);
            ADD_FAILURE() << spec << " accepted";
        } catch (const Error& e) {
            const std::string what = e.what();
            EXPECT_NE(what.find(std::string(spec).substr(0, std::string(spec).find(':'))), std::string::npos) << what;
            if (std::string(spec).find("r=2") != std::string::npos) {
                EXPECT_NE(what.find("parameter r is given twice"), std::string::npos) << what;
            }
        }
    }
    EXPECT_EQ(objects::parse_object("sphere:r=3").param("r"), 3.0);
}

}  // namespace
}  // namespace vkiso
