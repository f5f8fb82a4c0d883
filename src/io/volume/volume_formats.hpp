// The readers behind read_volume_file, one file each, on bytes already in
// memory so that the fuzzers (tests/fuzz/) drive exactly the code users run.
// `name` is what errors call the input; `dir` is where detached data files
// (.nhdr, .mhd) are looked up. None of them validates the volume.
#pragma once

#include "volume_readers.hpp"

#include <string_view>

namespace vkiso::io {

// NIfTI-1 or NIfTI-2, single file (.nii), either byte order, gzipped or not.
VolumeFile parse_nifti(std::string_view bytes, const std::string& name, const ProgressFn& progress = {});

// NRRD with attached (.nrrd) or detached (.nhdr) data, raw or gzip encoding.
VolumeFile parse_nrrd(std::string_view bytes, const std::string& name, const std::filesystem::path& dir,
                      const ProgressFn& progress = {});

// MetaImage with local (.mha) or separate (.mhd) data, raw or zlib-compressed.
VolumeFile parse_metaimage(std::string_view bytes, const std::string& name, const std::filesystem::path& dir,
                           const ProgressFn& progress = {});

// Headerless samples as `raw` describes them.
VolumeFile parse_raw(std::string_view bytes, const std::string& name, const RawOptions& raw,
                     const ProgressFn& progress = {});

// Shared by the readers: the samples of a dims-sized grid stored at `data`
// (exactly extent bytes, checked by the caller) as a Volume, of their own
// type where kept_type keeps them (copied, byte-swapped in place if need
// be), else converted to f32.
Volume samples_to_volume(std::string_view data, const std::array<std::size_t, 3>& dims, StoredType type,
                         bool big_endian, Scale scale, const ProgressFn& progress);

}  // namespace vkiso::io
