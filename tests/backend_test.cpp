// The backend seam (src/backend/): a resident volume on every device gives
// the cold extraction's bytes through the public API, and the device string
// is parsed in one place, so a bad one reads the same everywhere.
#include "cli_runner.hpp"
#include "mesh_checks.hpp"

#include <core/device.hpp>
#include <core/samples.hpp>
#include <objects/objects.hpp>
#include <vkiso/gpu.hpp>
#include <vkiso/vkiso.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

namespace vkiso {
namespace {

// A sphere's distance field, as u16 (the type changes the samples' path)
// and as float, with a frame that is not the identity.
Volume sphere(SampleType type) {
    Volume f = objects::sample_object(objects::parse_object("sphere:r=7.5"), {23, 19, 17});
    f.spacing = {0.5f, 0.75f, 1.25f};
    f.origin = {-3.0f, 2.0f, 0.5f};
    if (type == SampleType::f32) return f;
    Volume v = Volume::of_type(type, f.nx, f.ny, f.nz);
    v.spacing = f.spacing, v.origin = f.origin;
    visit_sample_type(type, [&](auto tag) {
        using T = decltype(tag);
        T* s = static_cast<T*>(v.data());
        for (std::size_t i = 0; i < v.size(); ++i) s[i] = T(std::clamp(f.samples[i] + 20.0f, 0.0f, 100.0f));
    });
    return v;
}

// ExtractOptions::mesh_limit: a limit of the mesh's own bytes extracts it;
// a byte less throws MeshOverLimit with the counts of the planes it
// measured, those plane_offsets gives, on every device.
TEST(Backend, AMeshPastItsLimitThrowsWithThePlanesCountedAndAtItsLimitIsExtracted) {
    const Volume v = sphere(SampleType::f32);
    for (const char* name : {"cpu", "reference", "lavapipe"}) {
        Device device(name);
        for (Method m : kAllMethods) {
            const std::string what = std::string(name) + " " + std::string(method_name(m));
            ExtractOptions o{m, 0.0f, name};
            o.plane_offsets = true;
            ExtractInfo info;
            const Mesh whole = device.extract(v, o, &info);
            const std::uint64_t bytes = mesh_bytes(whole.vertex_count(), whole.triangle_count());
            ASSERT_GT(bytes, 0u) << what;
            o.mesh_limit = bytes;
            EXPECT_TRUE(test::same_bytes(device.extract(v, o), whole)) << what;
            o.mesh_limit = bytes - 1;
            try {
                device.extract(v, o);
                ADD_FAILURE() << what << ": a mesh of " << bytes << " bytes passed a limit of " << bytes - 1;
            } catch (const MeshOverLimit& e) {
                ASSERT_FALSE(e.planes.empty()) << what;
                ASSERT_LE(e.planes.size(), info.plane_offsets.size()) << what;
                for (std::size_t k = 0; k < e.planes.size(); ++k) EXPECT_EQ(e.planes[k], info.plane_offsets[k]) << what << " plane " << k;
                EXPECT_NE(std::string(e.what()).find("passes its limit of " + std::to_string(bytes - 1)), std::string::npos) << e.what();
            }
        }
        const ResidentVolume resident = device.upload(v);
        ExtractOptions o{Method::mc, 0.0f, name};
        o.mesh_limit = 1;
        EXPECT_THROW(device.extract(resident, o), Error) << name << ": a resident volume's extraction took a mesh limit";
    }
}

TEST(Backend, AResidentVolumeOnTheCpuDevicesGivesTheColdBytesAtEveryIso) {
    for (SampleType type : {SampleType::f32, SampleType::u16})
        for (const char* name : {"cpu", "reference"}) {
            Volume v = sphere(type);
            const float base = type == SampleType::f32 ? 0.0f : 20.0f;
            Device device(name);
            ResidentVolume resident = device.upload(v);
            EXPECT_EQ(resident.nx(), v.nx);
            EXPECT_EQ(resident.nz(), v.nz);
            EXPECT_EQ(resident.spacing(), v.spacing);
            EXPECT_EQ(resident.type(), type);
            EXPECT_EQ(resident.device_bytes(), 0u);
            // The cold meshes first: then the caller's samples change, and
            // the resident volume, a copy, does not see it.
            std::vector<Mesh> cold;
            const float isos[] = {base - 3.0f, base - 0.25f, base, base + 1.5f, base + 40.0f};
            for (Method m : kAllMethods)
                for (float iso : isos) cold.push_back(extract(v, ExtractOptions{m, iso, name}));
            std::memset(v.data(), 0, v.size() * sample_size(type));
            std::size_t n = 0;
            for (Method m : kAllMethods)
                for (float iso : isos) {
                    const std::string what = std::string(name) + " " + std::string(sample_type_name(type)) + " " +
                                             std::string(method_name(m)) + " at " + std::to_string(iso);
                    ExtractInfo info;
                    const Mesh warm = device.extract(resident, ExtractOptions{m, iso, "not read"}, &info);
                    EXPECT_TRUE(test::same_bytes(warm, cold[n++])) << what;
                    EXPECT_EQ(info.device, name) << what;
                    EXPECT_FALSE(info.passes.empty()) << what;
                }
        }
}

TEST(Backend, AResidentVolumeGivesTheColdPlaneOffsetsAndDropsAsAskedOnEveryCpuDevice) {
    const Volume v = sphere(SampleType::f32);
    for (const char* name : {"cpu", "reference"}) {
        Device device(name);
        const ResidentVolume resident = device.upload(v);
        ExtractOptions o{Method::mt5, 0.5f, name};
        o.plane_offsets = true;
        ExtractInfo cold, warm;
        EXPECT_TRUE(test::same_bytes(device.extract(resident, o, &warm), extract(v, o, &cold))) << name;
        EXPECT_EQ(warm.plane_offsets, cold.plane_offsets) << name;
        EXPECT_EQ(warm.plane_offsets.size(), v.nz + 1) << name;
        o.plane_offsets = false;
        o.drop_degenerate = true;
        EXPECT_TRUE(test::same_bytes(device.extract(resident, o), extract(v, o))) << name;
    }
}

TEST(Backend, AResidentVolumeIsRefusedByAnotherDeviceAndWhenEmpty) {
    const Volume v = sphere(SampleType::f32);
    Device a("cpu"), b("cpu");
    const ResidentVolume resident = a.upload(v);
    try {
        b.extract(resident, ExtractOptions{});
        FAIL() << "another device's resident volume was read";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("another device"), std::string::npos) << e.what();
    }
    EXPECT_THROW(a.extract(ResidentVolume(), ExtractOptions{}), Error);
    // A bad volume is refused at the upload, as on a GPU, with validate's message.
    Volume bad = v;
    bad.samples[5] = std::numeric_limits<float>::quiet_NaN();
    for (const char* name : {"cpu", "reference"}) {
        std::string want;
        try {
            bad.validate();
        } catch (const Error& e) {
            want = e.what();
        }
        try {
            Device(name).upload(bad);
            FAIL() << name << ": a NaN sample was uploaded";
        } catch (const Error& e) {
            EXPECT_EQ(std::string(e.what()), want) << name;
        }
    }
}

// The one message a bad device string gives, from wherever it is named.
std::string message_of(auto&& call) {
    try {
        call();
    } catch (const Error& e) {
        return e.what();
    }
    return "(no error)";
}

TEST(Backend, ABadDeviceStringGivesOneMessageEverywhere) {
    const std::string want = message_of([] { parse_device("quantum"); });
    EXPECT_EQ(want, "unknown device 'quantum'; expected auto, cpu, reference, lavapipe, gpu or gpu:K");
    const Volume v = sphere(SampleType::f32);
    EXPECT_EQ(message_of([&] { extract(v, ExtractOptions{Method::mc, 0.0f, "quantum"}); }), want);
    EXPECT_EQ(message_of([] { Device("quantum"); }), want);
    EXPECT_EQ(message_of([] { Device(DeviceOptions{"quantum", true}); }), want);
    EXPECT_EQ(message_of([] { gpu::Context(gpu::ContextOptions{"quantum"}); }), want);
    for (const std::string args : {"extract --object sphere --grid 8 --device quantum",
                                   "bench --grid 8 --devices cpu,quantum --methods mc --repeat 1",
                                   "bench --grid 8 --devices quantum --iso-sweep 2"}) {
        const test::CliResult r = test::run_cli(args);
        EXPECT_NE(r.exit_code, 0) << args;
        EXPECT_TRUE(test::one_line(r.err)) << args << ": " << r.err;
        EXPECT_NE(r.err.find(want), std::string::npos) << args << ": " << r.err;
    }
    // A bad K is parsed in the same place.
    const std::string bad_k = message_of([] { parse_device("gpu:x"); });
    EXPECT_EQ(bad_k, "device 'gpu:x': K in gpu:K must be a whole number");
    EXPECT_EQ(message_of([] { Device("gpu:x"); }), bad_k);
    EXPECT_EQ(message_of([] { gpu::Context(gpu::ContextOptions{"gpu:1234567"}); }),
              "device 'gpu:1234567': K in gpu:K must be a whole number");
}

TEST(Backend, TheDeviceDescriptionNamesEveryDevice) {
    using Kind = DeviceSpec::Kind;
    EXPECT_EQ(parse_device("reference").kind, Kind::reference);
    EXPECT_EQ(parse_device("cpu").kind, Kind::cpu);
    EXPECT_EQ(parse_device("lavapipe").kind, Kind::lavapipe);
    EXPECT_EQ(parse_device("auto").kind, Kind::automatic);
    const DeviceSpec gpu = parse_device("gpu"), gpu3 = parse_device("gpu:3");
    EXPECT_EQ(gpu.kind, Kind::gpu);
    EXPECT_FALSE(gpu.has_ordinal);
    EXPECT_EQ(gpu3.kind, Kind::gpu);
    EXPECT_TRUE(gpu3.has_ordinal);
    EXPECT_EQ(gpu3.ordinal, 3u);
    EXPECT_FALSE(parse_device("cpu").vulkan());
    EXPECT_FALSE(parse_device("reference").vulkan());
    EXPECT_TRUE(parse_device("auto").vulkan());
    for (const char* bad : {"", "CPU", "gpu:", "gpu:-1", "gpu3", " cpu"}) EXPECT_THROW(parse_device(bad), Error) << bad;
    // A CPU device is no Vulkan context's.
    EXPECT_THROW(gpu::Context(gpu::ContextOptions{"cpu"}), Error);
}

}  // namespace
}  // namespace vkiso
