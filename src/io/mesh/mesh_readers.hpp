// Mesh readers: what `vkiso measure` and `vkiso compare` read back.
#pragma once

#include <vkiso/vkiso.hpp>

#include <filesystem>
#include <string>
#include <string_view>

namespace vkiso::io {

// Reads a PLY file: binary little- or big-endian or ASCII, with a vertex
// element holding float or double x, y, z (nx, ny, nz when present; other
// properties are skipped) and a face element whose vertex_indices (or
// vertex_index) list is triangulated as a fan. Exactly the files write_ply
// writes read back to the same mesh. Throws vkiso::Error naming the file and
// what is wrong for anything else, a truncated file or an index out of range.
// Counts in the header are checked against what the file's bytes can hold
// before anything is allocated ("truncated: the header claims N ...").
Mesh read_ply(const std::filesystem::path& path);

// read_ply on bytes already in memory (the fuzzer's entry); `name` is what
// errors call the input.
Mesh parse_ply(std::string_view bytes, const std::string& name);

// Picks the reader from the extension (.ply, any case; mesh_formats.cpp's
// table); throws vkiso::Error for one it does not read.
Mesh read_mesh(const std::filesystem::path& path);

// The extensions read_mesh reads, as its errors and the help list them: ".ply".
std::string mesh_reader_extensions();

}  // namespace vkiso::io
