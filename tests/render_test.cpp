// The headless renderer (src/render/, vkiso render) on lavapipe with the
// validation layer and synchronization validation on (a message fails the
// test): the default sphere drawn from the extraction's GPU buffers is the
// same PNG twice, not blank, and covers the disc its radius projects to
// under the documented framing rule; the host's copy of the mesh draws the
// same picture; the wireframe adds edges; the command's errors are one line.
// Scans (volume files): the anatomical camera (--view) draws the same world
// object alike whatever the header's index order or --space, anterior,
// superior and left where they belong, and a label map's labels each in its
// colour.
#include "cli_runner.hpp"
#include "gpu_test_env.hpp"
#include "io_volume_files.hpp"

#include <objects/objects.hpp>
#include <render/render.hpp>
#include <vkiso/gpu.hpp>

#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <png.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <functional>
#include <numbers>
#include <string>
#include <vector>

namespace vkiso {
namespace {

constexpr double kSphereRadius = 25.0;  // src/objects: the paper's sphere, r = 25, on 64^3

class Render : public ::testing::Test {
protected:
    static void SetUpTestSuite() {
        gpu::ContextOptions o;
        o.device = "lavapipe";
        o.graphics = true;
        context_ = new gpu::Context(o);
        extractor_ = new gpu::Extractor(*context_);
        renderer_ = new render::Renderer(*context_);
        const Volume v = objects::sample_object(objects::parse_object("sphere"), {64, 64, 64});
        sphere_ = new gpu::ResidentVolume(extractor_->upload(v));
    }
    static void TearDownTestSuite() {
        delete sphere_;
        delete renderer_;
        delete extractor_;
        delete context_;
    }
    void TearDown() override {
        for (const auto& m : context_->take_validation_messages()) ADD_FAILURE() << "validation: " << m;
    }

    static render::Image sphere(const render::RenderOptions& o) {
        return render::render_extraction(*renderer_, *extractor_, *sphere_, 0.0f, Method::mc, o);
    }

    // The pixels that differ from the background: their count and centroid.
    struct Silhouette {
        std::size_t area = 0;
        double cx = 0, cy = 0;
    };
    static Silhouette silhouette(const render::Image& image, glm::vec3 background) {
        Silhouette s;
        s.area = render::covered_pixels(image, background);
        const auto bg = [&](int c) { return std::uint8_t(std::lround(background[c] * 255.0f)); };
        for (std::uint32_t y = 0; y < image.height; ++y)
            for (std::uint32_t x = 0; x < image.width; ++x) {
                const std::uint8_t* p = &image.rgb[(std::size_t(y) * image.width + x) * 3];
                if (p[0] != bg(0) || p[1] != bg(1) || p[2] != bg(2)) s.cx += x + 0.5, s.cy += y + 0.5;
            }
        if (s.area) s.cx /= double(s.area), s.cy /= double(s.area);
        return s;
    }

    // The area, in pixels, of the disc a sphere of radius r seen from
    // distance d projects to under a vertical field of view fov_y:
    // its angular radius is asin(r / d), so on the image plane its radius is
    // f * tan(asin(r / d)) = f r / sqrt(d^2 - r^2), f = 1 / tan(fov_y / 2) in
    // half-heights.
    static double disc_area(double r, double d, double fov_y_deg, std::uint32_t height) {
        const double f = 1.0 / std::tan(fov_y_deg * std::numbers::pi / 360.0);
        const double rho = f * r / std::sqrt(d * d - r * r) * height / 2.0;
        return std::numbers::pi * rho * rho;
    }

