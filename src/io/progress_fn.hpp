// How the readers and writers of both sides (volume/, mesh/) report progress.
#pragma once

#include <functional>

namespace vkiso::io {

// Reports the fraction of some work done, in [0, 1]; may be empty.
using ProgressFn = std::function<void(double)>;

}  // namespace vkiso::io
