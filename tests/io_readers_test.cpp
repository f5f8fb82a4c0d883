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
#include <sstream>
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
    // pixdim alone as nibabel reads it: x to the left, the grid centred at 0.
    glm::dmat4 want(1.0);
    want[0][0] = -2, want[1][1] = 3, want[2][2] = 4;
    want[3] = glm::dvec4(2.0 * double(v.nx - 1) / 2, -3.0 * double(v.ny - 1) / 2, -4.0 * double(v.nz - 1) / 2, 1);
    EXPECT_EQ(index_to_world(got.unchecked_view()), want);
}

// index_to_world of the volume read: where its frame puts sample (i, j, k).
glm::dvec3 world_of(const Volume& v, double i, double j, double k) {
    return glm::dvec3(index_to_world(v.unchecked_view()) * glm::dvec4(i, j, k, 1.0));
}

// A 180° qform rotation about z (quaternion b,c,d = 0,0,1) reverses x and y.
// The samples stay as stored (a mirrored copy would change Marching Cubes'
// surface); the frame puts each where the header says.
TEST(Nifti, AxesThatStepBackwardsKeepTheSamplesAsStoredAndTheirWorldPositions) {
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
    EXPECT_EQ(test::floats_of(got), test::floats_of(v));
    for (std::size_t k = 0; k < v.nz; k += v.nz - 1)
        for (std::size_t j = 0; j < v.ny; j += v.ny - 1)
            for (std::size_t i = 0; i < v.nx; i += v.nx - 1)
                EXPECT_EQ(world_of(got, double(i), double(j), double(k)),
                          glm::dvec3(100.0 - 2.0 * double(i), 200.0 - 3.0 * double(j), 300.0 + 4.0 * double(k)));
    EXPECT_EQ(f.world.orientation, "LPS");
    EXPECT_NE(f.frame.find("LPS, axis-aligned"), std::string::npos) << f.frame;
}

// A qform's flip is qfac (pixdim[0]) alone; pixdim's magnitudes are the
// voxel size, as nibabel reads them. pixdim -2,1,1 once flipped x: the mesh
// lay mirrored, its centroid at x = -6 where nibabel puts it at +6.
TEST(Nifti, AQformsFlipIsQfacAndPixdimsMagnitudesAreTheSpacing) {
    const auto dir = test::scratch_dir("nifti-qfac");
    const Volume v = test::test_field();
    for (double qfac : {1.0, -1.0})
        for (const std::array<double, 3> pixdim : {std::array<double, 3>{-2, 1, 1}, {2, -1, -3}, {2, 1, 3}}) {
            test::NiftiOptions o;
            o.qform_code = 1;
            o.qfac = qfac;
            o.pixdim[0] = pixdim[0], o.pixdim[1] = pixdim[1], o.pixdim[2] = pixdim[2];
            o.qoffset[0] = 10, o.qoffset[1] = 20, o.qoffset[2] = 30;
            test::write_nifti(dir / "q.nii", v, o);
            const io::VolumeFile f = io::read_volume_file(dir / "q.nii");
            const std::string what = "qfac " + std::to_string(qfac) + ", pixdim " + std::to_string(pixdim[0]) + "," +
                                     std::to_string(pixdim[1]) + "," + std::to_string(pixdim[2]);
            // x and y never flip; z steps back with qfac -1, so sample k lies at 30 - 3k.
            const double dz = std::abs(pixdim[2]) * qfac;
            EXPECT_EQ(world_of(f.volume, 1, 2, 3), glm::dvec3(10 + std::abs(pixdim[0]), 20 + 2 * std::abs(pixdim[1]),
                                                             30 + 3 * dz)) << what;
            EXPECT_EQ(f.world.orientation, qfac < 0 ? "RAI" : "RAS") << what;
            EXPECT_EQ(f.volume.at(1, 2, 0), v.at(1, 2, 0)) << what;  // as stored
        }
}