    static inline gpu::Context* context_ = nullptr;
    static inline gpu::Extractor* extractor_ = nullptr;
    static inline render::Renderer* renderer_ = nullptr;
    static inline gpu::ResidentVolume* sphere_ = nullptr;
};

TEST_F(Render, ValidationIsOn) { EXPECT_TRUE(context_->validation_enabled()); }

TEST_F(Render, DefaultSphereIsTheSamePngTwiceNotBlankAndCoversItsProjectedDisc) {
    render::RenderOptions o;
    o.width = 480;
    o.height = 360;
    const render::Image first = sphere(o), second = sphere(o);
    const std::vector<std::uint8_t> a = render::encode_png(first), b = render::encode_png(second);
    ASSERT_FALSE(a.empty());
    EXPECT_EQ(a, b) << "two renders of the same mesh differ";
    EXPECT_EQ(first.rgb, second.rgb);

    const Silhouette s = silhouette(first, o.background);
    ASSERT_GT(s.area, 0u) << "blank picture";
    ASSERT_LT(s.area, std::size_t(o.width) * o.height) << "nothing but surface";
    // Shaded, not flat: a lit sphere has many distinct colours.
    std::vector<std::uint32_t> colours;
    for (std::size_t p = 0; p < first.rgb.size(); p += 3)
        colours.push_back(std::uint32_t(first.rgb[p]) << 16 | std::uint32_t(first.rgb[p + 1]) << 8 | first.rgb[p + 2]);
    std::sort(colours.begin(), colours.end());
    EXPECT_GT(std::unique(colours.begin(), colours.end()) - colours.begin(), 50);

    // The framing rule (render.hpp, Camera) from the mesh's own box: the box
    // centre is the sphere's, so its silhouette is a centred disc.
    const Mesh mesh = extractor_->extract(*sphere_, 0.0f, Method::mc);
    glm::dvec3 lo(1e30), hi(-1e30);
    for (const glm::vec3& p : mesh.positions) lo = glm::min(lo, glm::dvec3(p)), hi = glm::max(hi, glm::dvec3(p));
    const double radius = 0.5 * glm::length(hi - lo);
    const double aspect = double(o.width) / o.height;
    const double half_y = o.camera.fov_y_deg * std::numbers::pi / 360.0;
    const double half_fit = std::min(half_y, std::atan(aspect * std::tan(half_y)));
    const double distance = render::kFrameMargin * radius / std::sin(half_fit);
    const double expected = disc_area(kSphereRadius, distance, o.camera.fov_y_deg, o.height);
    EXPECT_NEAR(double(s.area) / expected, 1.0, 0.03) << s.area << " pixels covered, a disc of " << expected;
    EXPECT_NEAR(s.cx, o.width / 2.0, 1.0);
    EXPECT_NEAR(s.cy, o.height / 2.0, 1.0);
}

TEST_F(Render, AGivenDistanceAndFieldOfViewGiveTheirDisc) {
    render::RenderOptions o;
    o.width = 320;
    o.height = 400;  // taller than wide: the framing would use the horizontal field
    o.camera.distance = 120.0f;
    o.camera.fov_y_deg = 40.0f;
    o.camera.azimuth_deg = -70.0f;
    o.camera.elevation_deg = 60.0f;
    const Silhouette s = silhouette(sphere(o), o.background);
    const double expected = disc_area(kSphereRadius, 120.0, 40.0, o.height);
    EXPECT_NEAR(double(s.area) / expected, 1.0, 0.03) << s.area << " pixels covered, a disc of " << expected;
    EXPECT_NEAR(s.cx, o.width / 2.0, 1.0);
    EXPECT_NEAR(s.cy, o.height / 2.0, 1.0);
}

TEST_F(Render, AGivenEyeAndTargetPutTheSphereOffCentre) {
    render::RenderOptions o;
    o.width = o.height = 256;
    // Looking along -z from 150 in front of the sphere's centre, at a point 10
    // to the right of it: the sphere appears left of centre, at the height of
    // the centre. Off the axis its outline is an ellipse, centred between the
    // images of the two tangents in the plane of the axis and the centre.
    const glm::vec3 centre(31.5f);
    o.camera.eye = centre + glm::vec3(10.0f, 0.0f, 150.0f);
    o.camera.target = centre + glm::vec3(10.0f, 0.0f, 0.0f);
    const Silhouette s = silhouette(sphere(o), o.background);
    ASSERT_GT(s.area, 0u);
    const double f = 1.0 / std::tan(o.camera.fov_y_deg * std::numbers::pi / 360.0);
    const double theta = std::atan(10.0 / 150.0), alpha = std::asin(kSphereRadius / std::hypot(10.0, 150.0));
    const double offset = 0.5 * (std::tan(theta - alpha) + std::tan(theta + alpha)) * f * o.height / 2.0;
    EXPECT_NEAR(s.cx, o.width / 2.0 - offset, 1.0);
    EXPECT_NEAR(s.cy, o.height / 2.0, 1.0);
}

TEST_F(Render, TheHostsCopyOfTheMeshDrawsTheSamePicture) {
    render::RenderOptions o;
    o.width = 200;
    o.height = 150;
    const Mesh mesh = extractor_->extract(*sphere_, 0.0f, Method::mc);
    EXPECT_EQ(render::render_mesh(*renderer_, mesh, o).rgb, sphere(o).rgb);
}

TEST_F(Render, WireframeDrawsTheEdgesInItsColour) {
    render::RenderOptions o;
    o.width = o.height = 256;
    o.lines = glm::vec3(1.0f, 0.0f, 0.0f);  // red, unlike any shade of the surface
    auto red = [](const render::Image& im) {
        std::size_t n = 0;
        for (std::size_t p = 0; p < im.rgb.size(); p += 3) n += im.rgb[p] > im.rgb[p + 1] + 100;
        return n;
    };
    const render::Image plain = sphere(o);
    o.wireframe = true;
    const render::Image wire = sphere(o);
    EXPECT_EQ(red(plain), 0u);
    EXPECT_GT(red(wire), std::size_t(o.width) * o.height / 50) << "too few edge pixels";
    // The edges lie on the surface: the silhouette hardly grows.
    const double plain_area = double(render::covered_pixels(plain, o.background));
    EXPECT_NEAR(double(render::covered_pixels(wire, o.background)) / plain_area, 1.0, 0.03);
}

TEST_F(Render, AnEmptyMeshIsTheBackground) {
    render::RenderOptions o;
    o.width = 64;
    o.height = 48;
    const render::Image image = render::render_extraction(*renderer_, *extractor_, *sphere_, 1000.0f, Method::mt6, o);
    EXPECT_EQ(render::covered_pixels(image, o.background), 0u);
}

TEST_F(Render, BadSizesAndIndicesAreErrors) {
    render::RenderOptions o;
    o.width = 0;
    EXPECT_THROW(sphere(o), Error);
    o.width = 100000;
    o.height = 10;
    EXPECT_THROW(sphere(o), Error);
    Mesh bad;
    bad.positions = {glm::vec3(0), glm::vec3(1), glm::vec3(2)};
    bad.normals = bad.positions;
    bad.indices = {0, 1, 3};
    try {
        render::render_mesh(*renderer_, bad, render::RenderOptions{});
        ADD_FAILURE() << "an index past the vertices was drawn";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("index 2 names vertex 3 of 3"), std::string::npos) << e.what();
    }
}

// A camera that once drew a blank picture with no word is refused, naming
// what is wrong: NaN or infinite angles, points and distances, an eye at
// the target, a field of view so narrow the framing overflows.
TEST_F(Render, ACameraThatWouldDrawNothingIsAnErrorNotABlankPicture) {
    const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
    struct Case {
        const char* what;
        std::function<void(render::Camera&)> set;
        const char* says;
    };
    const std::vector<Case> cases = {
        {"azimuth nan", [&](render::Camera& c) { c.azimuth_deg = nan; }, "azimuth and elevation must be finite"},
        {"azimuth inf", [&](render::Camera& c) { c.azimuth_deg = inf; }, "azimuth and elevation must be finite"},
        {"elevation nan", [&](render::Camera& c) { c.elevation_deg = nan; }, "azimuth and elevation must be finite"},
        {"eye at the target", [&](render::Camera& c) { c.eye = c.target = glm::vec3(3.0f, 4.0f, 5.0f); }, "same point"},
        {"eye nan", [&](render::Camera& c) { c.eye = glm::vec3(nan, 0.0f, 0.0f); }, "the eye"},
        {"target inf", [&](render::Camera& c) { c.target = glm::vec3(0.0f, -inf, 0.0f); }, "the target"},
        {"distance inf", [&](render::Camera& c) { c.distance = inf; }, "distance"},
        {"fov 1e-30", [&](render::Camera& c) { c.fov_y_deg = 1e-30f; }, "field of view"},
        {"up zero", [&](render::Camera& c) { c.up = glm::vec3(0.0f); }, "up not zero"},
        {"up nan", [&](render::Camera& c) { c.up = glm::vec3(0.0f, nan, 1.0f); }, "must be finite"},
        {"front along up", [&](render::Camera& c) { c.front = glm::vec3(0.0f, -2.0f, 0.0f); }, "parallel to its up"},
        {"pole up along up", [&](render::Camera& c) { c.pole_up = c.up; }, "parallel to its up"},
    };
    for (const Case& c : cases) {
        render::RenderOptions o;
        o.width = 64;
        o.height = 48;
        c.set(o.camera);
        try {
            const render::Image image = sphere(o);
            ADD_FAILURE() << c.what << ": drawn, " << render::covered_pixels(image, o.background) << " pixels covered";
        } catch (const Error& e) {
            EXPECT_NE(std::string(e.what()).find(c.says), std::string::npos) << c.what << ": " << e.what();
        }
        EXPECT_THROW(render::check_camera(o.camera), Error) << c.what;
    }
}

// The camera's frame turns the picture: with up -y (and the same front, so
// the same eye) the picture is rolled half a turn, and a sphere drawn above
// the picture's centre is drawn as far below it.
TEST_F(Render, TheCamerasUpAndFrontTurnThePicture) {
    render::RenderOptions o;
    o.width = 96;
    o.height = 72;
    o.samples = 1;
    o.camera.target = glm::vec3(0.0f, -8.0f, 0.0f);  // the sphere above the picture's centre
    o.camera.elevation_deg = 0.0f;
    o.camera.azimuth_deg = 0.0f;
    const Silhouette upright = silhouette(sphere(o), o.background);
    o.camera.up = glm::vec3(0.0f, -1.0f, 0.0f);
    o.camera.front = glm::vec3(0.0f, 0.0f, 1.0f);
    const Silhouette flipped = silhouette(sphere(o), o.background);
    ASSERT_GT(upright.area, 0u);
    EXPECT_LT(upright.cy, o.height / 2.0) << "the sphere above the target is not in the picture's top half";
    EXPECT_NEAR(flipped.cy, o.height - upright.cy, 1.0) << "up -y did not turn the picture over";
    EXPECT_NEAR(flipped.area, upright.area, upright.area * 0.02);
}

// The cube [-1, 1]^3 as 12 triangles, normals outward.
Mesh unit_cube(float scale, glm::vec3 offset) {
    Mesh m;
    const int faces[6][4] = {{0, 2, 6, 4}, {1, 5, 7, 3}, {0, 4, 5, 1}, {2, 3, 7, 6}, {0, 1, 3, 2}, {4, 6, 7, 5}};
    for (const auto& f : faces) {
        const auto corner = [&](int i) {
            return glm::vec3(i & 4 ? 1.0f : -1.0f, i & 2 ? 1.0f : -1.0f, i & 1 ? 1.0f : -1.0f);
        };
        const glm::vec3 n = glm::normalize(corner(f[0]) + corner(f[1]) + corner(f[2]) + corner(f[3]));
        const auto base = std::uint32_t(m.positions.size());
        for (int k = 0; k < 4; ++k) {
            m.positions.push_back(corner(f[k]) * scale + offset);
            m.normals.push_back(n);
        }
        for (std::uint32_t t : {0u, 1u, 2u, 0u, 2u, 3u}) m.indices.push_back(base + t);
    }
    return m;
}

// An eye given at the box's centre, with no target, has no direction to the
// target: it looks along azimuth and elevation (once NaN: a blank picture).
TEST_F(Render, AnEyeAtTheBoxCentreLooksAlongAzimuthAndElevation) {
    render::RenderOptions o;
    o.width = 64;
    o.height = 48;
    o.camera.eye = glm::vec3(0.0f);
    const render::Image inside = render::render_mesh(*renderer_, unit_cube(1.0f, glm::vec3(0.0f)), o);
    EXPECT_EQ(render::covered_pixels(inside, o.background), std::size_t(64) * 48) << "inside a cube, every pixel is a wall";
}

// Framing is scale-free: the sphere's mesh scaled to 1e36 or down to 1e-30
// (beyond about 1e19 the camera's squares once overflowed float: a blank
// picture) covers the pixels it covers at its own size, and a NaN vertex is
// refused.
TEST_F(Render, AMeshFarBeyondFloatCameraRangeIsFramedAsAtItsOwnSize) {
    const Volume v = objects::sample_object(objects::parse_object("sphere"), {64, 64, 64});
    const Mesh mesh = extractor_->extract(v, 0.0f, Method::mc);
    render::RenderOptions o;
    o.width = 120;
    o.height = 90;
    const double own = double(render::covered_pixels(render::render_mesh(*renderer_, mesh, o), o.background));
    ASSERT_GT(own, 1000.0);
    for (float scale : {1e20f, 1e36f, 1e-30f}) {
        Mesh scaled = mesh;
        for (glm::vec3& p : scaled.positions) p *= scale;
        const double area = double(render::covered_pixels(render::render_mesh(*renderer_, scaled, o), o.background));
        EXPECT_NEAR(area / own, 1.0, 0.01) << "scale " << scale;
    }
    // Opposite corners near the float range's ends: the box's extent itself overflows float.
    const Mesh huge = unit_cube(3e38f, glm::vec3(0.0f));
    EXPECT_GT(render::covered_pixels(render::render_mesh(*renderer_, huge, o), o.background), 1000u);
    Mesh bad = mesh;
    bad.positions[7].y = std::numeric_limits<float>::quiet_NaN();
    try {
        render::render_mesh(*renderer_, bad, o);
        ADD_FAILURE() << "a NaN vertex was drawn";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("vertex 7 has a non-finite position"), std::string::npos) << e.what();
    }
}

