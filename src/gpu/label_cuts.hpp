// The label table the label shaders read (shaders/labels.glsl): every cut
// src/tables/label_cells.hpp gives a label's cell, as words, made from the
// same code the reference and the CPU path run, so the three decide every
// cell alike. It is not generated into the build tree with the case tables
// because label_cells reads those (tables.hpp); the engine lays it out once,
// after the case tables and mc33's cuts in the same texel buffer
// (vkiso/mc33_cuts.glsl: kLabelCutsFirst).
//
// Layout, in words from the first:
//   [0, 256)    by case (bit c: corner c holds the label): its first entry,
//               and from bit 24 its ambiguous faces (label_cells::ambiguous_faces);
//   [256, 280)  label_cells::kFaceCorners, four corners a face;
//   [280, ...)  the entries, kLabelEntryWords each: the triangle count, then
//               the cube edges' references (pack_ref's, as the MC table's),
//               four to a word, three a triangle.
// A case's entries are label_cells::cut_of(case, joins) for joins from 0:
// 2 where no face is ambiguous, else 2^(ambiguous faces).
#pragma once

#include <config.h>

#include <cstdint>
#include <vector>

namespace vkiso::gpu {

inline constexpr int kLabelCases = 256;
inline constexpr int kLabelFaceCorners = VKISO_LABEL_FACE_CORNERS;
inline constexpr int kLabelEntriesFirst = VKISO_LABEL_ENTRIES;
inline constexpr int kLabelEntryWords = VKISO_LABEL_ENTRY_WORDS;
// The most triangles a label's cell has: a loop of n cut edges gives n - 2,
// and a cell has 12 edges (label_cuts() checks every entry).
inline constexpr int kLabelMostTriangles = 10;

std::vector<std::int32_t> label_cuts();

}  // namespace vkiso::gpu
