// The CPU reference: the plain, obviously correct extractor that defines
// vkiso's output. The GPU path reproduces it byte for byte on lavapipe.
#pragma once

#include <vkiso/vkiso.hpp>

namespace vkiso::reference {

// Extracts the iso-surface `value >= iso` of `volume` with `method`. Validates
// the volume first (throws vkiso::Error on a bad one).
Mesh extract(const Volume& volume, float iso, Method method);

}  // namespace vkiso::reference
