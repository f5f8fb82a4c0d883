// Time series on the command line (issue 28): `extract FILE --volume all`,
// one mesh per volume of a 4-D file, called from extract.cpp.
#pragma once

#include "frame_report.hpp"
#include "raw_args.hpp"

#include <vkiso/vkiso.hpp>

#include <string>

namespace vkiso::cli {

// What `extract FILE --volume all` was given; `options` are extract's
// (method, iso, device, drop_degenerate).
struct FramesExtract {
    std::string file, out;
    std::string method;  // as given, for the figures
    RawArgs raw;
    ExtractOptions options;
    bool json = false, quiet = false;
    OutputSpace space;
    Inside inside = Inside::above;
};

// Every volume of the file in turn, on one Device made and prepared once (its
// context and pipelines reused): each is read, extracted, measured, written
// under a temporary name and dropped before the next is read, so one volume
// and one mesh are held at a time. Once all are written they are renamed
// into place (-o's {t} replaced by the volume's index, 0-based): every file
// or none. A file of more than one volume needs {t} in -o. Prints per volume
// what extract prints (or one JSON object with a "volumes" array).
void run_extract_frames(const FramesExtract& a);

}  // namespace vkiso::cli
