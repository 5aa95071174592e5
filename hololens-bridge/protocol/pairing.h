#pragma once
// Pairing and access for the companion app (no networking here; the server asks).
//   - The robot holds one access token: 128 bits from the kernel's CSPRNG as 32 hex digits, kept
//     in a file with mode 0600 (written atomically) so that it survives a restart; a token file
//     that others may read is refused (common/secrets.h).
//   - The tablet shows a pairing code: 6 digits from the CSPRNG, valid code_lifetime_s, used
//     once; a client exchanges it for the token.
//   - Failed attempts (wrong token or code) from one address are limited to
//     max_failures_per_minute; beyond that every attempt is refused without being checked.
// Times are seconds on any monotonic clock the caller uses consistently.

#include <optional>
#include <string>

#include "common/failure_limiter.h"
#include "common/result.h"

namespace holonav::bridge {

struct PairingOptions {
  std::string token_path;          ///< where the token lives (created if missing)
  double code_lifetime_s = 300.0;  ///< 5 minutes
  int max_failures_per_minute = 5;
};

enum class AccessVerdict { kGranted, kRefused, kRateLimited };

class Pairing {
 public:
  /// Loads the token, or creates and stores a new one. Errors name the file.
  static Result<Pairing> Open(const PairingOptions& options);

  const std::string& Token() const { return token_; }
  /// A new code (replacing any previous one), valid from `now`; an error only when the kernel's
  /// random generator cannot be read.
  Result<std::string> NewCode(double now);
  /// The code in force, if any.
  std::optional<std::string> Code(double now) const;

  /// Checks a presented token (constant-time comparison).
  AccessVerdict CheckToken(const std::string& address, const std::string& token, double now);
  /// Exchanges a valid code for the token, once; the code is then spent.
  Result<std::string> ExchangeCode(const std::string& address, const std::string& code, double now);

 private:
  Pairing(PairingOptions options, std::string token);

  PairingOptions options_;
  std::string token_;
  std::optional<std::string> code_;
  double code_expires_ = -1e300;
  common::FailureLimiter failures_;
};

}  // namespace holonav::bridge
