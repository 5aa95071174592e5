#pragma once
// Who may use the web page's API: the operator, proven by the operator key (docs/api.md,
// "Security model"). No networking here; the API asks.
//   - The key: 128 bits from the kernel's CSPRNG as 32 hex digits in a file of mode 0600
//     (common/secrets.h), made on first start and kept.
//   - A request proves it with "Authorization: Bearer <key>" (scripts), or with the session
//     cookie (kCookieName) that POST /api/login gives a browser for the key, or for a login link.
//   - A login link is a one-time secret (128 bits) valid login_link_lifetime_s: the tablet shows
//     it as a QR code so that a laptop or phone can log in without typing the key.
//   - Wrong keys (and wrong login links) from one address are limited to
//     max_failures_per_minute; beyond that every attempt is refused unchecked. A session cookie
//     the server does not know (a restart forgot it) is no credential, not a failure: 128 random
//     bits cannot be guessed, and a tablet reconnecting with a stale cookie must not lock itself
//     out.
//   - Comparisons of the key run in constant time; sessions are found by an exact lookup of a
//     random 128-bit id.
// Times are seconds on one monotonic clock that the caller uses consistently.

#include <cstddef>
#include <map>
#include <string>

#include "common/failure_limiter.h"
#include "common/result.h"

namespace holonav::http {

struct OperatorAccessOptions {
  int max_failures_per_minute = 5;
  double session_lifetime_s = 12 * 3600.0;  ///< a browser logs in again after 12 hours
  double login_link_lifetime_s = 300.0;     ///< 5 minutes
  std::size_t max_sessions = 64;            ///< the oldest is logged out beyond this
};

enum class AccessKind {
  kGranted,      ///< the key, or a known session
  kMissing,      ///< no credential (or a session the server does not know)
  kRefused,      ///< a wrong key or login link (counted)
  kRateLimited,  ///< too many failures from this address: not checked
};

struct AccessVerdict {
  AccessKind kind = AccessKind::kMissing;
  std::string session;  ///< Login / RedeemLink: the new session id for the cookie
  bool granted() const { return kind == AccessKind::kGranted; }
};

class OperatorAccess {
 public:
  static constexpr const char* kCookieName = "holonav_session";

  /// Loads the key from `key_path`, or makes and stores a new one. Errors name the file (also
  /// when others may read it).
  static Result<OperatorAccess> Open(const std::string& key_path,
                                     const OperatorAccessOptions& options = {});
  OperatorAccess(std::string key, OperatorAccessOptions options);

  const std::string& Key() const { return key_; }
  const OperatorAccessOptions& Options() const { return options_; }

  /// A request's credential: the Authorization header's value and the Cookie header's (either
  /// may be empty).
  AccessVerdict Check(const std::string& address, const std::string& authorization,
                      const std::string& cookie, double now);
  /// The key exchanged for a new session.
  AccessVerdict Login(const std::string& address, const std::string& key, double now);
  /// A login link (from NewLoginLink) exchanged, once, for a new session.
  AccessVerdict RedeemLink(const std::string& address, const std::string& link, double now);
  /// Ends a session (its cookie's value); unknown ids are ignored.
  void Logout(const std::string& session);
  /// A new one-time login link secret, valid from `now` (replaces the previous one).
  Result<std::string> NewLoginLink(double now);
  std::size_t Sessions() const { return sessions_.size(); }

  /// The value of cookie `name` in a Cookie header ("a=1; holonav_session=x" -> "x").
  static std::string CookieValue(const std::string& cookie_header, const std::string& name);

 private:
  AccessVerdict NewSession(double now);

  std::string key_;
  OperatorAccessOptions options_;
  common::FailureLimiter failures_;
  std::map<std::string, double> sessions_;  ///< id -> expiry
  std::string link_;
  double link_expires_ = -1e300;
};

}  // namespace holonav::http
