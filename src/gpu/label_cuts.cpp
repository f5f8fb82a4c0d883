#include "label_cuts.hpp"

#include <tables/edge_refs.hpp>
#include <tables/label_cells.hpp>
#include <vkiso/vkiso.hpp>

#include <bit>

namespace vkiso::gpu {

static_assert(kLabelFaceCorners == kLabelCases && kLabelEntriesFirst == kLabelFaceCorners + 24,
              "config.h's label table layout");
static_assert(3 * kLabelMostTriangles <= 4 * (kLabelEntryWords - 1), "an entry's words hold its references");

std::vector<std::int32_t> label_cuts() {
    std::vector<std::int32_t> words(std::size_t(kLabelEntriesFirst), 0);
    for (int f = 0; f < 6; ++f)
        for (int s = 0; s < 4; ++s)
            words[std::size_t(kLabelFaceCorners + 4 * f + s)] = label_cells::kFaceCorners[std::size_t(f)][std::size_t(s)];
    int entry = 0;
    for (int inside = 0; inside < kLabelCases; ++inside) {
        const int ambiguous = label_cells::ambiguous_faces(inside);
        words[std::size_t(inside)] = entry | ambiguous << 24;
        const int joins = ambiguous ? 1 << std::popcount(unsigned(ambiguous)) : 2;
        for (int j = 0; j < joins; ++j, ++entry) {
            const label_cells::Triangles t = label_cells::triangles(label_cells::cut_of(inside, j));
            if (t.count > kLabelMostTriangles) throw Error("internal: a label cut has more triangles than kLabelMostTriangles");
            std::int32_t e[kLabelEntryWords] = {t.count};
            for (int k = 0; k < 3 * t.count; ++k) {
                const int ref = tables::pack_ref(tables::kMcCubeEdges[t.edges[std::size_t(k)]]);
                e[1 + k / 4] |= std::int32_t(std::uint32_t(ref) << (8 * (k % 4)));
            }
            words.insert(words.end(), e, e + kLabelEntryWords);
        }
    }
    if (entry >= 1 << 24) throw Error("internal: the label cuts' entries do not fit 24 bits");
    return words;
}

}  // namespace vkiso::gpu
