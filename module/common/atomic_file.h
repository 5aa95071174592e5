#pragma once
// Atomic file replacement: write `path.tmp-<pid>`, flush and fsync it, then rename over
// `path`. A reader (or a crash at any point) sees either the old file or the new one, never a
// half-written file; a failed write leaves the old file untouched.

#include <string>

#include "common/result.h"

namespace holonav::common {

/// Writes `contents` to `path` atomically. `mode` is the permission of the new file
/// (e.g. 0600 for secrets).
Status WriteFileAtomically(const std::string& path, const std::string& contents,
                           unsigned mode = 0644);

/// Reads a whole file; the error names the file and the reason.
Result<std::string> ReadFile(const std::string& path);

}  // namespace holonav::common
