#include "protocol/pairing.h"

#include <cstdio>

#include "common/secrets.h"

namespace holonav::bridge {

Pairing::Pairing(PairingOptions options, std::string token)
    : options_(std::move(options)),
      token_(std::move(token)),
      failures_(options_.max_failures_per_minute, 60.0) {}

Result<Pairing> Pairing::Open(const PairingOptions& options) {
  auto token = common::LoadOrCreateSecret(options.token_path, 16, "pairing: the access token");
  if (!token) return Error{token.error()};
  return Pairing(options, *token);
}

Result<std::string> Pairing::NewCode(double now) {
  auto number = common::RandomBelow(1000000);
  if (!number) return Error{"pairing: " + number.error()};
  char buffer[8];
  std::snprintf(buffer, sizeof buffer, "%06u", *number);
  code_ = buffer;
  code_expires_ = now + options_.code_lifetime_s;
  return *code_;
}

std::optional<std::string> Pairing::Code(double now) const {
  if (!code_ || now >= code_expires_) return std::nullopt;
  return code_;
}

AccessVerdict Pairing::CheckToken(const std::string& address, const std::string& token,
                                  double now) {
  if (failures_.Limited(address, now)) return AccessVerdict::kRateLimited;
  if (common::ConstantTimeEqual(token, token_)) return AccessVerdict::kGranted;
  failures_.Failed(address, now);
  return AccessVerdict::kRefused;
}

Result<std::string> Pairing::ExchangeCode(const std::string& address, const std::string& code,
                                          double now) {
  if (failures_.Limited(address, now))
    return Error{"too many failed attempts from this address: wait a minute"};
  const auto current = Code(now);
  if (!current || !common::ConstantTimeEqual(code, *current)) {
    failures_.Failed(address, now);
    return Error{current ? "wrong pairing code"
                         : "no pairing code is valid now: show a new one on the tablet"};
  }
  code_.reset();  // single use
  return token_;
}

}  // namespace holonav::bridge
