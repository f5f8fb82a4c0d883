#include "reference.hpp"

#include "walk.hpp"

#include <chrono>
#include <cmath>

namespace vkiso::reference {

namespace {

// What sets one method apart: the lattice edges it can cut, and what each
// grid point triangulates in PASS 2.
struct Rules {
    std::span<const tables::Slot> slots;
    void (*tets)(const Walk&, int, int, int, Tets&);  // null for mc
};

Rules rules_of(Method method) {
    switch (method) {
        case Method::mc: return {tables::kMcSlots, nullptr};
        case Method::mt5: return {tables::kMt5Slots, mt5_tets};
        case Method::mt6: return {tables::kMt6Slots, mt6_tets};
        case Method::ccl: return {tables::kCclSlots, ccl_tets};
    }
    throw Error("invalid method");
}

}  // namespace

Mesh extract(const VolumeView& volume, float iso, Method method) { return extract(volume, iso, method, nullptr); }

Mesh extract(const VolumeView& volume, float iso, Method method, PassSeconds* seconds, std::vector<PlaneOffset>* planes) {
    using Clock = std::chrono::steady_clock;
    volume.validate();
    validate_iso(iso);
    const Rules rules = rules_of(method);
    const Lattice lattice(volume, iso);
    Walk walk(lattice, rules.slots);
    Mesh mesh;
    Tets tets;
    const auto start = Clock::now();
    if (planes) planes->assign(std::size_t(walk.nz()) + 1, {});
    for (int k = 0; k < walk.nz(); ++k) {  // PASS 1: vertices
        if (planes) (*planes)[std::size_t(k)].vertices = mesh.positions.size();
        for (int j = 0; j < walk.ny(); ++j)
            for (int i = 0; i < walk.nx(); ++i) walk.emit_vertices(i, j, k, mesh);
    }
    const auto middle = Clock::now();
    for (int k = 0; k < walk.nz(); ++k) {  // PASS 2: triangles
        if (planes) (*planes)[std::size_t(k)].triangles = mesh.indices.size() / 3;
        for (int j = 0; j < walk.ny(); ++j)
            for (int i = 0; i < walk.nx(); ++i) {
                if (!rules.tets) {
                    mc_triangles(walk, i, j, k, mesh.indices);
                    continue;
                }
                tets.clear();
                rules.tets(walk, i, j, k, tets);
                for (const tables::Tet* tet : tets) walk.triangulate(i, j, k, *tet, mesh.indices);
            }
    }
    if (planes) planes->back() = {mesh.positions.size(), mesh.indices.size() / 3};
    if (seconds) {
        seconds->vertices = std::chrono::duration<double>(middle - start).count();
        seconds->triangles = std::chrono::duration<double>(Clock::now() - middle).count();
    }
    return mesh;
}

}  // namespace vkiso::reference
