// read_volume_planes: any span of z-planes of any file is exactly those
// planes of the whole read (samples, type, spacing, origin), whatever the
// format, encoding, byte order and world-frame flips; uncompressed samples
// outside the span are never read, so they may hold anything.
#include "cli_runner.hpp"
#include "io_volume_files.hpp"

#include <io/file_bytes.hpp>
#include <io/volume/volume_readers.hpp>

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <functional>
#include <thread>

namespace vkiso {
namespace {

struct Case {
    std::string file;                              // in the scratch dir
    std::function<void(const std::filesystem::path&, const Volume&)> write;
    bool compressed = false;
    std::optional<io::RawOptions> raw;
};

using test::placed_field;

std::vector<Case> cases() {
    using test::Type;
    std::vector<Case> out;
    for (int version : {1, 2})
        for (bool big : {false, true})
            for (bool gz : {false, true})
                for (Type type : {Type::u8, Type::i16, Type::f64})
                    out.push_back({std::string("n") + char('0' + version) + (big ? "b" : "l") + test::type_name(type) +
                                       (gz ? ".nii.gz" : ".nii"),
                                   [=](const auto& p, const Volume& v) {
                                       test::write_nifti(p, v, test::nifti_placed(v, version, type, big, gz, {1, -1, -1}));
                                   },
                                   gz, std::nullopt});
    // Scaled samples: converted to float on the way in.
    for (bool gz : {false, true})
        out.push_back({std::string("scaled") + (gz ? ".nii.gz" : ".nii"),
                       [=](const auto& p, const Volume& v) {
                           test::NiftiOptions o = test::nifti_placed(v, 1, test::Type::i16, false, gz, {-1, 1, -1});
                           o.slope = 0.5, o.inter = -3;
                           test::write_nifti(p, v, o);
                       },
                       gz, std::nullopt});
    for (bool gz : {false, true})
        for (bool detached : {false, true})
            out.push_back({std::string("r") + (gz ? "z" : "r") + (detached ? ".nhdr" : ".nrrd"),
                           [=](const auto& p, const Volume& v) {
                               Volume flipped = v;
                               flipped.spacing.z = -v.spacing.z;  // a z step backwards: planes reversed
                               test::write_nrrd(p, flipped, {test::Type::u16, true, gz, detached, true});
                           },
                           gz, std::nullopt});
    // The data as the file's last bytes (byte skip -1) after a line skip's junk.
    out.push_back({"skip.nhdr", [](const auto& p, const Volume& v) {
                       test::write_bytes(p.parent_path() / "skip.dat",
                                         "junk line\n" + std::string(37, '#') + test::encode(v.samples, test::Type::f32, false));
                       test::write_bytes(p, "NRRD0004\ntype: float\ndimension: 3\nsizes: 9 7 6\nendian: little\n"
                                            "encoding: raw\nline skip: 1\nbyte skip: -1\ndata file: skip.dat\n");
                   }, false, std::nullopt});
    for (bool z : {false, true})
        for (bool separate : {false, true})
            out.push_back({std::string("m") + (z ? "z" : "r") + (separate ? ".mhd" : ".mha"),
                           [=](const auto& p, const Volume& v) {
                               test::write_metaimage(p, v, {test::Type::i16, false, z, separate});
                           },
                           z, std::nullopt});
    out.push_back({"flip.mha", [](const auto& p, const Volume& v) {
                       test::write_bytes(p, "ObjectType = Image\nNDims = 3\nTransformMatrix = -1 0 0 0 1 0 0 0 -1\n"
                                            "Offset = 1 2 3\nElementSpacing = 1 2 1\nDimSize = 9 7 6\n"
                                            "ElementType = MET_UCHAR\nHeaderSize = -1\nElementDataFile = LOCAL\n" +
                                                std::string(11, 'x') + test::encode(v.samples, test::Type::u8, false));
                   }, false, std::nullopt});
    out.push_back({"v.raw",
                   [](const auto& p, const Volume& v) { test::write_bytes(p, test::encode(v.samples, test::Type::u16, true)); },
                   false, io::RawOptions{{9, 7, 6}, "u16", {0.5f, 1.25f, 2.0f}, true}});
    return out;
}

TEST(ReadVolumePlanes, EverySpanOfEveryFormatIsThoseOfTheWholeRead) {
    const auto dir = test::scratch_dir("planes");
    const Volume field = placed_field();
    for (const Case& c : cases()) {
        const auto path = dir / c.file;
        c.write(path, field);
        const io::RawOptions* raw = c.raw ? &*c.raw : nullptr;
        const io::VolumeFile whole = io::read_volume_file(path, raw);
        const Volume& w = whole.volume;
        const std::vector<float> all = test::floats_of(w);
        const std::size_t plane = w.nx * w.ny;
        for (std::size_t b = 0; b <= w.nz; ++b)
            for (std::size_t e = b; e <= w.nz; ++e) {
                const std::string what = c.file + " planes " + std::to_string(b) + "-" + std::to_string(e);
                const io::VolumeFile part = io::read_volume_planes(path, raw, {b, e});
                EXPECT_EQ(part.grid, (std::array<std::size_t, 3>{w.nx, w.ny, w.nz})) << what;
                EXPECT_EQ(part.compressed, c.compressed) << what;
                EXPECT_EQ(part.frame, whole.frame) << what;
                EXPECT_EQ(part.volume.type, w.type) << what;
                EXPECT_EQ(part.volume.spacing, w.spacing) << what;
                EXPECT_EQ(part.volume.origin, w.origin) << what;
                ASSERT_EQ(part.volume.nx, w.nx) << what;
                ASSERT_EQ(part.volume.ny, w.ny) << what;
                ASSERT_EQ(part.volume.nz, e - b) << what;
                EXPECT_EQ(test::floats_of(part.volume),
                          std::vector<float>(all.begin() + std::ptrdiff_t(b * plane), all.begin() + std::ptrdiff_t(e * plane)))
                    << what;
            }
    }
}

// NaN in every plane but 2-3 of the grid (file planes 2-3 after a z flip
// too): the whole read is refused, the span is read, so its bytes alone were.
TEST(ReadVolumePlanes, UncompressedSamplesOutsideTheSpanAreNotRead) {
    const auto dir = test::scratch_dir("planes-nan");
    Volume v = placed_field();
    const Volume clean = v;
    for (std::size_t k = 0; k < v.nz; ++k)
        if (k != 2 && k != 3)
            for (std::size_t s = 0; s < v.nx * v.ny; ++s) v.samples[k * v.nx * v.ny + s] = std::nanf("");
    const std::vector<float> want(clean.samples.begin() + 2 * 63, clean.samples.begin() + 4 * 63);
    test::write_nifti(dir / "z.nii", v, test::nifti_placed(v, 1, test::Type::f32, false, false, {1, 1, -1}));
    test::write_nrrd(dir / "n.nhdr", v, {test::Type::f32, false, false, true, true});
    test::write_metaimage(dir / "m.mha", v, {test::Type::f64, true, false, false});
    for (const char* file : {"z.nii", "n.nhdr", "m.mha"}) {
        EXPECT_THROW(io::read_volume_file(dir / file), Error) << file;
        const Volume got = io::read_volume_planes(dir / file, nullptr, {2, 4}).volume;
        std::vector<float> g = test::floats_of(got);
        if (std::string(file) == "z.nii") {  // stored z-reversed (its frame steps back): its planes 2-3 are the field's 3-2
            std::vector<float> mirrored(g.begin() + 63, g.end());
            mirrored.insert(mirrored.end(), g.begin(), g.begin() + 63);
            g = mirrored;
        }
        EXPECT_EQ(g, want) << file;
    }
}

// An empty span reads the header alone and leaves a compressed stream as it
// is, so finding out a file's grid and type (vkiso extract, before it makes
// its device; each vkiso-mpi rank) does not inflate it: a stream whose
// checksum is wrong still gives the whole read's grid, type and frame, while
// reading its planes is refused.
TEST(ReadVolumePlanes, AHeaderReadLeavesACompressedStreamUninflated) {
    const auto dir = test::scratch_dir("planes-header");
    const Volume field = placed_field();
    int checked = 0;
    for (const Case& c : cases()) {
        const std::string ext = std::filesystem::path(c.file).extension().string();
        if (!c.compressed || ext == ".nhdr" || ext == ".mhd") continue;  // the stream's bytes end the file
        const auto path = dir / c.file;
        c.write(path, field);
        const io::VolumeFile whole = io::read_volume_file(path);
        std::string bytes = io::read_file(path);
        for (std::size_t i = bytes.size() - 4; i < bytes.size(); ++i) bytes[i] = char(~bytes[i]);  // the checksum
        test::write_bytes(path, bytes);
        EXPECT_THROW(io::read_volume_file(path), Error) << c.file;
        EXPECT_THROW(io::read_volume_planes(path, nullptr, {0, 1}), Error) << c.file;
        const io::VolumeFile header = io::read_volume_planes(path, nullptr, {});
        EXPECT_EQ(header.grid, whole.grid) << c.file;
        EXPECT_TRUE(header.compressed) << c.file;
        EXPECT_EQ(header.format, whole.format) << c.file;
        EXPECT_EQ(header.frame, whole.frame) << c.file;
        EXPECT_EQ(header.volume.type, whole.volume.type) << c.file;
        EXPECT_EQ(header.volume.spacing, whole.volume.spacing) << c.file;
        EXPECT_EQ(header.volume.origin, whole.volume.origin) << c.file;
        EXPECT_EQ(header.volume.nz, 0u) << c.file;
        ++checked;
    }
    EXPECT_GE(checked, 15);  // every gzipped NIfTI, the attached NRRD, the .mha
}

// The process's peak resident memory in bytes (0 where /proc does not say).
std::size_t peak_resident() {
    std::ifstream status("/proc/self/status");
    for (std::string line; std::getline(status, line);)
        if (line.rfind("VmHWM:", 0) == 0) return std::size_t(std::stoull(line.substr(6))) * 1024;
    return 0;
}

// read_volume_file maps the file and hands its pages back as the samples are
// copied out, so a file's volume is held once, not beside the whole file:
// 48 MiB of raw floats raise the peak by about 48 MiB, not 96. The file is
// written a plane at a time, so the process's peak before the read is small.
TEST(ReadVolumeFile, AFileIsHeldOnceWhileItsSamplesAreCopied) {
    const auto dir = test::scratch_dir("held-once");
    const std::array<std::size_t, 3> dims{256, 256, 192};
    {
        std::ofstream out(dir / "v.raw", std::ios::binary);
        std::vector<float> plane(dims[0] * dims[1]);
        for (std::size_t k = 0, i = 0; k < dims[2]; ++k) {
            for (float& s : plane) s = float(i++ % 1013) - 500.0f;
            out.write(reinterpret_cast<const char*>(plane.data()), std::streamsize(plane.size() * sizeof(float)));
        }
        ASSERT_TRUE(out.good());
    }
    const std::size_t bytes = dims[0] * dims[1] * dims[2] * 4;
    const io::RawOptions raw{dims, "f32", glm::vec3(1.0f), false};
    const std::size_t before = peak_resident();
    ASSERT_GT(before, 0u) << "/proc/self/status gives no VmHWM";
    const Volume v = io::read_volume_file(dir / "v.raw", &raw).volume;
    const std::size_t rise = peak_resident() - before;
    // Three quarters of the file to spare for AddressSanitizer's shadow and
    // allocator (a rise of 68 MiB there, 49 without); held twice, 96 or more.
    EXPECT_LT(rise, bytes / 4 * 7) << "the peak rose by " << rise / 1048576 << " MiB for a "
                                       << bytes / 1048576 << " MiB file";
    ASSERT_EQ(v.samples.size(), dims[0] * dims[1] * dims[2]);
    for (std::size_t i = 0; i < v.samples.size(); i += 4099) ASSERT_EQ(v.samples[i], float(i % 1013) - 500.0f) << i;
}

// Released pages read the same bytes again (from the file).
TEST(MappedFile, ReleasedPagesReadTheSameAgain) {
    const auto dir = test::scratch_dir("release");
    std::string bytes(3 << 20, '\0');
    for (std::size_t i = 0; i < bytes.size(); ++i) bytes[i] = char(i * 7 % 251);
    test::write_bytes(dir / "f.bin", bytes);
    const io::MappedFile file(dir / "f.bin");
    ASSERT_EQ(file.bytes(), bytes);
    file.release(file.bytes().substr(5, 2 << 20));
    file.release(std::string_view(bytes));  // not the file's: nothing to hand back
    EXPECT_EQ(file.bytes(), bytes);
}

// A file that shrinks or is written to while its samples are copied out was
// a SIGBUS (extract's rc 135; Python's interpreter killed with it) or, for a
// rewrite, a silent mix of old and new samples: now the one-line error. The
// change is made from the progress callback, after the first 8 MiB piece.
TEST(MappedFile, AFileThatShrinksOrIsWrittenWhileReadIsAnErrorNotASigbus) {
    const auto dir = test::scratch_dir("changed");
    const std::array<std::size_t, 3> dims = {256, 256, 64};  // 16 MiB of f32: two pieces
    const std::string bytes = test::encode(std::vector<float>(dims[0] * dims[1] * dims[2], 1.5f), test::Type::f32, false);
    const io::RawOptions raw{dims, "f32", glm::vec3(1.0f), false};
    const auto path = dir / "v.raw";
    for (const char* change : {"shrink", "write", "grow"}) {
        bool changed = false;
        const auto progress = [&](double) {
            if (changed) return;
            changed = true;
            // Past the coarse clock's tick, so the write shows in the file's mtime.
            std::this_thread::sleep_for(std::chrono::milliseconds(30));
            if (std::string(change) == "shrink") {
                std::filesystem::resize_file(path, 1 << 20);
            } else {
                std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
                f.seekp(std::string(change) == "grow" ? std::streamoff(bytes.size()) : std::streamoff(12 << 20));
                f.write("changed!", 8);
            }
        };
        for (bool planes : {false, true}) {
            changed = false;
            test::write_bytes(path, bytes);
            try {
                if (planes) {
                    // A rank's read (vkiso-mpi): the change comes between opening and reading.
                    io::MappedFile file(path);
                    progress(0);
                    std::string out(1 << 20, '\0');
                    file.read(file.bytes().substr(14 << 20, 1 << 20), out.data(), path.string());
                } else {
                    io::read_volume_file(path, &raw, progress);
                }
                ADD_FAILURE() << change << (planes ? " (mapped read)" : "") << ": read without an error";
            } catch (const Error& e) {
                const std::string what = e.what();
                EXPECT_NE(what.find(path.string() + ": the file changed while being read"), std::string::npos)
                    << change << ": " << what;
                EXPECT_EQ(what.find('\n'), std::string::npos) << what;
            }
        }
    }
}

// A compressed stream is copied out of the file before it is inflated: a
// file truncated meanwhile (once a SIGBUS in zlib) is read whole, from the copy.
TEST(MappedFile, AGzippedFileTruncatedWhileInflatedIsReadWholeFromItsCopy) {
    const auto dir = test::scratch_dir("changed-gz");
    Volume v;
    v.nx = 256, v.ny = 256, v.nz = 64;  // 4 MiB of u8 that do not compress: past the 1 MiB head
    v.samples.resize(v.nx * v.ny * v.nz);
    std::uint32_t x = 12345;
    for (float& s : v.samples) s = float(((x = x * 1103515245u + 12345u) >> 16) & 255u);
    const auto path = dir / "v.nii.gz";
    test::NiftiOptions o;
    o.type = test::Type::u8, o.gz = true;
    test::write_nifti(path, v, o);
    ASSERT_GT(std::filesystem::file_size(path), 2u << 20);
    bool truncated = false;
    const io::VolumeFile f = io::read_volume_file(path, nullptr, [&](double) {
        if (!truncated) std::filesystem::resize_file(path, 100);
        truncated = true;
    });
    EXPECT_TRUE(truncated);
    EXPECT_EQ(test::floats_of(f.volume), v.samples);
}

// A Deflate strip with a floating-point predictor, corrupt so that libtiff
// 4.5 reads it without an error but its output depends on what the buffer
// held (found by fuzz_tiff): a page reads alike after the pages before it
// (a whole stack) and alone (a span).
TEST(ReadVolumePlanes, ACorruptTiffPageLibtiffAcceptsReadsTheSameInASpan) {
    const std::filesystem::path path =
        std::filesystem::path(VKISO_TESTS_DIR) / "fuzz" / "corpus" / "tiff" / "regression-f64-predictor-corrupt-deflate.tif";
    const io::VolumeFile whole = io::read_volume_file(path, nullptr);
    const std::vector<float> all = test::floats_of(whole.volume);
    const std::size_t plane = whole.volume.nx * whole.volume.ny;
    ASSERT_EQ(whole.volume.nz, 2u);
    const io::VolumeFile second = io::read_volume_planes(path, nullptr, {1, 2});
    EXPECT_EQ(test::floats_of(second.volume), std::vector<float>(all.begin() + std::ptrdiff_t(plane), all.end()));
}

TEST(ReadVolumePlanes, ASpanBeyondTheGridIsRefusedNamingTheFile) {
    const auto dir = test::scratch_dir("planes-bad");
    test::write_nifti(dir / "v.nii", placed_field(), test::nifti_placed(placed_field(), 1, test::Type::u8, false, false));
    try {
        io::read_volume_planes(dir / "v.nii", nullptr, {3, 7});
        FAIL() << "no error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("v.nii: planes 3-7 asked for, but the grid has 6 planes"), std::string::npos)
            << e.what();
    }
}

}  // namespace
}  // namespace vkiso