// A picture the device cannot hold is refused before anything is allocated,
// naming its size and the memory it needs (once a raw
// VK_ERROR_OUT_OF_DEVICE_MEMORY at renderer.cpp's line).
TEST_F(Render, APictureTooLargeForTheDeviceIsAClearErrorNamingItsMemory) {
    render::RenderOptions o;
    o.width = o.height = 16384;  // within lavapipe's image dimensions; 4 GiB a 4-sample attachment
    try {
        sphere(o);
        ADD_FAILURE() << "drawn";
    } catch (const Error& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("render: a 16384x16384 picture with 4 samples needs"), std::string::npos) << m;
        EXPECT_NE(m.find("MiB"), std::string::npos) << m;
    }
}

// --- the command ---------------------------------------------------------------

using test::run_cli;

std::vector<char> slurp(const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(RenderCommand, WritesTheSamePngForAnObjectAndForItsMeshFile) {
    const auto dir = test::scratch_dir("render-cli");
    const std::string ply = (dir / "s.ply").string(), a = (dir / "a.png").string(), b = (dir / "b.png").string();
    ASSERT_EQ(run_cli("extract --object sphere --grid 32 --method mt5 --device lavapipe -o " + ply).exit_code, 0);
    const auto r = run_cli("render --object sphere --grid 32 --method mt5 --device lavapipe --size 160x120 --json -o " + a);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["width"], 160);
    EXPECT_EQ(j["height"], 120);
    EXPECT_EQ(j["output"], a);
    const auto m = run_cli("render " + ply + " --device lavapipe --size 160x120 -o " + b);
    ASSERT_EQ(m.exit_code, 0) << m.err;
    const std::vector<char> pa = slurp(a), pb = slurp(b);
    ASSERT_GT(pa.size(), 8u);
    EXPECT_EQ(std::string(pa.begin() + 1, pa.begin() + 4), "PNG");
    EXPECT_EQ(pa, pb) << "the extraction's buffers and the mesh file's copy drew different pictures";
}

