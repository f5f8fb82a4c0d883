// The options that describe a headerless raw FILE, shared by every command
// that reads volumes, and --series, which picks a DICOM series (issue 28).
#pragma once

#include <io/volume/volume_readers.hpp>

#include <CLI/CLI.hpp>

#include <string>

namespace vkiso::cli {

struct RawArgs {
    std::string dims, type, spacing;
    bool big_endian = false;
    std::string series;  // a DICOM SeriesInstanceUID; not a raw option

    bool given() const { return !dims.empty() || !type.empty() || !spacing.empty(); }
    io::RawOptions parse() const { return io::parse_raw_options(dims, type, spacing, big_endian); }
};

inline void add_raw_options(CLI::App* cmd, RawArgs& raw) {
    cmd->add_option("--raw-dims", raw.dims, "Raw FILE: X,Y,Z samples");
    cmd->add_option("--raw-type", raw.type, "Raw FILE: u8, i8, u16, i16, u32, i32, f32 or f64");
    cmd->add_option("--spacing", raw.spacing, "Raw FILE or TIFF stack: SX,SY,SZ sample spacing (raw default 1,1,1; TIFF: the file's)");
    cmd->add_flag("--raw-big-endian", raw.big_endian, "Raw FILE: samples are big-endian");
    cmd->add_option("--series", raw.series, "DICOM FILE (a folder or a file of it): the SeriesInstanceUID to read");
}

}  // namespace vkiso::cli
