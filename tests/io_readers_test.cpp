// Volume readers: every format and sample type round-trips (samples, spacing,
// origin), orientation rules hold, and the same field gives the same mesh from
// every format.
#include "cli_runner.hpp"
#include "io_volume_files.hpp"
#include "mesh_checks.hpp"

#include <io/volume/volume_readers.hpp>

#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <tuple>

namespace vkiso {
namespace {

using test::nifti_placed;
using test::placed_field;

void expect_same_volume(const Volume& got, const Volume& want, const std::string& what) {
    EXPECT_EQ(got.nx, want.nx) << what;
    EXPECT_EQ(got.ny, want.ny) << what;
    EXPECT_EQ(got.nz, want.nz) << what;
    EXPECT_EQ(got.spacing, want.spacing) << what;
    EXPECT_EQ(got.origin, want.origin) << what;
    EXPECT_EQ(test::floats_of(got), want.samples) << what;
}

// As expect_same_volume, and the samples kept in the type they were stored as
// where that is one of the five in-memory types, else converted to f32.
void expect_same_volume(const Volume& got, const Volume& want, test::Type stored, const std::string& what) {
    expect_same_volume(got, want, what);
    EXPECT_EQ(got.type, test::kept_type(stored)) << what << ": in memory " << sample_type_name(got.type);
}

// Samples of the test field shifted into a type's range (i8 cannot hold 101).
Volume for_type(Volume v, test::Type t) {
    if (t == test::Type::i8)
        for (float& s : v.samples) s -= 100;
    if (t == test::Type::i16 || t == test::Type::i32 || t == test::Type::f32 || t == test::Type::f64)
        for (float& s : v.samples) s = s * 3 - 450;  // negative values too
    return v;
}

class EveryType : public ::testing::TestWithParam<test::Type> {};

TEST_P(EveryType, NiftiOneAndTwoRoundTripInBothByteOrdersGzippedOrNot) {
    const auto dir = test::scratch_dir(std::string("nifti-") + test::type_name(GetParam()));
    const Volume want = for_type(placed_field(), GetParam());
    for (int version : {1, 2})
        for (bool big : {false, true})
            for (bool gz : {false, true}) {
                const auto p = dir / (std::string("v") + (big ? "b" : "l") + std::to_string(version) + (gz ? ".nii.gz" : ".nii"));
                test::write_nifti(p, want, nifti_placed(want, version, GetParam(), big, gz));
                const io::VolumeFile f = io::read_volume_file(p);
                expect_same_volume(f.volume, want, GetParam(), p.string());
                EXPECT_EQ(f.format, version == 1 ? "NIfTI-1" : "NIfTI-2");
                EXPECT_EQ(io::stored_type_name(f.stored), test::type_name(GetParam()));
            }
}

TEST_P(EveryType, NrrdRoundTripsAttachedOrDetachedRawOrGzip) {
    const auto dir = test::scratch_dir(std::string("nrrd-") + test::type_name(GetParam()));
    const Volume want = for_type(placed_field(), GetParam());
    for (bool big : {false, true})
        for (bool gz : {false, true})
            for (bool detached : {false, true}) {
                const auto p = dir / (std::string("v") + (big ? "b" : "l") + (gz ? "z" : "r") + (detached ? ".nhdr" : ".nrrd"));
                test::write_nrrd(p, want, {GetParam(), big, gz, detached, true});
                const io::VolumeFile f = io::read_volume_file(p);
                expect_same_volume(f.volume, want, GetParam(), p.string());
                EXPECT_EQ(io::stored_type_name(f.stored), test::type_name(GetParam()));
            }
}

TEST_P(EveryType, MetaImageRoundTripsLocalOrSeparateRawOrCompressed) {
    const auto dir = test::scratch_dir(std::string("meta-") + test::type_name(GetParam()));
    const Volume want = for_type(placed_field(), GetParam());
    for (bool big : {false, true})
        for (bool z : {false, true})
            for (bool separate : {false, true}) {
                const auto p = dir / (std::string("v") + (big ? "b" : "l") + (z ? "z" : "r") + (separate ? ".mhd" : ".mha"));
                test::write_metaimage(p, want, {GetParam(), big, z, separate});
                const io::VolumeFile f = io::read_volume_file(p);
                expect_same_volume(f.volume, want, GetParam(), p.string());
                EXPECT_EQ(io::stored_type_name(f.stored), test::type_name(GetParam()));
            }
}

TEST_P(EveryType, RawRoundTripsWithItsDimsTypeAndSpacing) {
    const auto dir = test::scratch_dir(std::string("raw-") + test::type_name(GetParam()));
    Volume want = for_type(placed_field(), GetParam());
    want.origin = glm::vec3(0.0f);  // raw has no origin
    for (bool big : {false, true}) {
        const auto p = dir / (big ? "v.be.bin" : "v.le.bin");
        test::write_bytes(p, test::encode(want.samples, GetParam(), big));
        const io::RawOptions raw{{want.nx, want.ny, want.nz}, test::type_name(GetParam()), want.spacing, big};
        expect_same_volume(io::read_volume(p, &raw), want, GetParam(), p.string());
    }
}

INSTANTIATE_TEST_SUITE_P(Types, EveryType, ::testing::ValuesIn(test::kAllTypes),
                         [](const auto& info) { return std::string(test::type_name(info.param)); });

TEST(Nifti, ScaleSlopeAndInterceptAreApplied) {
    const auto dir = test::scratch_dir("nifti-scale");
    const Volume stored = test::test_field();
    test::NiftiOptions o;
    o.slope = 0.5, o.inter = -3.0;
    test::write_nifti(dir / "s.nii", stored, o);
    const Volume got = io::read_volume(dir / "s.nii");
    for (std::size_t s = 0; s < got.size(); ++s) ASSERT_EQ(got.samples[s], float(0.5 * stored.samples[s] - 3.0)) << s;
    // slope 0 means "no scaling" in the standard, whatever the intercept says
    o.slope = 0, o.inter = 7;
    test::write_nifti(dir / "z.nii", stored, o);
    const Volume unscaled = io::read_volume(dir / "z.nii");
    EXPECT_EQ(unscaled.type, SampleType::i16);  // kept as stored
    EXPECT_EQ(test::floats_of(unscaled), stored.samples);
}

TEST(Nifti, ScaledSamplesAreConvertedToFloatAndUnscaledOnesKeptGzippedOrNot) {
    const auto dir = test::scratch_dir("nifti-kept");
    for (bool gz : {false, true})
        for (test::Type t : {test::Type::u8, test::Type::i8, test::Type::u16, test::Type::i16, test::Type::f32}) {
            const Volume stored = for_type(test::test_field(), t);
            test::NiftiOptions o;
            o.type = t, o.gz = gz, o.big_endian = gz;  // the gzipped ones big-endian: swapped in place
            const std::string what = std::string(test::type_name(t)) + (gz ? " gz" : "");
            const auto plain = dir / (std::string("k") + test::type_name(t) + (gz ? ".nii.gz" : ".nii"));
            test::write_nifti(plain, stored, o);
            const Volume kept = io::read_volume(plain);
            EXPECT_EQ(kept.type, test::kept_type(t)) << what;
            EXPECT_EQ(test::floats_of(kept), stored.samples) << what;
            o.slope = 2, o.inter = 1;  // any scaling: float
            const auto scaled = dir / (std::string("s") + test::type_name(t) + (gz ? ".nii.gz" : ".nii"));
            test::write_nifti(scaled, stored, o);
            const Volume converted = io::read_volume(scaled);
            ASSERT_EQ(converted.type, SampleType::f32) << what;
            EXPECT_TRUE(converted.typed.empty()) << what;
            for (std::size_t s = 0; s < converted.size(); ++s)
                ASSERT_EQ(converted.samples[s], float(2.0 * stored.samples[s] + 1.0)) << what << " " << s;
        }
}

TEST(Nifti, GzippedDataShortOfOrBeyondTheHeaderIsRefused) {
    const auto dir = test::scratch_dir("nifti-gz-size");
    const Volume v = test::test_field();
    test::NiftiOptions o;
    o.type = test::Type::u8;
    test::write_nifti(dir / "ok.nii", v, o);
    std::ifstream in(dir / "ok.nii", std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    for (const auto& [name, body, word] : {std::tuple{"short.nii.gz", bytes.substr(0, bytes.size() - 3), "truncated"},
                                           {"long.nii.gz", bytes + "xyz", "disagree"}}) {
        test::write_bytes(dir / name, test::gzip(body));
        try {
            io::read_volume(dir / name);
            ADD_FAILURE() << name << " accepted";
        } catch (const Error& e) {
            EXPECT_NE(std::string(e.what()).find(word), std::string::npos) << e.what();
        }
    }
}

TEST(Nifti, SformWinsOverQformWhichWinsOverPixdim) {
    const auto dir = test::scratch_dir("nifti-frames");
    const Volume v = test::test_field();
    test::NiftiOptions o;
    o.pixdim[0] = 2, o.pixdim[1] = 3, o.pixdim[2] = 4;
    o.qform_code = 1;
    o.qoffset[0] = 5, o.qoffset[1] = 6, o.qoffset[2] = 7;
    o.sform_code = 1;
    o.srow[0][0] = 0.5, o.srow[1][1] = 0.25, o.srow[2][2] = 0.125;
    o.srow[0][3] = -1, o.srow[1][3] = -2, o.srow[2][3] = -3;
    test::write_nifti(dir / "both.nii", v, o);
    Volume got = io::read_volume(dir / "both.nii");
    EXPECT_EQ(got.spacing, glm::vec3(0.5f, 0.25f, 0.125f));
    EXPECT_EQ(got.origin, glm::vec3(-1, -2, -3));
    o.sform_code = 0;
    test::write_nifti(dir / "qform.nii", v, o);
    got = io::read_volume(dir / "qform.nii");
    EXPECT_EQ(got.spacing, glm::vec3(2, 3, 4));
    EXPECT_EQ(got.origin, glm::vec3(5, 6, 7));
    o.qform_code = 0;
    test::write_nifti(dir / "none.nii", v, o);
    got = io::read_volume(dir / "none.nii");
    EXPECT_EQ(got.spacing, glm::vec3(2, 3, 4));
    EXPECT_EQ(got.origin, glm::vec3(0));
}

// A 180° qform rotation about z (quaternion b,c,d = 0,0,1) reverses x and y:
// each sample must keep its world position, so the volume is flipped in memory.
TEST(Nifti, AxesThatStepBackwardsAreFlippedKeepingEveryWorldPosition) {
    const auto dir = test::scratch_dir("nifti-flip");
    const Volume v = test::test_field();
    test::NiftiOptions o;
    o.qform_code = 1;
    o.quatern[2] = 1;
    o.pixdim[0] = 2, o.pixdim[1] = 3, o.pixdim[2] = 4;
    o.qoffset[0] = 100, o.qoffset[1] = 200, o.qoffset[2] = 300;
    test::write_nifti(dir / "rot.nii", v, o);
    const io::VolumeFile f = io::read_volume_file(dir / "rot.nii");
    const Volume& got = f.volume;
    EXPECT_EQ(got.spacing, glm::vec3(2, 3, 4));
    for (std::size_t k = 0; k < v.nz; ++k)
        for (std::size_t j = 0; j < v.ny; ++j)
            for (std::size_t i = 0; i < v.nx; ++i) {
                // file sample (i,j,k) lies at (100 - 2i, 200 - 3j, 300 + 4k)
                const glm::vec3 world(100.0f - 2.0f * float(i), 200.0f - 3.0f * float(j), 300.0f + 4.0f * float(k));
                const glm::vec3 idx = (world - got.origin) / got.spacing;
                ASSERT_EQ(got.at(std::size_t(idx.x + 0.5f), std::size_t(idx.y + 0.5f), std::size_t(idx.z + 0.5f)),
                          v.at(i, j, k));
            }
    EXPECT_NE(f.frame.find("flipped"), std::string::npos) << f.frame;
}

TEST(Nrrd, SpacingsAloneGiveOriginZero) {
    const auto dir = test::scratch_dir("nrrd-spacings");
    Volume want = placed_field();
    test::write_nrrd(dir / "s.nrrd", want, {test::Type::i16, false, false, false, false});
    want.origin = glm::vec3(0.0f);
    expect_same_volume(io::read_volume(dir / "s.nrrd"), want, "spacings");
}

TEST(MetaImage, TransformMatrixThatFlipsAnAxisKeepsWorldPositions) {
    const auto dir = test::scratch_dir("meta-flip");
    const Volume v = test::test_field();
    const std::string head = "ObjectType = Image\nNDims = 3\nTransformMatrix = 1 0 0 0 -1 0 0 0 1\nOffset = 1 2 3\n"
                             "ElementSpacing = 1 2 1\nDimSize = 9 7 6\nElementType = MET_FLOAT\nElementDataFile = LOCAL\n";
    test::write_bytes(dir / "f.mha", head + test::encode(v.samples, test::Type::f32, false));
    const Volume got = io::read_volume(dir / "f.mha");
    EXPECT_EQ(got.origin, glm::vec3(1, 2 - 2 * 6, 3));
    EXPECT_EQ(got.spacing, glm::vec3(1, 2, 1));
    EXPECT_EQ(got.at(0, 0, 0), v.at(0, 6, 0));
    EXPECT_EQ(got.at(3, 6, 2), v.at(3, 0, 2));
}

TEST(Readers, NanSamplesAreRefusedNamingTheFileAndIndex) {
    const auto dir = test::scratch_dir("nan");
    Volume v = test::test_field();
    v.samples[v.index(2, 3, 4)] = std::nanf("");
    test::write_nrrd(dir / "nan.nrrd", v, {test::Type::f32, false, false, false, true});
    try {
        io::read_volume(dir / "nan.nrrd");
        FAIL() << "NaN accepted";
    } catch (const Error& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("nan.nrrd"), std::string::npos) << what;
        EXPECT_NE(what.find("(2, 3, 4)"), std::string::npos) << what;
        EXPECT_NE(what.find("NaN"), std::string::npos) << what;
    }
}

TEST(Readers, TheSameFieldFromEveryFormatGivesTheSameMesh) {
    const auto dir = test::scratch_dir("same-mesh");
    const Volume v = placed_field();
    test::write_nifti(dir / "a.nii.gz", v, nifti_placed(v, 1, test::Type::i16, false, true));
    test::write_nifti(dir / "b.nii", v, nifti_placed(v, 2, test::Type::f64, true, false));
    test::write_nrrd(dir / "c.nhdr", v, {test::Type::u8, true, true, true, true});
    test::write_metaimage(dir / "d.mha", v, {test::Type::i32, true, true, false});
    test::write_bytes(dir / "e.raw", test::encode(v.samples, test::Type::u16, false));
    const io::RawOptions raw{{v.nx, v.ny, v.nz}, "u16", v.spacing, false};
    Volume from_raw = io::read_volume(dir / "e.raw", &raw);
    from_raw.origin = v.origin;  // raw files carry no origin
    for (Method m : kAllMethods) {
        ExtractOptions opt;
        opt.method = m;
        opt.iso = 160.5f;
        const Mesh want = extract(v, opt);
        ASSERT_GT(want.triangle_count(), 50u);
        for (const char* f : {"a.nii.gz", "b.nii", "c.nhdr", "d.mha"})
            EXPECT_TRUE(test::same_bytes(extract(io::read_volume(dir / f), opt), want)) << f << " " << method_name(m);
        EXPECT_TRUE(test::same_bytes(extract(from_raw, opt), want)) << "raw " << method_name(m);
    }
}

}  // namespace
}  // namespace vkiso