TEST(RenderCommand, BadInputIsAOneLineErrorAndWritesNothing) {
    const auto dir = test::scratch_dir("render-cli-errors");
    const std::string out = (dir / "x.png").string();
    struct Case {
        std::string args, says;
    } cases[] = {
        {"--object spheer -o " + out, "unknown object 'spheer'"},
        {"--object sphere --size 0x10 -o " + out, "--size '0x10'"},
        {"--object sphere --size big -o " + out, "--size 'big'"},
        {"--object sphere --eye 1,2 -o " + out, "--eye '1,2'"},
        {"--object sphere --device cpu -o " + out, "--device must be"},
        {"--object sphere -o " + (dir / "x.jpg").string(), "must end in .png"},
        {"--object sphere", "-o OUT.png is required"},
        {(dir / "missing.ply").string() + " -o " + out, "missing.ply"},
        {"--object sphere --grid 32 -o " + (dir / "no" / "such" / "dir" / "x.png").string(), "x.png"},
        {"-o " + out, "exactly one of MESH or --object"},
        {"--object sphere --grid 16 --azimuth nan -o " + out, "--azimuth and --elevation must be finite"},
        {"--object sphere --grid 16 --azimuth inf -o " + out, "--azimuth and --elevation must be finite"},
        {"--object sphere --grid 16 --elevation nan -o " + out, "--azimuth and --elevation must be finite"},
        {"--object sphere --grid 16 --eye 1,2,3 --target 1,2,3 -o " + out, "same point"},
        {"--object sphere --grid 16 --distance inf -o " + out, "--distance"},
        {"--object sphere --grid 16 --fov 1e-30 -o " + out, "--fov"},
        {"--object sphere --grid 16 --device lavapipe --size 16384x16384 -o " + out, "16384x16384 picture"},
    };
    for (const Case& c : cases) {
        const auto r = run_cli("render " + c.args);
        EXPECT_NE(r.exit_code, 0) << c.args;
        EXPECT_TRUE(test::one_line(r.err)) << c.args << ": " << r.err;
        EXPECT_NE(r.err.find(c.says), std::string::npos) << c.args << ": " << r.err;
    }
    EXPECT_FALSE(std::filesystem::exists(out));
    EXPECT_TRUE(std::filesystem::is_empty(dir)) << "a failed render left a file behind";
}


