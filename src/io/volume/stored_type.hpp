// The sample types a volume file may store (StoredType), apart from the five
// a Volume holds in memory (vkiso::SampleType): which stored samples are kept
// as they are, and the conversion to float of the others (SPEC §1).
#pragma once

#include <io/progress_fn.hpp>
#include <vkiso/vkiso.hpp>

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>

namespace vkiso::io {

enum class StoredType { u8, i8, u16, i16, u32, i32, f32, f64 };

// "u8", "i8", ... "f64": the names the command line and `vkiso info` use.
std::string_view stored_type_name(StoredType type);
// The inverse of stored_type_name; nullopt for any other name.
std::optional<StoredType> parse_stored_type(std::string_view name);
std::size_t stored_size(StoredType type);

// value = slope * stored + inter, in double, then rounded to float once
// (NIfTI's scl_slope/scl_inter; identity elsewhere).
struct Scale {
    double slope = 1.0, inter = 0.0;
};

// The in-memory type of samples stored as `type` and read with `scale`: the
// same type where it is one of vkiso::SampleType's five and the scale is the
// identity (the samples are kept, byte-swapped if need be); else nullopt:
// they are converted to f32 (convert_samples).
std::optional<SampleType> kept_type(StoredType type, Scale scale);


// Converts `count` samples stored at `bytes` (count * stored_size(type) bytes,
// any alignment) in the given byte order to float at `out`. A double beyond
// float's range becomes infinite, which Volume::validate then refuses.
// Reverses the bytes of each of `count` samples of `size` bytes at `data`.
void swap_bytes(void* data, std::size_t count, std::size_t size);

void convert_samples(const unsigned char* bytes, std::size_t count, StoredType type, bool big_endian, Scale scale,
                     float* out, const ProgressFn& progress = {});

// The size checks every reader makes before it trusts a header's dimensions.
// The number of samples nx*ny*nz and their size in bytes, checked: throws
// vkiso::Error naming `name` when an axis is under 2 or over kMaxAxisSamples,
// the product overflows, or the stored bytes and the float volume together
// would not fit in memory (core/sizes.hpp: physical memory or RLIMIT_AS);
// `scale` says whether they are kept or converted to float (kept_type).
// Memory is asked for `held_planes` of the z planes only (a reader of
// some planes, read_volume_planes), all of them by default.
struct Extent {
    std::size_t count = 0;  // samples
    std::size_t bytes = 0;  // stored bytes, count * sample_size
};
Extent checked_extent(const std::array<std::size_t, 3>& dims, StoredType type, const std::string& name,
                      Scale scale = {}, std::size_t held_planes = SIZE_MAX);

// Throws vkiso::Error naming `name` unless `available` equals `needed`
// (a header that disagrees with the data is refused both ways).
void require_data_size(std::size_t available, std::size_t needed, const std::string& name);

}  // namespace vkiso::io