// nibabel refuses a valid slope with a NaN or infinite intercept; so does
// vkiso (once it dropped the slope, halving every value of slope 2).
TEST(Nifti, AValidSlopeWithANonFiniteInterceptIsRefused) {
    const auto dir = test::scratch_dir("nifti-nan-inter");
    const Volume v = test::test_field();
    for (int version : {1, 2})
        for (double inter : {double(std::nanf("")), double(INFINITY)}) {
            test::NiftiOptions o;
            o.version = version;
            o.slope = 2, o.inter = inter;
            test::write_nifti(dir / "s.nii", v, o);
            try {
                io::read_volume(dir / "s.nii");
                ADD_FAILURE() << "intercept " << inter << " accepted (NIfTI-" << version << ")";
            } catch (const Error& e) {
                const std::string what = e.what();
                EXPECT_NE(what.find("s.nii: scl_inter is"), std::string::npos) << what;
                EXPECT_NE(what.find("scl_slope is 2"), std::string::npos) << what;
            }
        }
    // A non-finite slope still means "no scaling", whatever the intercept.
    test::NiftiOptions o;
    o.slope = double(std::nanf("")), o.inter = double(std::nanf(""));
    test::write_nifti(dir / "none.nii", v, o);
    EXPECT_EQ(test::floats_of(io::read_volume(dir / "none.nii")), v.samples);
}

// The numbers of "(a,b,c) (d,e,f) ...", in order.
std::vector<double> numbers_in(std::string text) {
    for (char& c : text)
        if (c == '(' || c == ')' || c == ',') c = ' ';
    std::istringstream in(text);
    std::vector<double> out;
    for (double x; in >> x;) out.push_back(x);
    return out;
}

// NRRD header text with `space directions` DIRS and origin 0.
std::string nrrd_with_directions(const Volume& v, const std::string& dirs) {
    return "NRRD0004\ntype: float\ndimension: 3\nsizes: " + std::to_string(v.nx) + " " + std::to_string(v.ny) + " " +
           std::to_string(v.nz) + "\nendian: little\nencoding: raw\nspace dimension: 3\nspace directions: " + dirs +
           "\nspace origin: (0,0,0)\n\n" + test::encode(v.samples, test::Type::f32, false);
}

std::string metaimage_with_matrix(const Volume& v, const std::string& matrix, const std::string& spacing = "1 1 1") {
    return "ObjectType = Image\nNDims = 3\nTransformMatrix = " + matrix + "\nOffset = 0 0 0\nElementSpacing = " +
           spacing + "\nDimSize = " + std::to_string(v.nx) + " " + std::to_string(v.ny) + " " + std::to_string(v.nz) +
           "\nElementType = MET_FLOAT\nElementDataFile = LOCAL\n" + test::encode(v.samples, test::Type::f32, false);
}

// A frame of rank < 3 places no grid: refused, naming the header field, in
// every format (once read as spacing 1, 1, 1, "oblique: rotation dropped").
TEST(Readers, SingularFramesAreRefusedNamingTheHeaderField) {
    const auto dir = test::scratch_dir("singular");
    const Volume v = test::test_field();
    struct Case {
        std::string file, bytes, want;
    };
    std::vector<Case> cases = {
        {"equal.nrrd", nrrd_with_directions(v, "(1,0,0) (1,0,0) (0,0,1)"), "space directions: vectors 1 and 2 are parallel"},
        {"opposite.nrrd", nrrd_with_directions(v, "(0,2,0) (0,0,1) (0,-4,0)"), "space directions: vectors 1 and 3 are parallel"},
        {"plane.nrrd", nrrd_with_directions(v, "(1,0,0) (0,1,0) (1,1,0)"), "space directions: the three vectors lie in one plane"},
        {"zero.nrrd", nrrd_with_directions(v, "(1,0,0) (0,0,0) (0,0,1)"), "space directions: vector 2 (axis y) is zero"},
        {"rank2.mha", metaimage_with_matrix(v, "1 0 0 0 1 0 1 1 0"), "TransformMatrix: the three rows lie in one plane"},
        {"equal.mha", metaimage_with_matrix(v, "0 1 0 0 1 0 0 0 1"), "TransformMatrix: rows 1 and 2 are parallel"},
        {"zero.mha", metaimage_with_matrix(v, "1 0 0 0 1 0 0 0 1", "1 0 1"), "ElementSpacing: spacing 2 (axis y) is zero"},
    };
    {
        test::NiftiOptions o;
        o.sform_code = 1;
        o.srow[0][0] = 1, o.srow[0][1] = 1;  // columns 1 and 2 both (1, 0, 0)
        o.srow[1][1] = 0;
        cases.push_back({"sform.nii", test::nifti_bytes(v, v.samples, [&] { o.type = test::Type::f32; return o; }()),
                         "sform (srow_x, srow_y, srow_z): columns 1 and 2 are parallel"});
        test::NiftiOptions q;
        q.type = test::Type::f32;
        q.qform_code = 1;
        q.pixdim[1] = 0;
        cases.push_back({"qform.nii", test::nifti_bytes(v, v.samples, q), "qform (quatern_b/c/d, pixdim): column 2 (axis y) is zero"});
        q.qform_code = 0;
        cases.push_back({"pixdim.nii", test::nifti_bytes(v, v.samples, q), "pixdim: pixdim 2 (axis y) is zero"});
    }
    for (const Case& c : cases) {
        test::write_bytes(dir / c.file, c.bytes);
        for (bool header_only : {false, true})
            try {
                if (header_only) io::read_volume_planes(dir / c.file, nullptr, {});
                else io::read_volume(dir / c.file);
                ADD_FAILURE() << c.file << " accepted";
            } catch (const Error& e) {
                const std::string what = e.what();
                EXPECT_NE(what.find(c.file + ": " + c.want + " (singular frame)"), std::string::npos) << what;
            }
    }
}