// --- scans: volume files and the anatomical camera -------------------------------

// A PNG the command wrote, read back as RGB (libpng's simplified API).
render::Image read_png(const std::filesystem::path& path) {
    png_image png{};
    png.version = PNG_IMAGE_VERSION;
    render::Image image;
    if (!png_image_begin_read_from_file(&png, path.string().c_str())) return image;
    png.format = PNG_FORMAT_RGB;
    image.width = png.width;
    image.height = png.height;
    image.rgb.resize(PNG_IMAGE_SIZE(png));
    if (!png_image_finish_read(&png, nullptr, image.rgb.data(), 0, nullptr)) image = {};
    png_image_free(&png);
    return image;
}

// The pixels that are not the white background.
struct Mask {
    std::uint32_t width = 0, height = 0;
    std::vector<std::uint8_t> on;
    std::size_t area() const { return std::size_t(std::count(on.begin(), on.end(), 1)); }
    bool at(std::uint32_t x, std::uint32_t y) const { return on[std::size_t(y) * width + x]; }
};
Mask mask_of(const render::Image& image) {
    Mask m{image.width, image.height, std::vector<std::uint8_t>(std::size_t(image.width) * image.height)};
    for (std::size_t p = 0; p < m.on.size(); ++p)
        m.on[p] = image.rgb[3 * p] != 255 || image.rgb[3 * p + 1] != 255 || image.rgb[3 * p + 2] != 255;
    return m;
}

