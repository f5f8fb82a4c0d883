// The one seam every device implements (ARCHITECTURE.md): the reference, the
// fast CPU path and a Vulkan device each prepare, extract a volume, keep one
// resident and extract from it, and report their passes by name. vkiso::Device
// (src/extract.cpp), vkiso bench and the Python module all go through it, so
// a new device or a new pass is written here once.
#pragma once

#include <core/device.hpp>
#include <vkiso/gpu.hpp>
#include <vkiso/vkiso.hpp>

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace vkiso::backend {

// What an extraction did besides its mesh, for ExtractInfo: its passes'
// seconds in the order they ran and what they counted, by name, on every
// device as a Vulkan device reports them.
using Report = gpu::PassReport;

// A volume kept by a backend for extractions at many iso-values and methods.
class Resident {
public:
    virtual ~Resident() = default;
    // The volume's shape, frame and type; `data` is null where the samples
    // live in device memory.
    const VolumeView& view() const { return view_; }
    // Vulkan device memory it holds (0 on the CPU devices).
    virtual std::uint64_t device_bytes() const { return 0; }

protected:
    VolumeView view_;
};

class Backend {
public:
    virtual ~Backend() = default;
    // How ExtractInfo::device names it: "reference", "cpu" or the Vulkan
    // device's label.
    const std::string& label() const { return label_; }

    // Builds what extracting `type` samples with `method` needs (a Vulkan
    // device's pipelines); nothing on the CPU devices.
    virtual void prepare(Method, SampleType) {}
    // prepare, and whatever else makes the device ready for an extraction
    // that is timed apart from its set-up (a GPU device: the heap freed back to
    // the system before its first extraction).
    virtual void make_ready(Method method, SampleType type) { prepare(method, type); }

    // The mesh of `volume` (validated) at `iso` with `method`; with
    // `planes`, each z-plane's share (nz + 1 entries); with `report`, its
    // passes; with `mesh_limit`, MeshOverLimit where the mesh would pass it
    // (ExtractOptions::mesh_limit).
    virtual Mesh extract(const VolumeView& volume, float iso, Method method, Report* report,
                         std::vector<PlaneOffset>* planes, std::uint64_t mesh_limit = 0) = 0;
    // `volume` (validated) kept for many extractions. With `borrow`, the
    // caller promises its samples outlive the result unchanged, and the CPU
    // devices read them in place; otherwise they keep a copy, so the caller
    // may free or change them, as after a GPU upload.
    virtual std::unique_ptr<Resident> upload(const VolumeView& volume, bool borrow) = 0;
    // The same mesh as extract(the uploaded volume, ...); `volume` must come
    // from this backend's upload.
    virtual Mesh extract(const Resident& volume, float iso, Method method, Report* report,
                         std::vector<PlaneOffset>* planes) = 0;

    // One mesh per label of `labels` (each a value of `values`, the volume's
    // distinct values ascending) of `volume` (validated): discrete Marching
    // Cubes (reference/labels.cpp), on the grid, facing into each label;
    // with `report`, the passes of all of them together.
    virtual std::vector<Mesh> extract_labels(const VolumeView& volume, std::span<const float> values,
                                             std::span<const float> labels, bool shared_faces, Report* report) = 0;

    // Whether extract_smoothed runs: a Vulkan device with shaderFloat64.
    virtual bool smooths() const { return false; }
    // The mesh of `volume` (validated) smoothed by Taubin's on the device,
    // never leaving it before the read-back (gpu::Extractor::extract_smoothed):
    // the bytes of smooth_taubin on extract()'s mesh. Throws vkiso::Error
    // where smooths() is false, or where record() cannot take the volume in
    // one slab.
    virtual Mesh extract_smoothed(const VolumeView&, float, Method, const TaubinOptions&, const GridFaces*) {
        throw Error("smoothing on the device: '" + label_ + "' is not a Vulkan device with shaderFloat64");
    }
    // The same with windowed-sinc smoothing (smooth_windowed_sinc's bytes).
    virtual Mesh extract_smoothed(const VolumeView&, float, Method, const SincOptions&, const GridFaces*) {
        throw Error("smoothing on the device: '" + label_ + "' is not a Vulkan device with shaderFloat64");
    }

    // What the caller may want to show and the extraction did not need (a
    // pipeline cache file that was skipped).
    virtual std::vector<std::string> notes() const { return {}; }

protected:
    std::string label_;
};

struct Options {
    bool validation = false;  // Vulkan devices: gpu::ContextOptions::validation
    // "auto" runs on the CPU where no Vulkan device works (and says why in
    // `fallback`); without, that is an error.
    bool allow_fallback = true;
    unsigned threads = 0;  // the CPU device's worker threads (0: all)
};

// The backend `device` names. Throws vkiso::Error for a Vulkan device that
// cannot be made. For "auto" on the CPU, *fallback says why.
std::unique_ptr<Backend> make_backend(const DeviceSpec& device, const Options& options, std::string* fallback = nullptr);

}  // namespace vkiso::backend
