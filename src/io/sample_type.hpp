// The sample types a volume file may hold, and their conversion to float
// (SPEC §1: every volume is float once loaded).
#pragma once

#include <cstddef>
#include <functional>
#include <optional>
#include <string_view>

namespace vkiso::io {

enum class SampleType { u8, i8, u16, i16, u32, i32, f32, f64 };

// "u8", "i8", ... "f64": the names the command line and `vkiso info` use.
std::string_view sample_type_name(SampleType type);
// The inverse of sample_type_name; nullopt for any other name.
std::optional<SampleType> parse_sample_type(std::string_view name);
std::size_t sample_size(SampleType type);

// value = slope * stored + inter, in double, then rounded to float once
// (NIfTI's scl_slope/scl_inter; identity elsewhere).
struct Scale {
    double slope = 1.0, inter = 0.0;
};

// Reports the fraction of some work done, in [0, 1]; may be empty.
using ProgressFn = std::function<void(double)>;

// Converts `count` samples stored at `bytes` (count * sample_size(type) bytes,
// any alignment) in the given byte order to float at `out`. A double beyond
// float's range becomes infinite, which Volume::validate then refuses.
void convert_samples(const unsigned char* bytes, std::size_t count, SampleType type, bool big_endian, Scale scale,
                     float* out, const ProgressFn& progress = {});

}  // namespace vkiso::io
