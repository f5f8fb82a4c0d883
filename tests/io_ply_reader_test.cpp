// The PLY reader trusts no count in a header: a short file that claims
// millions or billions of elements or list entries is refused at once, before
// anything is allocated, and files that hold exactly what they claim still read.
#include "child_process.hpp"
#include "cli_runner.hpp"

#include <io/mesh/mesh_readers.hpp>

#include <gtest/gtest.h>

#include <cstring>

namespace vkiso {
namespace {

std::string header(const std::string& format, const std::string& vertices, const std::string& faces,
                   const std::string& count_type = "uchar") {
    return "ply\nformat " + format + " 1.0\nelement vertex " + vertices +
           "\nproperty float x\nproperty float y\nproperty float z\nelement face " + faces + "\nproperty list " +
           count_type + " uint vertex_indices\nend_header\n";
}

// Pads to 256 bytes, as the lying file of issue 8 was.
std::string padded(std::string s) {
    s.resize(std::max<std::size_t>(s.size(), 256), '\0');
    return s;
}

std::string error_of(const std::string& bytes) {
    try {
        io::parse_ply(bytes, "lie.ply");
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

struct Lie {
    const char* name;
    const char* vertices;
    const char* faces;
    const char* says;
};

const Lie kLies[] = {
    {"Vertices200M", "200000000", "0", "claims 200000000 vertex elements"},
    {"Vertices4e9", "4000000000", "0", "claims 4000000000 vertex"},
    {"VerticesMaxU64", "18446744073709551615", "0", "claims 18446744073709551615 vertex"},
    {"VerticesBeyondU64", "18446744073709551616", "0", "too large"},
    {"VerticesNegative", "-1", "0", "negative"},
    {"VerticesNegative4e9", "-4000000000", "0", "negative"},
    {"Faces200M", "0", "200000000", "claims 200000000 face elements"},
    {"Faces4e9", "0", "4000000000", "claims 4000000000 face"},
    {"FacesMaxU64", "0", "18446744073709551615", "claims 18446744073709551615 face"},
    {"FacesNegative", "0", "-7", "negative"},
};

class LyingPly : public ::testing::TestWithParam<Lie> {};

TEST_P(LyingPly, IsRefusedBeforeAllocatingInBinaryAndAscii) {
    for (const char* format : {"binary_little_endian", "binary_big_endian", "ascii"}) {
        const std::string bytes = padded(header(format, GetParam().vertices, GetParam().faces));
        ASSERT_EQ(bytes.size(), 256u);
        const std::string e = error_of(bytes);
        EXPECT_NE(e.find("lie.ply"), std::string::npos) << format << ": " << e;
        EXPECT_NE(e.find(GetParam().says), std::string::npos) << format << ": " << e;
    }
}

INSTANTIATE_TEST_SUITE_P(Cases, LyingPly, ::testing::ValuesIn(kLies),
                         [](const auto& info) { return std::string(info.param.name); });

TEST(LyingPly, AListLongerThanTheFileIsRefused) {
    for (const char* count_type : {"uint", "int", "float", "double"}) {
        std::string bytes = header("binary_little_endian", "3", "1", count_type) + std::string(36, '\0');
        const std::size_t at = bytes.size();
        if (std::string(count_type) == "double") {
            const double n = 1e300;  // beyond size_t: converting it would be undefined
            bytes.append(reinterpret_cast<const char*>(&n), 8);
        } else if (std::string(count_type) == "float") {
            const float n = 4e9f;
            bytes.append(reinterpret_cast<const char*>(&n), 4);
        } else {
            const std::uint32_t n = 2000000000u;
            bytes.append(reinterpret_cast<const char*>(&n), 4);
        }
        bytes += std::string(12, '\0');
        EXPECT_NE(error_of(bytes).find("truncated: a list claims"), std::string::npos)
            << count_type << " at " << at << ": " << error_of(bytes);
    }
    EXPECT_NE(error_of(header("ascii", "3", "1") + "0 0 0\n0 0 0\n0 0 0\n4000000000 0 1 2\n").find("list claims"),
              std::string::npos);
}

TEST(LyingPly, AnElementWithoutPropertiesCostsNothingWhateverItsCount) {
    // Its records take no bytes, so there is nothing to skip: no 2^64-step loop.
    const std::string bytes = "ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty float x\n"
                              "property float y\nproperty float z\nelement junk 18446744073709551615\nend_header\n" +
                              std::string(12, '\0');
    EXPECT_EQ(io::parse_ply(bytes, "junk.ply").vertex_count(), 1u);
}

TEST(HonestPly, FilesHoldingExactlyTheirCountsRead) {
    const std::string tri = "0 0 0\n1 0 0\n0 1 0\n3 0 1 2";  // ASCII, no newline at the end
    EXPECT_EQ(io::parse_ply(header("ascii", "3", "1") + tri, "a.ply").triangle_count(), 1u);
    EXPECT_EQ(io::parse_ply(header("ascii", "3", "0") + "0 0 0 1 0 0 0 1 0", "a.ply").vertex_count(), 3u);
    std::string binary = header("binary_little_endian", "3", "1") + std::string(36, '\0');
    binary += '\3';
    binary += std::string("\0\0\0\0\1\0\0\0\2\0\0\0", 12);
    EXPECT_EQ(io::parse_ply(binary, "b.ply").triangle_count(), 1u);
    // One byte short of the face is one face too many.
    EXPECT_NE(error_of(binary.substr(0, binary.size() - 1)).find("truncated"), std::string::npos);
}

TEST(LyingPly, Claiming200MVerticesFitsIn64MiB) {
    // The 256-byte file once allocated 4.6 GB. In a child, so the peak is
    // the read's own; measured as resident memory, which also works under
    // AddressSanitizer (an address-space limit does not).
    const auto dir = test::scratch_dir("ply-lie");
    const auto path = dir / "lie.ply";
    {
        std::ofstream f(path, std::ios::binary);
        f << padded(header("binary_little_endian", "200000000", "0"));
    }
    const int code = test::exit_code_in_child([&] {
        const long before = test::peak_resident_bytes();
        try {
            io::read_ply(path);
            return 5;
        } catch (const Error& e) {
            if (!std::strstr(e.what(), "claims 200000000")) return 3;
        } catch (...) {
            return 4;
        }
        return test::peak_resident_bytes() - before < (64L << 20) ? 0 : 6;
    });
    EXPECT_EQ(code, 0) << "3: another error, 4: not vkiso::Error, 5: read, 6: used over 64 MiB";
}

}  // namespace
}  // namespace vkiso
