// The fast CPU path: the reference's mesh byte for byte, for every method, on
// every kind of field, whatever the thread count.
#include "denormal_fields.hpp"
#include "mesh_checks.hpp"

#include <core/samples.hpp>
#include <cpu/cpu.hpp>
#include <io/volume/volume_readers.hpp>
#include <objects/objects.hpp>
#include <reference/reference.hpp>

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstring>
#include <algorithm>
#include <filesystem>
#include <limits>
#include <random>
#include <vector>
#include <string>

namespace vkiso {
namespace {

// Where the two meshes first differ, for the failure message.
std::string first_difference(const Mesh& a, const Mesh& b) {
    if (a.vertex_count() != b.vertex_count() || a.triangle_count() != b.triangle_count())
        return "counts " + std::to_string(a.vertex_count()) + "/" + std::to_string(a.triangle_count()) + " vs " +
               std::to_string(b.vertex_count()) + "/" + std::to_string(b.triangle_count());
    for (std::size_t v = 0; v < a.vertex_count(); ++v)
        if (!test::same_bytes(Mesh{{a.positions[v]}, {a.normals[v]}, {}}, Mesh{{b.positions[v]}, {b.normals[v]}, {}}))
            return "vertex " + std::to_string(v);
    for (std::size_t t = 0; t < a.indices.size(); ++t)
        if (a.indices[t] != b.indices[t]) return "index " + std::to_string(t);
    return "none";
}

void expect_same_as_reference(const Volume& v, float iso, const std::string& what, unsigned threads = 0) {
    for (Method m : kAllMethods) {
        const Mesh ref = reference::extract(v, iso, m);
        const Mesh fast = cpu::extract(v, iso, m, threads);
        EXPECT_TRUE(test::same_bytes(fast, ref)) << what << " " << method_name(m) << ": " << first_difference(fast, ref);
    }
}

// Every method at every iso of `isos` on one resident volume, in that
// order and then back again (the working arrays of one iso must not leak
// into the next): each result the reference's at that iso, and a cold
// extraction's.
void expect_sweep_matches(const VolumeView& v, const std::vector<float>& isos, const std::string& what, unsigned threads = 0) {
    const cpu::ResidentVolume resident(v, threads);
    std::vector<float> there_and_back = isos;
    there_and_back.insert(there_and_back.end(), isos.rbegin(), isos.rend());
    for (Method m : kAllMethods)
        for (float iso : there_and_back) {
            const Mesh ref = reference::extract(v, iso, m);
            const Mesh swept = resident.extract(iso, m, threads);
            EXPECT_TRUE(test::same_bytes(swept, ref)) << what << " " << method_name(m) << " iso " << iso << ": " << first_difference(swept, ref);
            EXPECT_TRUE(test::same_bytes(swept, cpu::extract(v, iso, m, threads))) << what << " " << method_name(m) << " iso " << iso;
        }
}

TEST(Cpu, PaperObjectsAtOddSizesMatchTheReference) {
    for (const std::string& id : objects::object_ids())
        expect_same_as_reference(objects::sample_object(objects::parse_object(id), {33, 41, 37}), 0.0f, id);
}

TEST(Cpu, RandomFieldsAtOddSizesMatchTheReference) {
    for (std::uint32_t seed = 1; seed <= 6; ++seed)
        expect_same_as_reference(test::random_field(13 + seed, 11 + 2 * seed, 9 + seed % 3, seed), 0.0f,
                                 "seed " + std::to_string(seed));
    // Rows longer than one word of bits, and a word boundary inside a row.
    expect_same_as_reference(test::random_field(131, 5, 4, 99), 0.0f, "long rows");
    expect_same_as_reference(test::random_field(64, 6, 5, 98), 0.0f, "rows of exactly one word");
    expect_same_as_reference(test::random_field(65, 6, 5, 97), 0.0f, "rows of one word and a bit");
}

TEST(Cpu, PlateausAtTheIsoMatchTheReference) {
    for (std::uint32_t seed = 1; seed <= 4; ++seed) {
        Volume v = test::random_field(17, 15, 13, seed);
        for (float& s : v.samples) s = std::round(2.0f * s) / 2.0f;  // many samples exactly 0 = iso
        expect_same_as_reference(v, 0.0f, "plateau seed " + std::to_string(seed));
        expect_same_as_reference(v, 0.5f, "plateau at 0.5, seed " + std::to_string(seed));
    }
    // Every sample equal to the iso: all inside, no surface.
    Volume flat = test::random_field(9, 8, 7, 1);
    for (float& s : flat.samples) s = 0.25f;
    expect_same_as_reference(flat, 0.25f, "flat at the iso");
}

TEST(Cpu, CentresThatRoundAcrossTheIsoMatchTheReference) {
    // Corners all equal to the iso or one ulp from it: CCL centres whose mean
    // rounds to either side, which the corners alone cannot decide.
    for (std::uint32_t seed = 1; seed <= 3; ++seed) {
        Volume v = test::random_field(15, 13, 11, seed);
        const float iso = 0.1f;
        for (float& s : v.samples) s = s > 0.3f ? std::nextafter(iso, 1.0f) : s < -0.3f ? std::nextafter(iso, -1.0f) : iso;
        expect_same_as_reference(v, iso, "near-iso seed " + std::to_string(seed));
    }
}

TEST(Cpu, CentresAtEveryDistanceFromTheIsoMatchTheReference) {
    // Samples a few ulps to 2^-13 of the iso away, on either side: across
    // the band in which PASS 0 marks samples near the iso (so their CCL
    // centres are computed), and across the centres' margin.
    for (float iso : {0.1f, -3.0e5f, 0x1p-110f, 0.0f}) {
        Volume v = test::random_field(70, 9, 8, 5);
        std::mt19937 rng(7);
        std::uniform_int_distribution<int> exponent(-24, -13);
        for (float& s : v.samples) {
            const float scale = iso == 0.0f ? 0x1p-100f : std::fabs(iso);
            s = iso + (s > 0 ? 1.0f : -1.0f) * scale * std::ldexp(1.0f, exponent(rng));
        }
        expect_same_as_reference(v, iso, "iso " + std::to_string(iso));
        expect_sweep_matches(v, {iso}, "resident, iso " + std::to_string(iso));
    }
}

// The gradient vanishes at every vertex (alternating values): the edge
// normals of the reference.
TEST(Cpu, VanishedGradientsGiveTheReferencesEdgeNormals) {
    for (int axis = 0; axis < 3; ++axis) {
        const auto along = [axis](double i, double j, double k) { return axis == 0 ? i : axis == 1 ? j : k; };
        expect_same_as_reference(test::field(37, 9, 10, [&](double i, double j, double k) { return float(std::fmod(along(i, j, k), 2.0)); }),
                                 0.5f, "alternating along " + std::to_string(axis));
    }
}

TEST(Cpu, DenormalFieldsMatchTheReference) {
    for (std::uint32_t seed = 1; seed <= 3; ++seed) {
        const Volume v = test::denormal_field(15, 14, 13, seed);
        expect_same_as_reference(v, 0.0f, "denormal seed " + std::to_string(seed));
        expect_same_as_reference(v, -0.0f, "denormal at -0, seed " + std::to_string(seed));
        expect_same_as_reference(v, 1e-40f, "denormal iso, seed " + std::to_string(seed));
    }
}

TEST(Cpu, NonUnitSpacingAndOriginMatchTheReference) {
    Volume v = objects::sample_object(objects::parse_object("torus"), {35, 29, 31});
    v.spacing = {0.7f, 1.3f, 2.1f};
    v.origin = {-12.5f, 3.25f, 100.0f};
    expect_same_as_reference(v, 0.0f, "torus, anisotropic");
    expect_same_as_reference(v, 3.0f, "torus, anisotropic, iso 3");
}

TEST(Cpu, SmallestGridMatchesTheReference) {
    for (std::uint32_t seed = 1; seed <= 16; ++seed) {
        Volume v;
        v.nx = v.ny = v.nz = 2;
        for (int s = 0; s < 8; ++s) v.samples.push_back(float(int(seed >> (s % 4) & 1) * 2 - 1) * float(s + 1));
        expect_same_as_reference(v, 0.5f, "2x2x2 seed " + std::to_string(seed));
    }
    expect_same_as_reference(test::random_field(2, 7, 3, 5), 0.0f, "2x7x3");
    expect_same_as_reference(test::random_field(9, 2, 2, 6), 0.0f, "9x2x2");
}

TEST(Cpu, VolumeWithoutSurfaceGivesAnEmptyMesh) {
    Volume v = test::random_field(21, 19, 17, 3);
    for (float& s : v.samples) s = std::fabs(s) + 1.0f;
    for (Method m : kAllMethods) {
        const Mesh mesh = cpu::extract(v, 0.0f, m);
        EXPECT_EQ(mesh.vertex_count(), 0u);
        EXPECT_EQ(mesh.triangle_count(), 0u);
        EXPECT_TRUE(test::same_bytes(mesh, reference::extract(v, 0.0f, m)));
        EXPECT_TRUE(test::same_bytes(cpu::extract(v, 0.5f, m), reference::extract(v, 0.5f, m)));  // all inside
    }
}

TEST(Cpu, SurfaceInOneCornerCellMatchesTheReference) {
    for (int corner = 0; corner < 8; ++corner) {
        Volume v = test::random_field(19, 17, 23, 1);
        for (float& s : v.samples) s = 1.0f;
        const std::size_t i = corner & 1 ? v.nx - 1 : 0, j = corner & 2 ? v.ny - 1 : 0, k = corner & 4 ? v.nz - 1 : 0;
        v.samples[v.index(i, j, k)] = -1.0f;
        expect_same_as_reference(v, 0.0f, "corner " + std::to_string(corner));
    }
}

TEST(Cpu, SurfaceCuttingEveryEdgeMatchesTheReference) {
    Volume v = test::random_field(23, 21, 19, 1);
    for (std::size_t k = 0; k < v.nz; ++k)
        for (std::size_t j = 0; j < v.ny; ++j)
            for (std::size_t i = 0; i < v.nx; ++i) v.samples[v.index(i, j, k)] = (i + j + k) & 1 ? 1.0f : -1.5f;
    expect_same_as_reference(v, 0.0f, "checkerboard");
}

TEST(Cpu, ResultDoesNotDependOnTheThreadCount) {
    const Volume v = objects::sample_object(objects::parse_object("noisedsph"), {47, 45, 43});
    for (Method m : kAllMethods) {
        const Mesh ref = reference::extract(v, 0.0f, m);
        for (unsigned threads : {1u, 2u, 3u, 7u})
            EXPECT_TRUE(test::same_bytes(cpu::extract(v, 0.0f, m, threads), ref)) << method_name(m) << " " << threads;
    }
}

TEST(Cpu, Ch2ScanMatchesTheReference) {
    const std::filesystem::path ch2 = "/usr/share/mricron/templates/ch2.nii.gz";
    // Installed by scripts/install-deps.sh (mricron-data): missing is a failure, not a skip.
    const Volume full = io::read_volume(ch2);
    // Slabs of it: the reference alone would take seconds on the whole scan.
    auto slab_of = [&](std::size_t z0, std::size_t nz) {
        // In the scan's own type (u8), as the reader keeps it.
        Volume slab = Volume::of_type(full.type, full.nx, full.ny, nz);
        const std::size_t plane = full.nx * full.ny * sample_size(full.type);
        slab.spacing = full.spacing;
        slab.origin = full.origin;
        slab.origin.z += float(z0) * full.spacing.z;
        std::memcpy(slab.data(), static_cast<const std::byte*>(full.data()) + z0 * plane, nz * plane);
        return slab;
    };
    const Volume thick = slab_of(full.nz / 2 - 24, 48);
    const Mesh mc = cpu::extract(thick, 49.5f, Method::mc);
    const Mesh ref = reference::extract(thick, 49.5f, Method::mc);
    EXPECT_GT(mc.triangle_count(), 100000u);
    EXPECT_TRUE(test::same_bytes(mc, ref)) << first_difference(mc, ref);
    const Volume slab = slab_of(full.nz / 2 - 8, 16);
    expect_same_as_reference(slab, 49.5f, "ch2 slab");
}

// A u8 volume's bits are taken from its bytes (a fast path beside the float
// one): every iso, from below 0 to above 255, on fields of every byte, gives
// the reference's mesh.
TEST(Cpu, U8ScansReadAsBytesMatchTheReferenceAtEveryIso) {
    std::mt19937 rng(7);
    for (const std::array<std::size_t, 3> n : {std::array<std::size_t, 3>{67, 9, 8}, {130, 5, 6}, {16, 16, 16}}) {
        Volume v = Volume::of_type(SampleType::u8, n[0], n[1], n[2]);
        auto* b = static_cast<std::uint8_t*>(v.data());
        for (std::size_t i = 0; i < n[0] * n[1] * n[2]; ++i) b[i] = std::uint8_t(rng() % 4 == 0 ? rng() % 256 : 128 + rng() % 3);
        for (float iso : {-1.0f, 0.0f, 0.5f, 1.0f, 127.5f, 128.0f, 129.0f, 254.9f, 255.0f, 255.5f, 300.0f})
            for (Method m : {Method::mc, Method::mt5, Method::mt6}) {
                const Mesh ref = reference::extract(v, iso, m);
                EXPECT_TRUE(test::same_bytes(cpu::extract(v, iso, m, 2), ref))
                    << method_name(m) << " at " << iso << " on " << n[0] << "x" << n[1] << "x" << n[2];
            }
    }
}

TEST(CpuResident, IsoSweepsOnPaperObjectsAtOddSizesMatchTheReference) {
    for (const std::string& id : objects::object_ids())
        expect_sweep_matches(objects::sample_object(objects::parse_object(id), {33, 41, 37}), {-4.0f, 0.0f, 1.5f, 7.25f}, id);
    // Rows of several words, the surface crossing word boundaries.
    expect_sweep_matches(objects::sample_object(objects::parse_object("torus"), {131, 23, 21}), {-2.0f, 0.0f, 3.0f}, "long rows");
}

TEST(CpuResident, IsoSweepsOnRandomFieldsMatchTheReference) {
    for (std::uint32_t seed = 1; seed <= 3; ++seed)
        expect_sweep_matches(test::random_field(13 + 17 * seed, 11 + 2 * seed, 9 + seed % 3, seed), {-0.75f, -0.1f, 0.0f, 0.3f, 0.99f},
                             "seed " + std::to_string(seed));
    expect_sweep_matches(test::random_field(65, 6, 5, 97), {0.0f, 0.5f}, "rows of one word and a bit", 3);
}

TEST(CpuResident, IsoSweepsOverPlateausAtTheIsoMatchTheReference) {
    for (std::uint32_t seed = 1; seed <= 3; ++seed) {
        Volume v = test::random_field(70, 15, 13, seed);
        for (float& s : v.samples) s = std::round(2.0f * s) / 2.0f;  // samples exactly at each iso of the sweep
        expect_sweep_matches(v, {-1.0f, -0.5f, 0.0f, 0.5f, 1.0f}, "plateau seed " + std::to_string(seed));
    }
    Volume flat = test::random_field(9, 8, 7, 1);  // every sample at the iso, then beside it
    for (float& s : flat.samples) s = 0.25f;
    expect_sweep_matches(flat, {0.25f, std::nextafter(0.25f, 1.0f), std::nextafter(0.25f, 0.0f)}, "flat");
}

TEST(CpuResident, IsoSweepsOverCentresThatRoundAcrossTheIsoMatchTheReference) {
    // Whole words within one ulp of the iso: the corners' range sits inside
    // the centres' margin, so each centre is computed.
    Volume v = test::random_field(100, 13, 11, 4);
    const float iso = 0.1f;
    for (float& s : v.samples) s = s > 0.3f ? std::nextafter(iso, 1.0f) : s < -0.3f ? std::nextafter(iso, -1.0f) : iso;
    expect_sweep_matches(v, {iso, std::nextafter(iso, 1.0f), std::nextafter(iso, -1.0f), 0.0f}, "near-iso");
    expect_sweep_matches(test::denormal_field(70, 14, 13, 2), {0.0f, -0.0f, 1e-40f, -1e-40f}, "denormal");
}

TEST(CpuResident, IsoSweepsOnEverySampleTypeMatchTheReference) {
    for (SampleType type : kAllSampleTypes) {
        // A ball of the type's values and noise on it, the rows longer than a word.
        Volume v = Volume::of_type(type, 67, 19, 17);
        v.spacing = {0.75f, 1.0f, 1.5f};
        std::mt19937 rng(unsigned(type) + 1);
        std::uniform_int_distribution<int> noise(-3, 3);
        std::vector<float> isos;
        visit_sample_type(type, [&](auto tag) {
            using T = decltype(tag);
            T* s = static_cast<T*>(v.data());
            const double lo = std::max(double(std::numeric_limits<T>::lowest()), -1e4), hi = std::min(double(std::numeric_limits<T>::max()), 1e4);
            for (std::size_t k = 0; k < v.nz; ++k)
                for (std::size_t j = 0; j < v.ny; ++j)
                    for (std::size_t i = 0; i < v.nx; ++i) {
                        const double r = std::hypot(double(i) - 33.0, double(j) - 9.0, double(k) - 8.0) / 12.0;
                        s[v.index(i, j, k)] = T(std::clamp(std::round(hi - r * (hi - lo) + noise(rng)), lo, hi));
                    }
            const double mid = std::round(0.5 * (lo + hi));
            isos = {float(mid), float(mid) + 0.5f, float(std::round(lo + 0.2 * (hi - lo))), float(hi)};  // at sample values and between
        });
        expect_sweep_matches(v, isos, std::string(sample_type_name(type)));
    }
}

// A ball's distance field over many tiles of rows: at most iso-values only
// the tiles near its surface are live (none where the iso passes every
// sample, all where it is the whole grid's), the live rows cross threads'
// shares, and the larger balls meet the grid's faces.
Volume ball_field(std::size_t nx, std::size_t ny, std::size_t nz) {
    Volume v = test::random_field(nx, ny, nz, 5);
    for (std::size_t k = 0; k < nz; ++k)
        for (std::size_t j = 0; j < ny; ++j)
            for (std::size_t i = 0; i < nx; ++i)
                v.samples[v.index(i, j, k)] = float(std::hypot(double(i) - 12.3, double(j) - 20.7, double(k) - 30.1));
    return v;
}

TEST(CpuResident, IsoSweepsThroughFewOrNoLiveTilesMatchTheReference) {
    const Volume v = ball_field(37, 52, 45);
    const std::vector<float> isos = {-1.0f, 3.5f, 9.25f, 0.0f, 26.0f, 45.5f, 100.0f};
    for (unsigned threads : {1u, 2u, 3u}) expect_sweep_matches(v, isos, "ball, threads " + std::to_string(threads), threads);
    // Rows of several words, and a single tile.
    expect_sweep_matches(ball_field(140, 7, 6), {5.0f, 13.0f, 30.0f}, "long rows of one tile", 2);
}

TEST(CpuResident, ThreadCountsMayChangeBetweenExtractions) {
    const Volume v = ball_field(30, 41, 35);
    const cpu::ResidentVolume resident(v, 2);
    for (unsigned threads : {1u, 3u, 0u, 2u})
        for (Method m : kAllMethods)
            for (float iso : {4.5f, 17.0f}) {
                const Mesh swept = resident.extract(iso, m, threads);
                const Mesh ref = reference::extract(v, iso, m);
                EXPECT_TRUE(test::same_bytes(swept, ref)) << method_name(m) << " threads " << threads << ": " << first_difference(swept, ref);
            }
}

TEST(CpuResident, RefusesWhatVolumeValidateRefuses) {
    Volume v = test::random_field(9, 8, 7, 2);
    v.samples[11] = NAN;
    EXPECT_THROW(cpu::ResidentVolume{v}, Error);
    // Its checks run in its own read of the samples: validate's message for
    // each, a bad sample in a word's SIMD lanes or its tail alike.
    const auto messages = [](const Volume& w) {  // validate's, then ResidentVolume's ("" where none)
        std::string expected, got;
        try {
            w.validate();
        } catch (const Error& e) {
            expected = e.what();
        }
        try {
            const cpu::ResidentVolume resident(w);
        } catch (const Error& e) {
            got = e.what();
        }
        return std::pair{expected, got};
    };
    for (std::size_t at : {std::size_t(3), std::size_t(68), std::size_t(69 * 5 * 4 - 1)})
        for (float bad : {NAN, INFINITY, -INFINITY, 1e38f, -1e38f}) {
            Volume w = test::random_field(69, 5, 4, 3);
            w.samples[at] = bad;
            const auto [expected, got] = messages(w);
            EXPECT_FALSE(expected.empty());
            EXPECT_EQ(got, expected) << "sample " << at << " = " << bad;
        }
    Volume steep = test::random_field(9, 8, 7, 4);
    steep.spacing = {1.0f, 1e-30f, 1.0f};  // gradients beyond 2^60
    const auto [expected, got] = messages(steep);
    EXPECT_FALSE(expected.empty());
    EXPECT_EQ(got, expected);
    Volume good = test::random_field(9, 8, 7, 2);
    const cpu::ResidentVolume resident(good);
    EXPECT_THROW(resident.extract(INFINITY, Method::mc), Error);
}

// A cpu Device keeps one Extractor's working arrays from extraction to
// extraction: grids that grow, shrink and change shape, type and method,
// and a refused volume between them, must leave nothing behind.
TEST(CpuExtractor, ReusedAcrossGridsMethodsAndIsoValuesGivesEachFreshExtractionsBytes) {
    const objects::Object sphere = objects::parse_object("sphere");
    std::vector<Volume> volumes = {objects::sample_object(sphere, {40, 33, 29}),
                                   objects::sample_object(objects::parse_object("cube"), {40, 33, 29}),  // the same shape
                                   test::random_field(70, 23, 19, 5), test::random_field(70, 23, 19, 6),  // and cut everywhere
                                   test::random_field(70, 23, 19, 7)};
    // Then a surface in the last two planes only, where lines that the
    // random field left would be read before any fresh one replaced them.
    volumes.push_back(volumes.back());
    for (std::size_t k = 0; k < volumes.back().nz; ++k)
        for (std::size_t p = 0; p < volumes.back().nx * volumes.back().ny; ++p)
            volumes.back().samples[p + k * volumes.back().nx * volumes.back().ny] = float(k) - 17.5f;
    for (const auto& n : std::vector<std::array<std::size_t, 3>>{{9, 70, 12}, {65, 31, 44}, {5, 5, 5}})
        volumes.push_back(objects::sample_object(n[1] == 31 ? objects::parse_object("torus") : sphere, n));
    Volume bytes = Volume::of_type(SampleType::u8, 70, 30, 26);  // a ball of bytes, rows of two words
    for (std::size_t k = 0; k < bytes.nz; ++k)
        for (std::size_t j = 0; j < bytes.ny; ++j)
            for (std::size_t i = 0; i < bytes.nx; ++i)
                static_cast<std::uint8_t*>(bytes.data())[bytes.index(i, j, k)] =
                    std::uint8_t(std::clamp(255.0 - 12.0 * std::hypot(double(i) - 35.0, double(j) - 14.0, double(k) - 13.0), 0.0, 255.0));
    volumes.push_back(bytes);
    Volume refused = volumes[0];
    refused.samples[100] = std::nanf("");
    for (unsigned threads : {1u, 2u}) {
        cpu::Extractor extractor(threads);
        for (int pass = 0; pass < 2; ++pass)
            for (std::size_t at = 0; at < volumes.size(); ++at)
                for (Method m : kAllMethods) {
                    const Volume& v = volumes[at];
                    const float iso = v.type == SampleType::u8 ? 100.5f : 0.0f;
                    const std::string what = "volume " + std::to_string(at) + " " + std::string(method_name(m)) + ", " +
                                             std::to_string(threads) + " threads";
                    const Mesh kept = extractor.extract(v, iso, m);
                    EXPECT_TRUE(test::same_bytes(kept, cpu::extract(v, iso, m, threads))) << what;
                    EXPECT_GT(extractor.kept_bytes(), 0u) << what;
                    if (pass == 0 && at == 6 && m == Method::mt6) {
                        EXPECT_THROW(extractor.extract(refused, 0.0f, m), Error) << what;
                    }
                }
    }
}

TEST(CpuExtractor, LetsGoOfWorkingArraysLargerThanItKeeps) {
    const Volume small = objects::sample_object(objects::parse_object("sphere"), {16, 16, 16});
    const Volume large = objects::sample_object(objects::parse_object("sphere"), {96, 96, 96});
    cpu::Extractor extractor(2, std::size_t(512) << 10);
    extractor.extract(small, 0.0f, Method::mc);
    const std::size_t kept = extractor.kept_bytes();
    EXPECT_GT(kept, 0u);
    EXPECT_LE(kept, std::size_t(512) << 10);
    EXPECT_TRUE(test::same_bytes(extractor.extract(large, 0.0f, Method::mt6), cpu::extract(large, 0.0f, Method::mt6)));
    EXPECT_EQ(extractor.kept_bytes(), 0u);
    EXPECT_TRUE(test::same_bytes(extractor.extract(small, 0.0f, Method::mc), cpu::extract(small, 0.0f, Method::mc)));
}

TEST(Cpu, DeviceNamesRouteToTheReferenceAndTheFastPath) {
    const Volume v = objects::sample_object(objects::parse_object("csph"), {25, 27, 29});
    for (Method m : kAllMethods) {
        ExtractOptions options;
        options.method = m;
        ExtractInfo fast_info, ref_info;
        const Mesh fast = extract(v, options, &fast_info);
        options.device = "reference";
        const Mesh ref = extract(v, options, &ref_info);
        EXPECT_EQ(fast_info.device, "cpu");
        EXPECT_EQ(ref_info.device, "reference");
        EXPECT_TRUE(test::same_bytes(fast, ref)) << method_name(m);
    }
}

TEST(Cpu, BadInputIsRefused) {
    Volume v = test::random_field(5, 5, 5, 1);
    EXPECT_THROW(cpu::extract(v, std::nanf(""), Method::mc), Error);
    v.samples[7] = INFINITY;
    EXPECT_THROW(cpu::extract(v, 0.0f, Method::mc), Error);
}

// PASS 0 makes Volume::validate's sample checks; the errors must be its own.
TEST(Cpu, BadSamplesGiveVolumeValidatesMessages) {
    auto message = [](auto fn) {
        try {
            fn();
        } catch (const Error& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    auto expect_same_error = [&](const Volume& v, float iso, const std::string& what) {
        const std::string expected = message([&] {
            v.validate();
            validate_iso(iso);
        });
        ASSERT_NE(expected, "no error") << what;
        for (Method m : kAllMethods)
            for (unsigned threads : {1u, 2u, 3u})
                EXPECT_EQ(message([&] { cpu::extract(v, iso, m, threads); }), expected) << what << " " << method_name(m);
    };
    const Volume good = test::random_field(70, 9, 8, 4);  // rows longer than one SSE tail and one word
    for (std::size_t at : {std::size_t(0), std::size_t(5), std::size_t(69), std::size_t(70 * 9 * 3 + 41), good.size() - 1}) {
        Volume v = good;
        v.samples[at] = NAN;
        expect_same_error(v, 0.0f, "NaN at " + std::to_string(at));
        v.samples[at] = -INFINITY;
        expect_same_error(v, 0.0f, "-inf at " + std::to_string(at));
        v.samples[at] = 0x1p125f;
        expect_same_error(v, 0.0f, "2^125 at " + std::to_string(at));
        v.samples[at] = NAN;
        expect_same_error(v, NAN, "NaN sample and NaN iso at " + std::to_string(at));
        v.samples[at] = 3.0f;
        v.samples[good.size() - 1 - at] = -0x1p124f;
        expect_same_error(v, 0.0f, "gradient bound, sample " + std::to_string(at));
    }
    Volume steep = good;  // every sample in bounds, the gradient bound broken
    steep.samples[3] = 0x1p124f;
    steep.spacing = {1.0f, 1.0f, 0x1p-10f};
    expect_same_error(steep, 0.0f, "steep");
    Volume bad_iso = good;
    expect_same_error(bad_iso, INFINITY, "infinite iso");
    Volume short_of_samples = good;
    short_of_samples.samples.pop_back();
    expect_same_error(short_of_samples, 0.0f, "a sample missing");
    // At the bounds exactly, accepted as validate accepts them.
    for (float bound : {0x1p124f, -0x1p124f}) {
        Volume edge = good;
        for (float& s : edge.samples) s = bound;
        EXPECT_NO_THROW(edge.validate());
        EXPECT_NO_THROW(cpu::extract(edge, 0.0f, Method::ccl));
    }
    Volume near_edge = good;  // a span of 2^60 over a spacing of 1
    for (float& s : near_edge.samples) s = s > 0 ? 0x1p59f : -0x1p59f;
    EXPECT_NO_THROW(near_edge.validate());
    EXPECT_NO_THROW(cpu::extract(near_edge, 0.0f, Method::mc));
    near_edge.samples[0] = std::nextafter(0x1p59f, INFINITY);
    expect_same_error(near_edge, 0.0f, "a span just over 2^60");
}

}  // namespace
}  // namespace vkiso
