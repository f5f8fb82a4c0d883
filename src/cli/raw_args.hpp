// The options that describe a headerless raw FILE, shared by every command
// that reads volumes, --series, which picks a DICOM series, and --volume,
// which picks a volume of a time series (issue 28).
#pragma once

#include <io/volume/volume_readers.hpp>

#include <CLI/CLI.hpp>

#include <string>
#include <string_view>

namespace vkiso::cli {

struct RawArgs {
    std::string dims, type, spacing;
    bool big_endian = false;
    std::string series;  // a DICOM SeriesInstanceUID; not a raw option
    std::string volume;  // --volume: a time series' volume, 0-based, or "all" (extract); empty: not given

    bool all_volumes() const { return volume == "all"; }
    // --volume T as a frame (empty when not given). Throws vkiso::Error for
    // what is not a whole number, and for "all" (which the caller handles).
    io::FrameChoice frame() const {
        if (volume.empty()) return std::nullopt;
        if (volume.size() > 18 || volume.find_first_not_of("0123456789") != std::string::npos)
            throw Error("--volume '" + volume + "': not a volume index (0, 1, ...)" +
                        std::string(all_volumes() ? " here: only extract writes every volume" : " or all"));
        return std::stoull(volume);
    }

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

// --volume for a command that reads one volume (`all`: one that can go
// through every volume of a time series, as extract).
inline void add_volume_option(CLI::App* cmd, RawArgs& raw, bool all) {
    cmd->add_option("--volume", raw.volume,
                    std::string("A time series (4-D NIfTI, NRRD with a non-spatial axis): the volume T to read, 0-based") +
                        (all ? "; all: every volume, one mesh each (-o must hold {t})" : ""));
}

}  // namespace vkiso::cli
