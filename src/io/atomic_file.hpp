// Output files are complete or absent: written beside the target under a
// temporary name (TARGET.tmp-PID), flushed, then renamed over it.
//
// The temporary file never outlives a failed or interrupted run: every error
// path removes it; SIGINT, SIGTERM and SIGHUP during a write unlink it and then
// take their previous action (the process still dies of the signal); SIGXFSZ
// (`ulimit -f`) is ignored while writing, so the write fails with EFBIG and
// the error path removes it. Only SIGKILL or a crash can leave one behind.
//
// An output path that is a symbolic link is written through: the link stays,
// and the file it finally points to is replaced (the temporary sits next to
// that file, so the rename stays on one file system).
//
// For tests only: VKISO_TEST_PAUSE_WRITE_MS=N pauses N ms once, after the
// first bytes are written, so a test can signal the process mid-write.
#pragma once

#include <filesystem>
#include <functional>
#include <ostream>

namespace vkiso::io {

// Calls write(stream) on a temporary file next to `path` (or its link
// target), then renames it there. On any failure (including an exception
// from `write`) the temporary file is removed and vkiso::Error names `path`
// and the reason ("File too large", "No space left on device", ...).
void write_atomically(const std::filesystem::path& path, const std::function<void(std::ostream&)>& write);

}  // namespace vkiso::io
