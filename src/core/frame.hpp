// The frame check VolumeView::validate_shape makes (frame.cpp).
#pragma once

#include <vkiso/vkiso.hpp>

#include <string>

namespace vkiso {

// Throws vkiso::Error naming `who` unless the view's frame is the identity,
// or finite, affine, invertible and keeps the grid's corners within
// kMaxCoordinate.
void check_frame(const VolumeView& view, const std::string& who);

}  // namespace vkiso