// How much of the silhouette lies in the outer 15% of its span at each end:
// a thin protrusion (a nose, an ear) makes its end the lighter one.
struct Ends {
    std::size_t left = 0, right = 0, top = 0, bottom = 0;
};
Ends ends_of(const Mask& m) {
    std::uint32_t x0 = m.width, x1 = 0, y0 = m.height, y1 = 0;
    for (std::uint32_t y = 0; y < m.height; ++y)
        for (std::uint32_t x = 0; x < m.width; ++x)
            if (m.at(x, y)) x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
    Ends e;
    const double wx = 0.15 * (x1 - x0), wy = 0.15 * (y1 - y0);
    for (std::uint32_t y = 0; y < m.height; ++y)
        for (std::uint32_t x = 0; x < m.width; ++x) {
            if (!m.at(x, y)) continue;
            e.left += x < x0 + wx, e.right += x > x1 - wx, e.top += y < y0 + wy, e.bottom += y > y1 - wy;
        }
    return e;
}

// A head in RAS millimetres: a ball of radius 7 at the origin, a nose
// (a rod of radius 2 to 11 mm anterior, +y) and a right ear (a rod of radius
// 1.5 to 10 mm right, +x); the value falls from 100 inside to 0 over 2 mm.
float head(glm::dvec3 p) {
    auto rod = [&](glm::dvec3 axis, double length, double radius) {
        const double t = std::clamp(glm::dot(p, axis), 0.0, length);
        return glm::length(p - t * axis) - radius;
    };
    const double d = std::min({glm::length(p) - 7.0, rod({0, 1, 0}, 11.0, 2.0), rod({1, 0, 0}, 10.0, 1.5)});
    return float(std::clamp(50.0 - 25.0 * d, 0.0, 100.0));
}

// The head sampled on 29^3 points 1 mm apart covering [-14, 14]^3, written as
// a NIfTI whose sform steps index axis a along world `axes[a]` (each a signed
// unit axis), so that RAS and LIA headers hold the same world object.
void write_head(const std::filesystem::path& path, const std::array<glm::dvec3, 3>& axes) {
    constexpr std::size_t n = 29;
    Volume v;
    v.nx = v.ny = v.nz = n;
    v.samples.resize(v.size());
    glm::dvec3 origin(0.0);
    for (int a = 0; a < 3; ++a) origin -= 14.0 * axes[a];
    for (std::size_t k = 0; k < n; ++k)
        for (std::size_t j = 0; j < n; ++j)
            for (std::size_t i = 0; i < n; ++i)
                v.samples[v.index(i, j, k)] = head(origin + double(i) * axes[0] + double(j) * axes[1] + double(k) * axes[2]);
    test::NiftiOptions o;
    o.type = test::Type::f32;
    o.sform_code = 2;
    for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) o.srow[r][c] = axes[c][r];
        o.srow[r][3] = origin[r];
    }
    test::write_nifti(path, v, o);
}

constexpr const char* kDraw = " --device lavapipe --size 200x200 --samples 1 -o ";

class RenderScan : public ::testing::Test {
protected:
    static void SetUpTestSuite() {
        dir_ = new std::filesystem::path(test::scratch_dir("render-scan"));
        write_head(*dir_ / "ras.nii", {glm::dvec3(1, 0, 0), glm::dvec3(0, 1, 0), glm::dvec3(0, 0, 1)});
        // LIA: i steps left, j inferior, k anterior.
        write_head(*dir_ / "lia.nii", {glm::dvec3(-1, 0, 0), glm::dvec3(0, 0, -1), glm::dvec3(0, 1, 0)});
    }
    static void TearDownTestSuite() {
        std::filesystem::remove_all(*dir_);
        delete dir_;
    }
    // `vkiso render FILE args`'s picture's mask; fails the test on an error.
    static Mask draw(const std::string& file, const std::string& args, const std::string& name) {
        const std::filesystem::path png = *dir_ / (name + ".png");
        const auto r = run_cli("render " + (*dir_ / file).string() + " " + args + kDraw + png.string());
        EXPECT_EQ(r.exit_code, 0) << args << ": " << r.err;
        const render::Image image = read_png(png);
        EXPECT_EQ(image.width, 200u) << args;
        return image.width ? mask_of(image) : Mask{};
    }
    static inline std::filesystem::path* dir_ = nullptr;
};

