// The fast CPU device ("cpu"): the reference's mesh, byte for byte, on all
// cores and with work that follows the surface (SPEC §1-§3).
//
// The passes, named as in the reference and the shaders:
//   PASS 0 (bits):      one read of the samples: an inside bit per sample, x
//                       fastest, 64 to a word; for CCL also the inside bits of
//                       the cell and face centres (exact, computed only where
//                       the corners do not decide them).
//   PASS 1 (classify):  per x-row (j, k): only each row's counts are kept,
//                       counted 64 points at a time in word operations (a
//                       slot is cut where its ends lie on opposite sides; a
//                       tetrahedron has one triangle where an odd number of
//                       its corners are inside, two where two are; a cube's
//                       case is read per mixed cell). Rows whose
//                       neighbourhood is uniform are skipped whole.
//   scan:               one prefix sum over rows gives each row its first
//                       vertex and first triangle.
//   PASS 2 (generate):  every row writes its vertices (PASS 1 of the
//                       reference) and triangles (PASS 2) at its offsets, in
//                       parallel, so the order is the reference's whatever
//                       order the rows go in: slabs of rows in y through
//                       every z, whose vertex ends' values and gradients each
//                       worker computes once and keeps in small row rings.
//                       A row's points are classified here, from the bits,
//                       for the few rows a worker holds at once (kept from
//                       PASS 1, they were 16 bytes a point: a third of the
//                       mesh's size on the ch2 head), and their counts
//                       checked against PASS 1's.
#pragma once

#include <vkiso/vkiso.hpp>

#include <glm/ext/vector_int3.hpp>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

namespace vkiso::cpu {

// Extracts the iso-surface `value >= iso` of `volume` with `method`, equal
// byte for byte to reference::extract. `threads` = 0 uses every hardware
// thread; the result does not depend on it. Validates the volume first
// (throws vkiso::Error on a bad one or a non-finite iso).
Mesh extract(const VolumeView& volume, float iso, Method method, unsigned threads = 0);

// Wall time of each pass, in seconds (for benchmarks).
struct PassSeconds {
    double bits = 0;      // PASS 0, with the volume's checks
    double classify = 0;  // PASS 1 and the scan
    double generate = 0;  // PASS 2, with the mesh's allocation
};
// With `planes`, also where each z-plane's share of the mesh starts (nz + 1
// entries); with `mesh_limit`, MeshOverLimit (with every plane's counts)
// where the mesh counted would pass it, before it is made.
Mesh extract(const VolumeView& volume, float iso, Method method, unsigned threads, PassSeconds* seconds,
             std::vector<PlaneOffset>* planes = nullptr, std::uint64_t mesh_limit = 0);

// The fast CPU path as a context for cold extractions, one at a time: its
// threads and its working arrays (bits, row counts, row rings) stay from one
// extraction to the next, so a device that extracts again spawns no thread
// and faults in no fresh page but the mesh's. Working arrays of more than
// `keep_bytes` (default kKeptBytes) are let go after their extraction: a
// long-lived device should not hold a large grid's bits between extractions. Extractions on one
// object take turns (a mutex). Each result equals
// extract(volume, iso, method, threads, ...) byte for byte.
class Extractor {
public:
    static constexpr std::size_t kKeptBytes = std::size_t(256) << 20;

    explicit Extractor(unsigned threads = 0, std::size_t keep_bytes = kKeptBytes);
    ~Extractor();
    Extractor(Extractor&&) noexcept;
    Extractor& operator=(Extractor&&) noexcept;

    Mesh extract(const VolumeView& volume, float iso, Method method, PassSeconds* seconds = nullptr,
                 std::vector<PlaneOffset>* planes = nullptr, std::uint64_t mesh_limit = 0);
    // The bytes of working arrays held now (0 before the first extraction).
    std::size_t kept_bytes() const;

private:
    struct State;
    std::unique_ptr<State> state_;
};

// A box of a larger grid, for extract_block: where it lies, and what its
// extraction records besides the mesh.
struct Block {
    glm::ivec3 first{0};  // the grid index of the view's sample (0, 0, 0): positions and mt5's parity are the grid's
    // Written: each vertex's and each triangle's owner point (SPEC §3), as
    // the view's index i + nx (j + ny k).
    std::vector<std::uint32_t> vertex_points, triangle_points;
    float lo = 0, hi = 0;  // written: the samples' least and greatest value
};
// extract() of a box of a larger grid: the mesh the box alone gives (its
// own faces taken as the grid's border), placed in the grid, with owners.
// VolumeView::first_plane is not read. At most 2^32 samples.
Mesh extract_block(const VolumeView& volume, float iso, Method method, unsigned threads, Block& block);

// A volume kept ready for many iso-values and methods (issue 9's resident
// volume, the CPU's side of gpu::ResidentVolume). Made once, it validates
// the samples in the one read that makes an iso-independent min/max structure:
// the range of the raw samples behind each word of PASS 0's bits (64 points
// of an x-row, and the next one) and of each row, 8 bytes per 64 samples.
// An extraction at a new iso then skips PASS 0's full read: a row whose
// range lies on one side of the iso is decided from it alone (its bits not
// even written), a word likewise, and only the words that straddle the iso
// read their samples; CCL's centres, rounded means, are decided by their
// corners' range only beyond the GPU's margin (select_margin). So that the
// work follows the surface, not the grid, the rows are grouped in tiles of
// 8 x 8 rows, each with the range of its rows and their neighbours: only
// the tiles whose range straddles the iso ("live") are classified, scanned
// and generated, and only the bits of the tiles beside them are written.
// PASS 1 keeps its entries for PASS 2 (no second classification), and
// PASS 2's lines, which no iso changes, stay valid from one extraction to
// the next. It reuses its working arrays and its threads, so it pays no
// fresh pages after the first and no thread spawn. Each
// result equals extract() and reference::extract at that iso, byte for
// byte. The view's samples must outlive the object and stay unchanged;
// extractions on one object take turns (a mutex).
class ResidentVolume {
public:
    explicit ResidentVolume(const VolumeView& volume, unsigned threads = 0);  // throws as VolumeView::validate
    ~ResidentVolume();
    ResidentVolume(ResidentVolume&&) noexcept;
    ResidentVolume& operator=(ResidentVolume&&) noexcept;

    const VolumeView& view() const;
    Mesh extract(float iso, Method method, unsigned threads = 0, PassSeconds* seconds = nullptr) const;

private:
    struct State;
    std::unique_ptr<State> state_;
};

}  // namespace vkiso::cpu
