// vkiso-mpi's decomposition without MPI: a grid cut into slabs of z-planes,
// each extracted on its own as a rank would (its sample planes only, placed
// by VolumeView::first_plane), and its own piece cut out by plane offsets,
// joins into the one-machine mesh byte for byte, on every device, method,
// object and odd size, with as many slabs as planes and more.
#include "gpu_test_env.hpp"
#include "mesh_checks.hpp"

#include <mpi/slabs.hpp>
#include <objects/objects.hpp>

#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

namespace vkiso {
namespace {

// Planes [begin, end) of `v`, copied, as a slab that knows its place.
struct Slab {
    Volume samples;
    VolumeView view() const {
        VolumeView s = samples.view();
        s.first_plane = first_plane;
        return s;
    }
    std::size_t first_plane = 0;
};

Slab slab_of(const Volume& v, mpi::PlaneRange planes) { return {mpi::copy_planes(v, planes), planes.begin}; }

ExtractOptions with_plane_offsets(Method m, float iso, const std::string& device) {
    ExtractOptions options;
    options.method = m;
    options.iso = iso;
    options.device = device;
    options.plane_offsets = true;
    return options;
}

// Every slab of `split` extracted alone and joined.
Mesh extract_in_slabs(const Volume& v, float iso, Method m, const std::string& device,
                      const std::vector<mpi::PlaneRange>& split) {
    std::vector<mpi::Piece> pieces;
    for (const mpi::PlaneRange own : split) {
        if (own.size() == 0) continue;
        const Slab slab = slab_of(v, mpi::sample_planes(own, v.nz));
        ExtractInfo info;
        Mesh mesh = extract(slab.view(), with_plane_offsets(m, iso, device), &info);
        EXPECT_EQ(info.plane_offsets.size(), slab.samples.nz + 1);
        pieces.push_back(mpi::own_piece(std::move(mesh), info.plane_offsets, slab.first_plane, own));
    }
    return mpi::join_pieces(pieces);
}

std::vector<mpi::PlaneRange> even_split(std::size_t nz, std::size_t ranks) {
    return mpi::split_planes(std::vector<double>(nz, 1.0), ranks);
}

void expect_slabs_join_to_the_grid(const Volume& v, float iso, const std::string& device, const std::string& what,
                                   std::vector<std::size_t> slab_counts = {}) {
    if (slab_counts.empty()) slab_counts = {1, 2, 3, 4, v.nz + 2};
    for (const Method m : kAllMethods) {
        ExtractInfo info;
        const Mesh whole = extract(v, with_plane_offsets(m, iso, device), &info);
        ASSERT_EQ(info.plane_offsets.size(), v.nz + 1);
        EXPECT_EQ(info.plane_offsets.back(), (PlaneOffset{whole.vertex_count(), whole.triangle_count()}));
        for (const std::size_t ranks : slab_counts) {
            const Mesh joined = extract_in_slabs(v, iso, m, device, even_split(v.nz, ranks));
            EXPECT_TRUE(test::same_bytes(joined, whole))
                << what << " " << method_name(m) << " on " << device << " in " << ranks << " slabs";
        }
    }
}

TEST(Slabs, ObjectsInSlabsJoinToTheGridsMeshOnTheCpu) {
    for (const char* object : {"sphere:r=7", "torus:c=8,a=3", "csph", "noisedsph:r=7", "sombrero"})
        expect_slabs_join_to_the_grid(objects::sample_object(objects::parse_object(object), {19, 17, 15}), 0.0f, "cpu",
                                      object);
}

TEST(Slabs, RandomFieldsInSlabsJoinToTheGridsMeshOnTheReferenceAndTheCpu) {
    expect_slabs_join_to_the_grid(test::random_field(13, 11, 9, 7), 0.0f, "reference", "random 13x11x9");
    expect_slabs_join_to_the_grid(test::random_field(21, 6, 3, 8), 0.0f, "cpu", "random with 3 planes");
}

TEST(Slabs, TypedSamplesInSlabsJoinToTheGridsMesh) {
    Volume v = Volume::of_type(SampleType::u16, 17, 15, 14);
    for (std::size_t q = 0; q < v.size(); ++q) {
        const std::uint16_t s = std::uint16_t((q * 2654435761u) >> 20);
        std::memcpy(v.typed.data() + 2 * q, &s, 2);
    }
    expect_slabs_join_to_the_grid(v, 2047.5f, "cpu", "u16");
}

TEST(Slabs, ObjectsInSlabsJoinToTheGridsMeshOnLavapipe) {
    // (Each extraction makes its own Vulkan context: two splits suffice.)
    expect_slabs_join_to_the_grid(objects::sample_object(objects::parse_object("torus:c=8,a=3"), {21, 19, 13}), 0.0f,
                                  "lavapipe", "torus", {3, 15});
}

// A slab sampled on its own is the grid's planes, noise and all.
TEST(Slabs, AnObjectSampledPlaneByPlaneIsTheGridsSamples) {
    const objects::Object o = objects::parse_object("noisedsph:r=6");
    const Volume whole = objects::sample_object(o, {15, 14, 13});
    const Volume part = objects::sample_object_planes(o, {15, 14, 13}, 4, 9);
    ASSERT_EQ(part.nz, 5u);
    EXPECT_EQ(std::memcmp(part.samples.data(), whole.samples.data() + 4 * 15 * 14, part.samples.size() * 4), 0);
    // One plane alone too (a streamed read may ask for one).
    const Volume one = objects::sample_object_planes(o, {15, 14, 13}, 12, 13);
    ASSERT_EQ(one.nz, 1u);
    EXPECT_EQ(std::memcmp(one.samples.data(), whole.samples.data() + 12 * 15 * 14, one.samples.size() * 4), 0);
    EXPECT_THROW(objects::sample_object_planes(o, {15, 14, 1}, 0, 1), Error);  // a grid of one plane is none
    EXPECT_THROW(objects::sample_object_planes(o, {15, 14, 13}, 9, 9), Error);
    EXPECT_THROW(objects::sample_object_planes(o, {15, 14, 13}, 9, 14), Error);
}

// The split follows the work: planes with surface are shared out, planes
// without are cheap; every plane lands in exactly one range, in order.
TEST(Slabs, PlanesAreSplitByTheirWork) {
    std::vector<double> work(100, 1.0);
    for (std::size_t k = 80; k < 100; ++k) work[k] = 50.0;
    const auto split = mpi::split_planes(work, 4);
    ASSERT_EQ(split.size(), 4u);
    EXPECT_EQ(split.front().begin, 0u);
    EXPECT_EQ(split.back().end, 100u);
    for (std::size_t r = 1; r < 4; ++r) EXPECT_EQ(split[r].begin, split[r - 1].end);
    EXPECT_GT(split[0].size(), 60u);  // the cheap planes go to one rank
    EXPECT_LE(split[3].size(), 7u);
    const auto few = mpi::split_planes(std::vector<double>(3, 1.0), 5);
    std::size_t covered = 0;
    for (const auto& r : few) covered += r.size();
    EXPECT_EQ(covered, 3u);
    EXPECT_EQ(few.back().end, 3u);
}

// The work estimate counts the rows of cells the iso crosses.
TEST(Slabs, PlaneWorkFindsTheSurface) {
    const Volume v = objects::sample_object(objects::parse_object("sphere:r=5"), {21, 21, 41});
    const auto work = mpi::plane_work(v.view(), 0.0f, {0, 41}, 41);
    ASSERT_EQ(work.size(), 41u);
    EXPECT_GT(work[20], work[2] + 21.0);  // through the sphere's middle
    EXPECT_DOUBLE_EQ(work[2], work[38]);  // far from it: the reading cost only
}

}  // namespace
}  // namespace vkiso
