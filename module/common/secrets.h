#pragma once
// Secrets: random bytes from the operating system's CSPRNG (getrandom(2), which draws on the
// kernel's ChaCha20 generator: never a seeded std::mt19937), and secret files that only their
// owner may read.
//   - A secret file holds one hex string and a newline, mode 0600, written atomically (temp
//     file, fsync, rename) the first time and kept afterwards.
//   - A secret file that its group or others may read, write or execute is refused: whoever
//     could read it could drive the robot. The error says which chmod fixes it.

#include <string>

#include "common/result.h"

namespace holonav::common {

/// `bytes` random bytes as 2 * bytes lower-case hex digits; an error only when the kernel's
/// generator cannot be read (never a weaker fallback).
Result<std::string> RandomHex(int bytes);
/// A uniformly random integer in [0, bound) from the CSPRNG (rejection sampling, no modulo
/// bias); bound must be >= 1.
Result<unsigned> RandomBelow(unsigned bound);

/// Equal strings, in time that depends only on their lengths (secrets are compared with it).
bool ConstantTimeEqual(const std::string& a, const std::string& b);

/// Reads the secret in `path`, or creates it with `bytes` random bytes. `what` names the secret
/// in errors ("operator key"). Refuses a file that is not the owner's alone (see above), and a
/// file that does not hold at least 2 * bytes hex digits.
Result<std::string> LoadOrCreateSecret(const std::string& path, int bytes, const std::string& what);

}  // namespace holonav::common
