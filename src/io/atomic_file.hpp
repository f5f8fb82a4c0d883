// Output files are complete or absent: written beside the target under a
// temporary name, flushed, then renamed over it.
#pragma once

#include <filesystem>
#include <functional>
#include <ostream>

namespace vkiso::io {

// Calls write(stream) on a temporary file next to `path`, then renames it to
// `path`. On any failure (including an exception from `write`) the temporary
// file is removed and vkiso::Error names `path` and the reason.
void write_atomically(const std::filesystem::path& path, const std::function<void(std::ostream&)>& write);

}  // namespace vkiso::io