// The fraction of the pictures' pixels on in one mask only.
double mismatch(const Mask& a, const Mask& b) {
    std::size_t differ = 0;
    for (std::size_t p = 0; p < a.on.size(); ++p) differ += a.on[p] != b.on[p];
    return double(differ) / double(std::max<std::size_t>(a.area(), 1));
}

TEST_F(RenderScan, AnteriorViewIsTheSameWhateverTheHeadersIndexOrderOrSpace) {
    const Mask ras = draw("ras.nii", "--iso 50 --view anterior", "ras-anterior");
    const Mask lia = draw("lia.nii", "--iso 50 --view anterior", "lia-anterior");
    const Mask lps = draw("ras.nii", "--iso 50 --view anterior --space lps", "ras-lps-anterior");
    ASSERT_GT(ras.area(), 2000u);
    ASSERT_EQ(lia.on.size(), ras.on.size());
    ASSERT_EQ(lps.on.size(), ras.on.size());
    EXPECT_LT(mismatch(ras, lia), 0.02) << "an LIA header drew the same head differently";
    EXPECT_LT(mismatch(ras, lps), 0.02) << "--space lps drew the same head differently";
}

TEST_F(RenderScan, EachViewPutsTheNoseAndTheEarWhereAnatomySays) {
    // Anterior: facing the head, its right ear on the picture's left; the
    // nose points at the camera, so top and bottom are alike.
    const Ends anterior = ends_of(draw("lia.nii", "--iso 50 --view anterior", "anterior"));
    EXPECT_LT(2 * anterior.left, anterior.right) << "the right ear is not on the picture's left";
    // Superior: from above, anterior up: the nose at the top, the right ear
    // on the right.
    const Ends superior = ends_of(draw("lia.nii", "--iso 50 --view superior", "superior"));
    EXPECT_LT(2 * superior.top, superior.bottom) << "the nose is not at the top";
    EXPECT_LT(2 * superior.right, superior.left) << "the right ear is not on the right";
    // Left: the camera at the head's left, superior up: the nose on the
    // picture's left, the ear behind the head.
    const Ends left = ends_of(draw("lia.nii", "--iso 50 --view left", "left"));
    EXPECT_LT(2 * left.left, left.right) << "the nose is not on the left";
    // Right: the nose on the picture's right, the ear at the camera.
    const Mask right = draw("ras.nii", "--iso 50 --view right", "right");
    const Ends r = ends_of(right);
    EXPECT_LT(2 * r.right, r.left) << "the nose is not on the right";
    // Anterior-right: between the two, like neither.
    const Mask front = draw("ras.nii", "--iso 50 --view anterior", "front");
    const Mask oblique = draw("ras.nii", "--iso 50 --view anterior-right", "anterior-right");
    EXPECT_GT(mismatch(oblique, front), 0.05);
    EXPECT_GT(mismatch(oblique, right), 0.05);
    // Inferior: from below, anterior up as well.
    const Ends inferior = ends_of(draw("ras.nii", "--iso 50 --view inferior", "inferior"));
    EXPECT_LT(2 * inferior.top, inferior.bottom) << "the nose is not at the top";
}

TEST_F(RenderScan, TheDefaultCameraIsAnteriorLeftSuperiorWithSuperiorUp) {
    const Mask given = draw("lia.nii", "--iso 50 --view anterior-left-superior", "given");
    const Mask fallback = draw("lia.nii", "--iso 50", "default");
    EXPECT_EQ(given.on, fallback.on);
    // --azimuth and --elevation turn about superior from anterior towards
    // left: 90, 0 is the left view.
    const Mask turned = draw("ras.nii", "--iso 50 --azimuth 90 --elevation 0", "turned");
    const Mask left = draw("ras.nii", "--iso 50 --view left", "left-again");
    EXPECT_LT(mismatch(turned, left), 0.01);
}

