// The readers behind read_volume_file, one file each, on bytes already in
// memory so that the fuzzers (tests/fuzz/) drive exactly the code users run.
// `name` is what errors call the input; `dir` is where detached data files
// (.nhdr, .mhd) are looked up (mapped, so only the pages used are read).
// With `planes`, the volume holds only those planes of the grid and only
// their bytes of uncompressed samples are touched (read_volume_planes).
// `mapped`: the file `bytes` are, where they are one (place_samples).
// None of them validates the volume.
#pragma once

#include "volume_readers.hpp"
#include <io/file_bytes.hpp>
#include "world_frame.hpp"

#include <cstdint>
#include <string_view>
#include <vector>

namespace vkiso::io {

// NIfTI-1 or NIfTI-2, single file (.nii), either byte order, gzipped or not;
// a time series (dim[4] > 1): volume `frame` of it (FrameChoice).
VolumeFile parse_nifti(std::string_view bytes, const std::string& name, const ProgressFn& progress = {},
                       const PlaneSpan* planes = nullptr,
                       const MappedFile* mapped = nullptr, FrameChoice frame = {});

// NRRD with attached (.nrrd) or detached (.nhdr) data, raw or gzip encoding;
// 4-D with one non-spatial axis (a time series): volume `frame` of it.
VolumeFile parse_nrrd(std::string_view bytes, const std::string& name, const std::filesystem::path& dir,
                      const ProgressFn& progress = {}, const PlaneSpan* planes = nullptr,
                       const MappedFile* mapped = nullptr, FrameChoice frame = {});

// MetaImage with local (.mha) or separate (.mhd) data, raw or zlib-compressed.
VolumeFile parse_metaimage(std::string_view bytes, const std::string& name, const std::filesystem::path& dir,
                           const ProgressFn& progress = {}, const PlaneSpan* planes = nullptr,
                       const MappedFile* mapped = nullptr);

// Headerless samples as `raw` describes them.
VolumeFile parse_raw(std::string_view bytes, const std::string& name, const RawOptions& raw,
                     const ProgressFn& progress = {}, const PlaneSpan* planes = nullptr,
                       const MappedFile* mapped = nullptr);

// TIFF (tiff.cpp): a multi-page file, every page one z-plane. `spacing`:
// the command line's --spacing, which overrides the file's (ImageJ's
// description, the resolution tags); null: the file's.
VolumeFile parse_tiff(std::string_view bytes, const std::string& name, const glm::vec3* spacing = nullptr,
                      const ProgressFn& progress = {}, const PlaneSpan* planes = nullptr,
                      const MappedFile* mapped = nullptr);

// Whether `dir` is a folder that holds .tif or .tiff files (read_tiff_folder
// reads it); false for anything else, without throwing.
bool tiff_stack_in(const std::filesystem::path& dir);

// A folder's .tif/.tiff files (not hidden ones), one 2-D page each, as the
// z-planes of a volume in natural name order ("s2" before "s10": runs of
// digits compare as numbers). Only the files of `planes` are read, and the
// first's header. Slices of another size or type than the first are refused,
// naming the file. `spacing` as for parse_tiff.
VolumeFile read_tiff_folder(const std::filesystem::path& dir, const glm::vec3* spacing = nullptr,
                            const ProgressFn& progress = {}, const PlaneSpan* planes = nullptr);

// The files read_tiff_folder reads, in the order it reads them. Throws
// vkiso::Error when the folder cannot be listed.
std::vector<std::filesystem::path> tiff_folder_slices(const std::filesystem::path& dir);

// The order read_tiff_folder reads its files in: natural name order.
bool natural_less(std::string_view a, std::string_view b);

// DICOM (dicom.cpp, issue 28), through GDCM. read_dicom_series: the series
// in the folder `path`, or the series of the file `path` in its folder (a
// multi-frame file: that file alone); `series`, if not empty, the
// SeriesInstanceUID to read among several. parse_dicom: one file's bytes, a
// multi-frame image (a single-frame file is one slice, refused), for the
// fuzzer. (is_dicom_path: volume_readers.hpp.)
VolumeFile read_dicom_series(const std::filesystem::path& path, std::string_view series,
                             const ProgressFn& progress = {}, const PlaneSpan* planes = nullptr);
VolumeFile parse_dicom(std::string_view bytes, const std::string& name, const ProgressFn& progress = {},
                       const PlaneSpan* planes = nullptr);
// What a header says of its samples, apart from where their bytes are.
struct SampleLayout {
    std::array<std::size_t, 3> dims{};
    StoredType type = StoredType::f32;
    bool big_endian = false;
    Scale scale;
    WorldFrame frame;
};

// A header's separate data file (NRRD's `data file`, MetaImage's
// ElementDataFile), relative to `dir` unless absolute, mapped. Errors name
// the header `name` first: "NAME: its data file: cannot read ...".
struct DataFile {
    MappedFile file;
    std::string name;  // its path, for the errors about its bytes
};
DataFile map_data_file(const std::string& file, const std::filesystem::path& dir, const std::string& name);

// How many z-planes a reader given `planes` holds (checked_extent's
// held_planes): all of them without.
inline std::size_t held_planes(const PlaneSpan* planes) { return planes ? planes->end - planes->begin : SIZE_MAX; }

// Whether `planes` asks for none: the header alone (read_volume_planes). A
// reader then leaves a compressed stream as it is, not inflated.
inline bool header_only(const PlaneSpan* planes) { return planes && planes->begin == planes->end; }

// The file planes [begin, end) that hold `planes` of the reader's grid
// (every plane without). Throws
// vkiso::Error naming `name` when the span lies beyond the grid.
PlaneSpan stored_planes(const SampleLayout& layout, const PlaneSpan* planes, const std::string& name);

// Shared by the readers: the samples of every plane of the grid, stored at
// `data` (exactly their bytes, checked by the caller; only stored_planes'
// bytes are touched), as the reader's Volume: of their own type where
// kept_type keeps them (copied, byte-swapped if need be), else converted to
// f32; then given the frame (place_in_world). `mapped`: the
// file `data` lies in, if it does, whose bytes are then read from the file
// (MappedFile::read), not through its pages.
Volume place_samples(std::string_view data, const SampleLayout& layout, const PlaneSpan* planes,
                     const std::string& name, const ProgressFn& progress, const MappedFile* mapped = nullptr);

// What a decompressor may read whole: `data` itself, or, where it lies in
// `file`, its bytes read from the file into `copy` (MappedFile::copy), so a
// file that shrinks meanwhile is an error, not a SIGBUS.
std::string_view readable(std::string_view data, const MappedFile* file, std::string& copy, const std::string& name);

// Inflates `compressed`, whose first `skip` bytes precede `data_bytes` bytes
// of samples, handing `sink` the bytes [first, last) of the samples in order
// (not what lies outside them). `whole`: on to the stream's end and a byte
// beyond, so that the caller can check the data's size; else it stops at
// `last` (an earlier frame of a time series). Returns the bytes inflated,
// `skip` included; the caller checks them.
std::size_t inflate_data(std::string_view compressed, const std::string& name, std::size_t skip,
                         std::size_t data_bytes, std::size_t first, std::size_t last, bool whole,
                         const InflateSink& sink, const ProgressFn& progress);

// The parts of a VolumeFile every reader fills the same way.
VolumeFile volume_file(Volume volume, const SampleLayout& layout, std::string format, std::string frame_source,
                       bool compressed, std::size_t frames = 1);

}  // namespace vkiso::io
