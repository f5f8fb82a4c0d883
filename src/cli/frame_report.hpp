// The coordinates a command's mesh is given in (--space), and what
// `extract` and `info` say of a file's world frame (docs/frames.md).
#pragma once

#include <io/volume/volume_readers.hpp>
#include <io/volume/world_frame.hpp>

#include <nlohmann/json.hpp>

#include <string>

namespace vkiso::cli {

// --space: a file's RAS world (NIfTI, FreeSurfer, nibabel), its LPS world
// (ITK, DICOM) or the grid's indices. `given` false: the default, RAS for a
// file and an object's own coordinates.
struct OutputSpace {
    std::string name;  // "ras", "lps", "index", or empty: not given

    // The mesh file's note ("RAS", "LPS", "index"); empty for an object
    // in its own coordinates.
    std::string note(bool file) const {
        if (name == "index") return "index";
        if (!file) return {};
        return name == "lps" ? "LPS" : "RAS";
    }
};

// Throws vkiso::Error for a name other than ras, lps or index, or for ras
// or lps with an object (which has no anatomical frame).
inline void check_space(const OutputSpace& space, bool file) {
    if (space.name.empty() || space.name == "index") return;
    if (space.name != "ras" && space.name != "lps")
        throw Error("--space: '" + space.name + "' is not ras, lps or index");
    if (!file) throw Error("--space " + space.name + ": an --object has no anatomical frame (use index, or leave it out)");
}

// The index-to-world matrix of `file` in `space`.
inline glm::dmat4 output_matrix(const io::WorldFrame& frame, const OutputSpace& space) {
    if (space.name == "index") return glm::dmat4(1.0);
    glm::dmat4 m = io::to_glm(frame.matrix);
    if (space.name == "lps")
        for (int c = 0; c < 4; ++c) m[c][0] = -m[c][0], m[c][1] = -m[c][1];
    return m;
}

// Puts a volume in the output space: a file's volume by its frame, an
// object's grid by its indices with --space index.
inline void place_in_space(Volume& volume, const io::WorldFrame* frame, const OutputSpace& space) {
    if (frame) volume.set_index_to_world(output_matrix(*frame, space));
    else if (space.name == "index") volume.set_index_to_world(glm::dmat4(1.0));
}

// {"source", "matrix" (the mesh's index-to-world 4x4, row-major, in
// `space`), "ras" (the file's, RAS), "space", "orientation", "note"}.
inline nlohmann::json frame_json(const io::VolumeFile& f, const OutputSpace& space) {
    const io::WorldFrame& w = f.world;
    const glm::dmat4 out = output_matrix(w, space);
    return {{"source", f.frame},
            {"space", space.note(true)},
            {"matrix", io::from_glm(out)},
            {"ras", w.matrix},
            {"orientation", w.orientation},
            {"orientation_out", space.name == "index" ? std::string("index") : io::orientation_code(io::from_glm(out))},
            {"note", w.note}};
}

}  // namespace vkiso::cli
