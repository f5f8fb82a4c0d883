// Mesh writers (SPEC §6, §7). Every writer writes atomically (atomic_file.hpp):
// the output is complete or absent. Each throws vkiso::Error naming the path.
// Each writes in bounded blocks, so no writer holds a second copy of the mesh,
// and calls `progress` (when given) with the fraction written after each.
#pragma once

#include <io/progress_fn.hpp>

#include <vkiso/vkiso.hpp>

#include <filesystem>
#include <string>
#include <vector>

namespace vkiso::io {

// What a mesh file says of its coordinates, where its format has room for
// it: a PLY `comment`, an OBJ `#` line, the STL header, the GLB asset's
// `extras` ({"vkiso": {"space": ...}}). `space`: "RAS", "LPS" or "index"
// (docs/frames.md); empty, for a paper object's own coordinates: nothing is said.
// `quantize` (GLB only; the other writers ignore it): KHR_mesh_quantization, see write_glb.
struct MeshFileNotes {
    std::string space;
    bool quantize = false;
};

// Binary little-endian PLY: float x, y, z, nx, ny, nz per vertex and
// `list uchar uint vertex_indices` per face. The header names no device, so
// the same mesh from two devices is the same file.
void write_ply(const Mesh& mesh, const std::filesystem::path& path, const ProgressFn& progress = {},
               const MeshFileNotes& notes = {});
// Its header for a mesh of these counts, and its fixed-size records (a
// vertex: 6 floats; a face: the count 3, then 3 uint32), so that writers in
// parallel (vkiso-mpi) place every record where write_ply puts it.
std::string ply_header(std::size_t vertices, std::size_t triangles, const MeshFileNotes& notes = {});
inline constexpr std::size_t kPlyVertexBytes = 24, kPlyFaceBytes = 13;

// Wavefront OBJ: `v x y z`, `vn nx ny nz` (one per vertex, same order) and
// `f a//a b//b c//c` (1-based), floats in shortest round-trip form, so the
// numbers read back are the mesh's exactly.
void write_obj(const Mesh& mesh, const std::filesystem::path& path, const ProgressFn& progress = {},
               const MeshFileNotes& notes = {});

// Binary STL: an 80-byte header (not starting with "solid"), the triangle
// count, then per triangle its unit geometric normal (zero if degenerate),
// its three corners and a zero attribute word. STL is unindexed and has no
// vertex normals.
void write_stl(const Mesh& mesh, const std::filesystem::path& path, const ProgressFn& progress = {},
               const MeshFileNotes& notes = {});

// glTF 2.0 binary (.glb): one mesh of one triangle primitive with POSITION
// (with exact min/max), NORMAL and uint32 indices, in one node of one scene.
// glTF requires unit normals: a vertex whose normal is zero gets the
// normalized sum of its triangles' area-weighted normals, or (0, 0, 1) if that
// vanishes too. An empty mesh gives one empty scene (no nodes, no buffers).
// With notes.quantize (KHR_mesh_quantization, required by the file): positions
// as unsigned 16-bit integers over the mesh's box (q = round((p - lo) / step),
// step = (hi - lo) / 65535 per axis), placed back by the node's translation
// (lo) and scale (step), so a position is off by at most half a step per
// axis; normals as normalized signed 8-bit integers (round(127 n)); each
// vertex attribute padded to 4 bytes (8 and 4 bytes a vertex, not 12 and 12).
void write_glb(const Mesh& mesh, const std::filesystem::path& path, const ProgressFn& progress = {},
               const MeshFileNotes& notes = {});
// Several meshes in one .glb (label maps, issue 28): a node and a mesh for
// each mesh with triangles, in order, named by `name` where it is not empty
// (glTF's node and mesh "name"), all in one scene and one buffer. One mesh
// with no name is write_glb's file, byte for byte.
struct NamedMesh {
    std::string name;
    const Mesh* mesh = nullptr;
};
void write_glb(const std::vector<NamedMesh>& meshes, const std::filesystem::path& path, const ProgressFn& progress = {},
               const MeshFileNotes& notes = {});

// Picks the writer from the extension (.ply, .obj, .stl, .glb, any case;
// mesh_formats.cpp's table); throws vkiso::Error for one it does not know.
void write_mesh(const Mesh& mesh, const std::filesystem::path& path, const ProgressFn& progress = {},
               const MeshFileNotes& notes = {});

// The extensions write_mesh writes, as its errors and the help list them:
// ".ply, .obj, .stl or .glb".
std::string mesh_writer_extensions();

}  // namespace vkiso::io
