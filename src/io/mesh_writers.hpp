// Mesh writers (SPEC §6, §7). Every writer writes atomically (atomic_file.hpp).
#pragma once

#include <vkiso/vkiso.hpp>

#include <filesystem>

namespace vkiso::io {

// Binary little-endian PLY: float x, y, z, nx, ny, nz per vertex and
// `list uchar uint vertex_indices` per face. The header names no device, so
// the same mesh from two devices is the same file.
void write_ply(const Mesh& mesh, const std::filesystem::path& path);

// Picks the writer from the extension (.ply); throws vkiso::Error for an
// extension it does not know.
void write_mesh(const Mesh& mesh, const std::filesystem::path& path);

}  // namespace vkiso::io
