// extract_piece (issue 32, vkiso.dask): a grid cut into boxes on all three
// axes, each extracted alone from its samples with the margin, joins by
// vertex key and triangle owner into extract()'s mesh byte for byte, for
// every method, on random fields and objects, with spacing, origin, a
// mirroring frame, integer samples and either facing; bad requests are
// refused naming what is wrong.
#include <objects/objects.hpp>

#include <vkiso/vkiso.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <map>
#include <numeric>
#include <random>
#include <string>
#include <vector>

namespace vkiso {
namespace {

using Triple = std::array<std::size_t, 3>;

// Samples [lo, hi) of `v` on each axis, copied, with the grid's placement.
Volume box_of(const Volume& v, Triple lo, Triple hi) {
    Volume b = Volume::of_type(v.type, hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]);
    b.spacing = v.spacing, b.origin = v.origin, b.frame = v.frame;
    const std::size_t size = sample_size(v.type);
    for (std::size_t k = 0; k < b.nz; ++k)
        for (std::size_t j = 0; j < b.ny; ++j)
            std::memcpy(static_cast<unsigned char*>(b.data()) + size * b.index(0, j, k),
                        static_cast<const unsigned char*>(v.data()) + size * v.index(lo[0], lo[1] + j, lo[2] + k),
                        size * b.nx);
    return b;
}

// The pieces of the boxes between consecutive cuts (0 and n included),
// joined as vkiso.dask joins them: grid row by grid row, box by box along
// x within a row, each box's run of the row's vertices and triangles;
// corners of other boxes' vertices resolved through their face keys.
Mesh extract_in_boxes(const Volume& v, const ExtractOptions& options, const std::array<std::vector<std::size_t>, 3>& cuts) {
    const Triple grid{v.nx, v.ny, v.nz};
    struct Placed {
        PieceRequest r;
        MeshPiece p;
        std::vector<std::size_t> vertex_first, triangle_first;  // each own row's first vertex and triangle in the piece
        std::vector<std::uint32_t> global;                      // each own vertex's index in the joined mesh
    };
    std::vector<Placed> pieces;
    for (std::size_t a = 0; a + 1 < cuts[2].size(); ++a)
        for (std::size_t b = 0; b + 1 < cuts[1].size(); ++b)
            for (std::size_t c = 0; c + 1 < cuts[0].size(); ++c) {
                PieceRequest r;
                r.grid = grid;
                r.own_begin = {cuts[0][c], cuts[1][b], cuts[2][a]};
                r.own_end = {cuts[0][c + 1], cuts[1][b + 1], cuts[2][a + 1]};
                Triple hi;
                for (int x = 0; x < 3; ++x) {
                    r.first[x] = r.own_begin[x] > kPieceMargin ? r.own_begin[x] - kPieceMargin : 0;
                    hi[x] = std::min(grid[x], r.own_end[x] + kPieceMargin);
                }
                Placed placed{r, extract_piece(box_of(v, r.first, hi).view(), r, options), {}, {}, {}};
                for (const auto& [counts, first] : {std::pair{&placed.p.vertex_rows, &placed.vertex_first},
                                                    std::pair{&placed.p.triangle_rows, &placed.triangle_first}}) {
                    first->assign(1, 0);
                    for (const std::uint32_t n : *counts) first->push_back(first->back() + n);
                }
                EXPECT_EQ(placed.vertex_first.back(), placed.p.mesh.vertex_count());
                EXPECT_EQ(placed.triangle_first.back(), placed.p.mesh.triangle_count());
                placed.global.resize(placed.p.mesh.vertex_count());
                pieces.push_back(std::move(placed));
            }
    // The piece holding row (j, k)'s points of x-box c, and the row's index in it.
    const auto owner = [&](std::size_t c, std::size_t j, std::size_t k) -> std::pair<Placed*, std::size_t> {
        for (Placed& q : pieces)
            if (q.r.own_begin[0] == cuts[0][c] && j >= q.r.own_begin[1] && j < q.r.own_end[1] && k >= q.r.own_begin[2] &&
                k < q.r.own_end[2])
                return {&q, (j - q.r.own_begin[1]) + (q.r.own_end[1] - q.r.own_begin[1]) * (k - q.r.own_begin[2])};
        ADD_FAILURE() << "no piece owns row " << j << ", " << k;
        return {nullptr, 0};
    };
    Mesh m;
    std::map<std::uint64_t, std::uint32_t> by_key;
    for (std::size_t k = 0; k < grid[2]; ++k)
        for (std::size_t j = 0; j < grid[1]; ++j)
            for (std::size_t c = 0; c + 1 < cuts[0].size(); ++c) {
                auto [q, row] = owner(c, j, k);
                for (std::size_t x = q->vertex_first[row]; x < q->vertex_first[row + 1]; ++x) {
                    q->global[x] = std::uint32_t(m.positions.size());
                    m.positions.push_back(q->p.mesh.positions[x]);
                    m.normals.push_back(q->p.mesh.normals[x]);
                }
            }
    for (const Placed& q : pieces)
        for (std::size_t f = 0; f < q.p.face_keys.size(); ++f) by_key[q.p.face_keys[f]] = q.global[q.p.face_vertices[f]];
    for (std::size_t k = 0; k < grid[2]; ++k)
        for (std::size_t j = 0; j < grid[1]; ++j)
            for (std::size_t c = 0; c + 1 < cuts[0].size(); ++c) {
                auto [q, row] = owner(c, j, k);
                for (std::size_t x = 3 * q->triangle_first[row]; x < 3 * q->triangle_first[row + 1]; ++x) {
                    const std::uint32_t corner = q->p.mesh.indices[x];
                    const std::size_t own = q->global.size();
                    if (corner < own) {
                        m.indices.push_back(q->global[corner]);
                        continue;
                    }
                    const auto at = by_key.find(q->p.foreign_keys.at(corner - own));
                    EXPECT_TRUE(at != by_key.end()) << "a corner names a vertex no piece has on its faces";
                    m.indices.push_back(at == by_key.end() ? 0 : at->second);
                }
            }
    return m;
}

Volume random_field(Triple n, unsigned seed) {
    Volume v = Volume::of_type(SampleType::f32, n[0], n[1], n[2]);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    for (float& s : v.samples) s = u(rng);
    return v;
}

ExtractOptions options_for(Method m, float iso, Inside inside = Inside::below) {
    ExtractOptions o;
    o.method = m;
    o.iso = iso;
    o.inside = inside;
    return o;
}

// Cuts of every kind: single planes, uneven boxes, boxes smaller than the margin.
const std::array<std::vector<std::size_t>, 3> kCuts = {std::vector<std::size_t>{0, 1, 2, 9, 10, 17},
                                                       std::vector<std::size_t>{0, 7, 8, 15},
                                                       std::vector<std::size_t>{0, 3, 12, 13}};

TEST(Piece, BoxesOnEveryAxisJoinToTheGridsMeshForEveryMethod) {
    Volume v = random_field({17, 15, 13}, 7);
    v.spacing = {0.5f, 1.25f, 3.0f};
    v.origin = {-7.25f, 0.1f, 3.0f};
    for (const Method m : kAllMethods) {
        const Mesh whole = extract(v, options_for(m, 0.0f));
        ASSERT_GT(whole.triangle_count(), 1000u);
        EXPECT_TRUE(extract_in_boxes(v, options_for(m, 0.0f), kCuts) == whole) << method_name(m);
    }
}

TEST(Piece, ObjectsWithAMirroringFrameAndEitherFacingJoin) {
    for (const std::string object : {"sphere:r=5", "torus:c=5,a=2", "csph:a=9,r=6"}) {
        Volume v = objects::sample_object(objects::parse_object(object), {17, 15, 13});
        glm::dmat4 frame(1.0);
        frame[0][0] = -1.0;  // x flipped: the winding reverses
        frame[1][2] = 0.5;   // and a shear
        v.frame = frame;
        for (const Method m : kAllMethods)
            for (const Inside inside : {Inside::below, Inside::above}) {
                const Mesh whole = extract(v, options_for(m, 0.0f, inside));
                EXPECT_TRUE(extract_in_boxes(v, options_for(m, 0.0f, inside), kCuts) == whole)
                    << object << " " << method_name(m) << " " << inside_name(inside);
            }
    }
}

TEST(Piece, IntegerSamplesJoin) {
    const Volume f = random_field({17, 15, 13}, 9);
    Volume v = Volume::of_type(SampleType::i16, f.nx, f.ny, f.nz);
    auto* s = reinterpret_cast<std::int16_t*>(v.typed.data());
    for (std::size_t q = 0; q < f.size(); ++q) s[q] = std::int16_t(std::lround(f.samples[q] * 1000.0f));
    for (const Method m : kAllMethods) EXPECT_TRUE(extract_in_boxes(v, options_for(m, 0.0f), kCuts) == extract(v, options_for(m, 0.0f)));
}

// The message of the Error `fn` throws, or "" where it throws none.
template <class Fn>
std::string error_of(Fn fn) {
    try {
        fn();
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

TEST(Piece, BadRequestsAreRefusedNamingTheAxis) {
    const Volume v = random_field({20, 20, 20}, 3);
    PieceRequest r;
    r.grid = {20, 20, 20};
    r.own_begin = {8, 0, 0};
    r.own_end = {12, 20, 20};
    r.first = {5, 0, 0};  // 3 samples before the own points, not 4
    const Volume box = box_of(v, r.first, {16, 20, 20});
    EXPECT_NE(error_of([&] { extract_piece(box, r, options_for(Method::mc, 0.0f)); }).find("samples [5, 16) on x; points [8, 12) need samples [4, 16)"),
              std::string::npos);
    r.first = {4, 0, 0};
    const Volume good = box_of(v, r.first, {16, 20, 20});
    EXPECT_EQ(error_of([&] { extract_piece(good, r, options_for(Method::mc, 0.0f)); }), "");
    PieceRequest past = r;
    past.own_end = {12, 21, 20};
    EXPECT_NE(error_of([&] { extract_piece(good, past, options_for(Method::mc, 0.0f)); }).find("on y are empty or reach past"),
              std::string::npos);
    ExtractOptions drop = options_for(Method::mc, 0.0f);
    drop.drop_degenerate = true;
    EXPECT_NE(error_of([&] { extract_piece(good, r, drop); }).find("drop_degenerate"), std::string::npos);
}

TEST(Piece, ABadSampleIsNamedByItsGridIndex) {
    Volume v = random_field({20, 20, 20}, 3);
    v.samples[v.index(9, 3, 17)] = std::nanf("");
    PieceRequest r;
    r.grid = {20, 20, 20};
    r.own_begin = {8, 0, 10};
    r.own_end = {12, 20, 20};
    r.first = {4, 0, 6};
    const Volume box = box_of(v, r.first, {16, 20, 20});
    EXPECT_EQ(error_of([&] { extract_piece(box, r, options_for(Method::mc, 0.0f)); }),
              "volume: sample (9, 3, 17) is NaN; samples must be finite");
}

}  // namespace
}  // namespace vkiso
