// Volume readers (SPEC §6): NIfTI-1/2, NRRD, MetaImage and headerless raw in,
// a validated Volume out, samples as stored, with the file's index-to-world
// matrix (RAS; world_frame.hpp). Samples keep their stored type where it is one
// of the five SampleTypes and no scaling applies (kept_type); else f32. Every failure throws vkiso::Error with one line
// that names the file and what is wrong.
#pragma once

#include "stored_type.hpp"
#include "world_frame.hpp"

#include <vkiso/vkiso.hpp>

#include <array>
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace vkiso::io {

// What a headerless raw file holds. `type` is u8, i8, u16, i16, u32, i32, f32
// or f64; samples are x fastest, with no header and no padding.
struct RawOptions {
    std::array<std::size_t, 3> dims{};
    std::string type;
    glm::vec3 spacing{1.0f};
    bool big_endian = false;
    // --spacing was given. With no type (no --raw-dims, --raw-type) it is not
    // a raw file: the spacing overrides a TIFF stack's, which TIFF files
    // often lack; any other format refuses it (its header has its own).
    bool spacing_given = false;
};

// `raw`, where the command line gave any of it (a raw file, or --spacing
// alone); else null: what read_volume_file and read_volume_planes take.
inline const RawOptions* given(const RawOptions& raw) { return raw.type.empty() && !raw.spacing_given ? nullptr : &raw; }

// The command line's --raw-dims X,Y,Z, --raw-type T and --spacing SX,SY,SZ.
// All empty: not raw (the result's type is empty). --spacing alone: not raw
// either, but spacing_given (a TIFF stack's spacing). Throws vkiso::Error
// when only one of --raw-dims and --raw-type is given or one does not parse.
RawOptions parse_raw_options(std::string_view dims, std::string_view type, std::string_view spacing,
                             bool big_endian = false);

// Planes [begin, end) along z of the grid a reader returns: the file's
// planes, as stored.
struct PlaneSpan {
    std::size_t begin = 0, end = 0;
};

// Which volume of a time series to read (issue 28): frame t of T, 0-based.
// Empty: the file must hold one volume; a time series is then refused,
// naming T (only its header is read: read_volume_planes with no planes).
// Frame 0 of a 3-D file is the file. A frame beyond the file's is refused.
using FrameChoice = std::optional<std::size_t>;

// The volume of a file of `frames` volumes that `frame` picks: `frame`, or 0
// for a single volume with none asked for, and for a header-only read
// (`planes` empty) of a time series. Throws vkiso::Error naming `name`, T
// and how to choose (--volume T or all) otherwise.
std::size_t pick_frame(std::size_t frames, FrameChoice frame, const PlaneSpan* planes, const std::string& name);

// A volume and what its file said about it, for `vkiso info`.
struct VolumeFile {
    Volume volume;
    std::array<std::size_t, 3> grid{};  // the file's samples per axis: volume's, unless some planes were read
    bool compressed = false;            // the samples are a gzip or zlib stream (not readable by offset)
    std::string format;  // "NIfTI-1", "NIfTI-2", "NRRD", "MetaImage", "TIFF", "raw"
    StoredType stored = StoredType::f32;  // the samples' type in the file; volume.type: in memory (kept_type)
    std::string frame;  // where the world coordinates came from, e.g. "sform (code 4), axis-aligned"
    WorldFrame world;   // the file's index-to-world matrix (RAS), which the volume holds (set_index_to_world)
    std::size_t frames = 1;  // volumes in the file: a time series (4-D NIfTI, NRRD with a non-spatial axis) has more
    // Of a header-only read: where the chosen volume's samples lie and how
    // they are stored, for a reader that reads them itself (PlaneStream):
    // `inflated` in a gzipped NIfTI file's inflated stream, `by_offset` in a
    // raw or uncompressed NIfTI file (other formats: neither).
    struct StoredSamples {
        std::size_t offset = 0;      // the volume's first byte
        std::size_t data_begin = 0;  // the data's first byte (vox_offset)
        std::size_t data_bytes = 0;  // every volume's bytes, as the header describes them
        bool last = true;            // the file's last volume: the stream must end with it
        StoredType type = StoredType::f32;
        bool big_endian = false;
        Scale scale;
    };
    std::optional<StoredSamples> inflated, by_offset;
};


// Reads `path`, picking the reader from its extension (.nii, .nii.gz, .nrrd,
// .nhdr, .mha, .mhd, .tif, .tiff), or a folder of .tif/.tiff slices as a TIFF
// stack; a DICOM folder or file (below); with `raw` given and its type set, reads it as headerless raw
// whatever its name; with only raw->spacing_given, that spacing is a TIFF
// stack's (any other format refuses it). The volume is validated (NaN or infinite samples are refused, naming
// the index). `progress`, if given, hears the fraction read.
//
// DICOM (issue 28): `path` may be a folder of a series or any file of it
// (.dcm, .ima, or a file with DICOM's magic); `series`, a SeriesInstanceUID,
// picks one of several series in the folder (refused without it, listing
// them). Other formats ignore `series`.
//
// Time series (issue 28): a 4-D NIfTI (dim[4] = T) or a 4-D NRRD (one axis
// not spatial) holds T volumes on one grid and frame; `frame` picks one
// (FrameChoice), and VolumeFile::frames says T.
VolumeFile read_volume_file(const std::filesystem::path& path, const RawOptions* raw = nullptr,
                            const ProgressFn& progress = {}, std::string_view series = {}, FrameChoice frame = {});

// The DICOM series in the folder `path` (or in the folder of the file
// `path`), for `vkiso info`: in the order of their first file's name.
struct DicomSeriesInfo {
    std::string uid, description, modality;
    std::size_t files = 0, slices = 0;  // slices: frames of all its files
    std::size_t columns = 0, rows = 0;   // of its first file
};
std::vector<DicomSeriesInfo> list_dicom_series(const std::filesystem::path& path);
// Whether read_volume_file reads `path` as DICOM: a folder holding a file
// named .dcm/.ima/.dicom or with "DICM" at byte 128, or such a file (by its
// name ending; without an extension, by the magic).
bool is_dicom_path(const std::filesystem::path& path);

// The file name endings read_volume_file knows, as its errors and the command
// line's help list them: ".nii, .nii.gz, .nrrd, .nhdr, .mha, .mhd".
std::string volume_extensions();

// Planes `planes` of the volume read_volume_file(path, raw) gives, reading
// only what the file's encoding allows: uncompressed samples (raw, .nii,
// NRRD and MetaImage raw encoding, attached or detached) are mapped and only
// those planes' bytes are touched; a gzip or zlib stream is inflated whole
// (every check of the whole file is made) and the planes kept. The volume's
// spacing and origin are the whole grid's (`grid` gives its size); its
// samples are not validated, so a caller can name the grid's indices. An
// empty span reads the header alone: `grid`, `compressed`, the volume's type
// and frame, with no samples; a compressed stream is then not inflated, so
// its size is checked only when planes are read. A span beyond the grid's
// planes is refused. Of a time series, the planes of volume `frame` only
// (a header-only read needs no frame: it says `frames`).
VolumeFile read_volume_planes(const std::filesystem::path& path, const RawOptions* raw, PlaneSpan planes,
                              std::string_view series = {}, FrameChoice frame = {});

// read_volume_file(path, raw, {}, {}, frame).volume.
Volume read_volume(const std::filesystem::path& path, const RawOptions* raw = nullptr, FrameChoice frame = {});

}  // namespace vkiso::io
