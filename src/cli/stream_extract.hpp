// vkiso extract --memory-limit: a volume streamed a slab of planes at a time,
// each slab extracted and its share of the mesh written as it comes, so the
// memory held is bounded by the limit, not by the volume or the mesh
// (docs/streaming.md). The file is the one the in-memory path writes, byte
// for byte. Called from extract.cpp.
#pragma once

#include "frame_report.hpp"
#include "raw_args.hpp"

#include <vkiso/vkiso.hpp>

#include <cstddef>
#include <string>
#include <string_view>

namespace vkiso::cli {

struct StreamExtract {
    std::string file, object, grid, out;
    std::string method;  // as given, for the figures
    RawArgs raw;
    ExtractOptions options;  // method, iso, device
    bool json = false, quiet = false;
    OutputSpace space;
    Inside inside = Inside::above;
    std::size_t memory_limit = 0;  // bytes the whole process may hold
    bool limit_given = false;      // --memory-limit, or the default
};

// A size with an optional unit: a number of bytes, or K, M, G, T (powers
// of 1024; KB/KiB and the like too, any case), e.g. 512M, 1.5G. Throws
// vkiso::Error naming `option` for 0, a negative or non-number, an unknown
// unit or a size past 64 bits.
std::size_t parse_memory_size(std::string_view text, std::string_view option);

// The default --memory-limit: half the memory this process can hope for
// (core/sizes.hpp: physical memory, or RLIMIT_AS if smaller), leaving the
// other half to the rest of the machine.
std::size_t default_memory_limit();

// Mebibytes with one decimal, for the errors: "12.5 MiB".
std::string mebibytes(std::size_t bytes);

void run_extract_streamed(const StreamExtract& a);

}  // namespace vkiso::cli
