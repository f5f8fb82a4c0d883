// The committed seed files (tests/fuzz/corpus/, written by make_corpus.py
// with Python's struct/gzip/zlib, no vkiso code) read back as the grid that
// script describes: a check of the readers against a second, unrelated writer.
#include <io/mesh/mesh_readers.hpp>
#include <io/volume/volume_readers.hpp>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <tuple>

namespace vkiso {
namespace {

namespace fs = std::filesystem;

const fs::path kCorpus = fs::path(VKISO_TESTS_DIR) / "fuzz" / "corpus";

// `lps`: the file's world is ITK's LPS (MetaImage), which the reader turns
// into RAS, so x and y step backwards from the negated origin.
void expect_grid(const Volume& v, glm::vec3 origin, const std::string& what, bool lps = false) {
    ASSERT_EQ(v.nx, 4u) << what;
    ASSERT_EQ(v.ny, 3u) << what;
    ASSERT_EQ(v.nz, 2u) << what;
    for (std::size_t k = 0; k < 2; ++k)
        for (std::size_t j = 0; j < 3; ++j)
            for (std::size_t i = 0; i < 4; ++i) ASSERT_EQ(v.at(i, j, k), float(i + 10 * j + 100 * k)) << what;
    const double flip = lps ? -1 : 1;
    glm::dmat4 want(1.0);
    want[0][0] = 0.5 * flip, want[1][1] = 2.0 * flip, want[2][2] = 3.0;
    want[3] = glm::dvec4(flip * origin.x, flip * origin.y, origin.z, 1.0);
    EXPECT_EQ(index_to_world(v.unchecked_view()), want) << what;
}

TEST(Corpus, EveryValidSeedFileReadsAsTheGridItsScriptWrote) {
    int files = 0;
    for (const char* reader : {"nifti", "nrrd", "metaimage"})
        for (const auto& e : fs::directory_iterator(kCorpus / reader)) {
            if (e.path().filename().string().rfind("valid-", 0) != 0) continue;
            expect_grid(io::read_volume(e.path()), {-1, 5, 7}, e.path().string(), std::string(reader) == "metaimage");
            ++files;
        }
    EXPECT_EQ(files, 8);
}

TEST(Corpus, RawSeedsReadWithTheOptionsInTheirFirstBytes) {
    // The raw fuzzer's seeds start with nx, ny, nz, a type index, a big-endian flag.
    for (const auto& [file, type, big] : {std::tuple{"valid-u16-le.bin", "u16", false}, {"valid-i32-be.bin", "i32", true}}) {
        const fs::path p = kCorpus / "raw" / file;
        const fs::path body = fs::temp_directory_path() / (std::string("vkiso-corpus-") + file);
        {
            std::ifstream in(p, std::ios::binary);
            std::ofstream out(body, std::ios::binary);
            in.seekg(5);
            out << in.rdbuf();
        }
        const io::RawOptions raw{{4, 3, 2}, type, {0.5f, 2.0f, 3.0f}, big};
        expect_grid(io::read_volume(body, &raw), {0, 0, 0}, p.string());
        fs::remove(body);
    }
}

TEST(Corpus, PlySeedsReadAsTheTetrahedronTheirScriptWrote) {
    int files = 0;
    for (const auto& e : fs::directory_iterator(kCorpus / "ply")) {
        const Mesh m = io::read_ply(e.path());
        EXPECT_EQ(m.vertex_count(), 4u) << e.path();
        EXPECT_EQ(m.indices, (std::vector<std::uint32_t>{0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3})) << e.path();
        EXPECT_EQ(m.positions[3], glm::vec3(0, 0, 1)) << e.path();
        ++files;
    }
    EXPECT_EQ(files, 3);
}

}  // namespace
}  // namespace vkiso