// A label map: three boxes (labels 1, 2 and 5) side by side, each drawn in
// its own palette colour.
TEST_F(RenderScan, LabelsAllPaintsEachLabelInItsColour) {
    constexpr std::size_t n = 24;
    Volume v;
    v.nx = v.ny = v.nz = n;
    v.samples.assign(v.size(), 0.0f);
    const std::int64_t labels[3] = {1, 2, 5};
    for (std::size_t k = 6; k < 18; ++k)
        for (std::size_t j = 6; j < 18; ++j)
            for (std::size_t i = 2; i < 22; ++i) v.samples[v.index(i, j, k)] = float(labels[(i - 2) / 7 % 3]);
    test::NiftiOptions o;
    o.type = test::Type::i16;
    o.sform_code = 2;
    test::write_nifti(*dir_ / "labels.nii", v, o);
    const std::filesystem::path png = *dir_ / "labels.png";
    const auto r = run_cli("render " + (*dir_ / "labels.nii").string() + " --labels all --json --view anterior" + kDraw +
                           png.string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    ASSERT_EQ(j["labels"].size(), 3u) << r.out;
    const render::Image image = read_png(png);
    ASSERT_EQ(image.width, 200u);
    // Each label's hue, on pixels shaded from its colour (shading scales
    // the colour, so the hue stays).
    auto hue = [](double r, double g, double b) {
        const double hi = std::max({r, g, b}), lo = std::min({r, g, b});
        if (hi - lo < 1e-9) return -1.0;
        double h = hi == r ? (g - b) / (hi - lo) : hi == g ? 2 + (b - r) / (hi - lo) : 4 + (r - g) / (hi - lo);
        return std::fmod(h * 60.0 + 360.0, 360.0);
    };
    for (const std::int64_t label : labels) {
        const glm::vec3 c = render::label_colour(label);
        const double want = hue(c.r, c.g, c.b);
        std::size_t near = 0;
        for (std::size_t p = 0; p < image.rgb.size(); p += 3) {
            const double h = hue(image.rgb[p], image.rgb[p + 1], image.rgb[p + 2]);
            const double d = std::abs(h - want);
            near += h >= 0 && image.rgb[p] + image.rgb[p + 1] + image.rgb[p + 2] > 150 && std::min(d, 360 - d) < 6.0;
        }
        EXPECT_GT(near, 300u) << "label " << label << " (hue " << want << ") is not painted";
    }
    // And the palette tells the three apart.
    for (int a = 0; a < 3; ++a)
        for (int b = a + 1; b < 3; ++b) EXPECT_NE(render::label_colour(labels[a]), render::label_colour(labels[b]));
}

TEST_F(RenderScan, ViewsWithoutAnatomyAndBadViewNamesAreOneLineErrors) {
    const std::string out = (*dir_ / "refused.png").string(), ras = (*dir_ / "ras.nii").string();
    struct Case {
        std::string args, says;
    } cases[] = {
        {"--object sphere --grid 16 --view anterior", "--view names anatomical directions"},
        {ras + " --iso 50 --space index --view anterior", "--space index has none"},
        {ras + " --iso 50 --view front", "'front' is not a direction (each of anterior, posterior, left, right, superior, inferior"},
        {ras + " --iso 50 --view anterior-posterior", "opposite directions"},
        {ras + " --iso 50 --view left-left", "left twice"},
        {ras + " --iso 50 --view anterior --azimuth 10", "not both"},
        {ras, "needs --iso V"},
        {ras + " --labels all --iso 3", "--labels takes no --iso"},
        {"--object sphere --grid 16 --space ras", "--space places a volume FILE"},
    };
    for (const Case& c : cases) {
        const auto r = run_cli("render " + c.args + " --device lavapipe -o " + out);
        EXPECT_NE(r.exit_code, 0) << c.args;
        EXPECT_TRUE(test::one_line(r.err)) << c.args << ": " << r.err;
        EXPECT_NE(r.err.find(c.says), std::string::npos) << c.args << ": " << r.err;
    }
    EXPECT_FALSE(std::filesystem::exists(out));
}

// ch2 (mricron's template, where installed): the anterior view is the face,
// superior up: the crown at the top is narrower than the cut at the bottom,
// and the head spans most of the picture's height, centred.
TEST(RenderCh2, AnteriorViewHasTheCrownAtTheTop) {
    const std::filesystem::path ch2 = "/usr/share/mricron/templates/ch2.nii.gz";
    if (!std::filesystem::exists(ch2)) GTEST_SKIP() << ch2 << " is not installed";
    const auto dir = test::scratch_dir("render-ch2");
    const std::filesystem::path png = dir / "ch2.png";
    const auto r = run_cli("render " + ch2.string() + " --iso 49.5 --view anterior" + kDraw + png.string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const Mask m = mask_of(read_png(png));
    ASSERT_EQ(m.width, 200u);
    std::vector<std::uint32_t> rows;
    double cx = 0;
    for (std::uint32_t y = 0; y < m.height; ++y) {
        std::uint32_t w = 0;
        for (std::uint32_t x = 0; x < m.width; ++x) w += m.at(x, y), cx += m.at(x, y) ? x + 0.5 : 0.0;
        if (w) rows.push_back(w);
    }
    ASSERT_GT(rows.size(), m.height / 2) << "the head spans " << rows.size() << " rows of " << m.height;
    const std::size_t tenth = rows.size() / 10;
    EXPECT_LT(2 * rows[tenth / 2], rows[rows.size() - 1 - tenth / 2]) << "the top is not the crown";
    EXPECT_NEAR(cx / double(m.area()), m.width / 2.0, m.width * 0.05) << "the face is not centred";
    std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace vkiso
