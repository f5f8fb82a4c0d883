// What `extract` and `info` say of a file's world frame: its matrix, what of
// it the mesh's placement holds, and the note.
#pragma once

#include <io/volume/volume_readers.hpp>

#include <nlohmann/json.hpp>

#include <cstdio>
#include <string>

namespace vkiso::cli {

// {"source", "matrix" (the file's 4x4, row-major), "exact", "applied"
// {"spacing", "origin", "flipped"}, "note"}: a vertex at memory index
// (i, j, k) lies at origin + spacing * (i, j, k); with "exact" false the
// matrix's rotation or shear was dropped.
inline nlohmann::json frame_json(const io::VolumeFile& f) {
    const io::WorldFrame& w = f.world;
    const glm::vec3 s = f.volume.spacing, o = f.volume.origin;
    return {{"source", f.frame},
            {"matrix", w.matrix},
            {"exact", w.exact},
            {"applied", {{"spacing", {s.x, s.y, s.z}}, {"origin", {o.x, o.y, o.z}}, {"flipped", w.flipped}}},
            {"note", w.note}};
}

// The one-line stderr note for a frame that was not applied exactly; none
// for an exact one.
inline void warn_if_inexact(const io::WorldFrame& frame, const std::string& input) {
    if (frame.exact) return;
    std::fprintf(stderr, "vkiso: note: %s: world frame not applied exactly (%s); see --json \"frame\"\n",
                 input.c_str(), frame.note.c_str());
}

}  // namespace vkiso::cli
