// A cube edge's reference as the shaders' tables pack it (the generator's
// pack_ref, src/tables/generator.hpp, on the generated tables::EdgeRef): the
// owner's offset + 1 in two bits per axis, then the slot. For the tables
// laid out from generated ones (label and mc33 cuts) and their C++ readers.
#pragma once

#include <vkiso/tables.hpp>

namespace vkiso::tables {

inline int pack_ref(const EdgeRef& r) { return (r.owner.x + 1) | (r.owner.y + 1) << 2 | (r.owner.z + 1) << 4 | r.slot << 6; }
inline EdgeRef unpack_ref(int ref) { return {{(ref & 3) - 1, (ref >> 2 & 3) - 1, (ref >> 4 & 3) - 1}, ref >> 6}; }

}  // namespace vkiso::tables
