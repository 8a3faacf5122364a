// Writes a file so that a reader never sees it half-written: bytes go to a temporary file
// beside the target, which is renamed over the target only after a successful close.
// On failure the target is untouched and the temporary file is removed.
#pragma once

#include <functional>
#include <string>

#include "core/status.h"

namespace v2v {

// Writes `bytes` to `path` atomically. Returns kIoError (with the OS reason) on failure.
Status WriteFileAtomically(const std::string& path, const std::string& bytes);

// For writers that need a path of their own (e.g. a PNG or PCD library): `write` is called
// with a temporary path next to `path`; if it returns OK the file is renamed into place.
Status WriteViaTempFile(const std::string& path, const std::function<Status(const std::string& tmp_path)>& write);

// Reads a whole file; kNotFound or kIoError on failure.
StatusOr<std::string> ReadFile(const std::string& path);

}  // namespace v2v