// Rotated, permuted and sheared frames are kept whole: the volume's
// index_to_world is the file's matrix (NRRD in RAS here), and the note says
// what kind of frame it is.
TEST(Readers, RotatedPermutedAndShearedFramesAreKeptWhole) {
    const auto dir = test::scratch_dir("oblique");
    const Volume v = test::test_field();
    struct Case {
        std::string dirs, note;
    };
    for (const Case& c : {Case{"(0,2,0) (-1,0,0) (0,0,3)", "ALS, axis-aligned, axes permuted"},
                          Case{"(0.6,0.8,0) (-0.8,0.6,0) (0,0,1)", "oblique"},
                          Case{"(1,0,0) (0.5,1,0) (0,0,1)", "RAS, sheared"},
                          Case{"(-2,0,0) (0,1,0) (0,0,3)", "LAS, axis-aligned"}}) {
        test::write_bytes(dir / "f.nrrd", nrrd_with_directions(v, c.dirs));
        const io::VolumeFile f = io::read_volume_file(dir / "f.nrrd");
        EXPECT_NE(f.world.note.find(c.note), std::string::npos) << c.dirs << ": " << f.world.note;
        EXPECT_NE(f.frame.find(c.note), std::string::npos) << c.dirs << ": " << f.frame;
        const std::vector<double> steps = numbers_in(c.dirs);
        const glm::dmat4 m = index_to_world(f.volume.unchecked_view());
        for (int axis = 0; axis < 3; ++axis)
            for (int row = 0; row < 3; ++row) {
                EXPECT_EQ(f.world.matrix[row][axis], steps[3 * axis + row]) << c.dirs;
                EXPECT_EQ(m[axis][row], steps[3 * axis + row]) << c.dirs;
            }
        EXPECT_EQ(f.world.matrix[3], (std::array<double, 4>{0, 0, 0, 1})) << c.dirs;
    }
}

TEST(Nrrd, SpacingsAloneGiveOriginZero) {
    const auto dir = test::scratch_dir("nrrd-spacings");
    Volume want = placed_field();
    test::write_nrrd(dir / "s.nrrd", want, {test::Type::i16, false, false, false, false});
    want.origin = glm::vec3(0.0f);
    expect_same_volume(io::read_volume(dir / "s.nrrd"), want, "spacings");
}

// ITK's world is LPS: the reader turns it into RAS, the samples as stored.
TEST(MetaImage, TransformMatrixIsInLpsAndComesOutInRasWithTheSamplesAsStored) {
    const auto dir = test::scratch_dir("meta-flip");
    const Volume v = test::test_field();
    const std::string head = "ObjectType = Image\nNDims = 3\nTransformMatrix = 1 0 0 0 -1 0 0 0 1\nOffset = 1 2 3\n"
                             "ElementSpacing = 1 2 1\nDimSize = 9 7 6\nElementType = MET_FLOAT\nElementDataFile = LOCAL\n";
    test::write_bytes(dir / "f.mha", head + test::encode(v.samples, test::Type::f32, false));
    const Volume got = io::read_volume(dir / "f.mha");
    // LPS (1 + i, 2 - 2j, 3 + k) is RAS (-1 - i, -2 + 2j, 3 + k).
    EXPECT_EQ(world_of(got, 3, 6, 2), glm::dvec3(-1 - 3, -2 + 2 * 6, 3 + 2));
    EXPECT_EQ(got.at(3, 6, 2), v.at(3, 6, 2));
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
