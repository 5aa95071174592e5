#include "protocol/pairing.h"

#include <cctype>
#include <cstdio>

#include "common/atomic_file.h"

namespace holonav::bridge {

namespace {

std::string RandomHex(std::random_device& random, int bytes) {
  std::string hex;
  char buffer[3];
  for (int i = 0; i < bytes; ++i) {
    std::snprintf(buffer, sizeof buffer, "%02x", static_cast<unsigned>(random() & 0xff));
    hex += buffer;
  }
  return hex;
}

bool ValidToken(const std::string& t) {
  if (t.size() < 32) return false;
  for (char c : t) {
    if (!std::isxdigit(static_cast<unsigned char>(c))) return false;
  }
  return true;
}

}  // namespace

bool ConstantTimeEqual(const std::string& a, const std::string& b) {
  if (a.size() != b.size()) return false;
  unsigned char diff = 0;
  for (std::size_t i = 0; i < a.size(); ++i) diff |= static_cast<unsigned char>(a[i] ^ b[i]);
  return diff == 0;
}

Pairing::Pairing(PairingOptions options, std::string token)
    : options_(std::move(options)), token_(std::move(token)) {}

Result<Pairing> Pairing::Open(const PairingOptions& options) {
  if (options.token_path.empty()) return Error{"pairing: no token file given"};
  auto existing = common::ReadFile(options.token_path);
  if (existing) {
    std::string token = *existing;
    while (!token.empty() && std::isspace(static_cast<unsigned char>(token.back())))
      token.pop_back();
    if (!ValidToken(token)) {
      return Error{options.token_path +
                   ": not a HoloNav access token (expected at least 32 hex digits)"};
    }
    return Pairing(options, token);
  }
  std::random_device random;
  const std::string token = RandomHex(random, 16);  // 128 bits
  if (Status s = common::WriteFileAtomically(options.token_path, token + "\n", 0600); !s.ok)
    return Error{s.message};
  return Pairing(options, token);
}

std::string Pairing::NewCode(double now) {
  std::uniform_int_distribution<int> digit(0, 999999);
  char buffer[8];
  std::snprintf(buffer, sizeof buffer, "%06d", digit(random_));
  code_ = buffer;
  code_expires_ = now + options_.code_lifetime_s;
  return *code_;
}

std::optional<std::string> Pairing::Code(double now) const {
  if (!code_ || now >= code_expires_) return std::nullopt;
  return code_;
}

bool Pairing::Limited(const std::string& address, double now) {
  auto& list = failures_[address];
  while (!list.empty() && list.front() <= now - 60.0) list.pop_front();
  return static_cast<int>(list.size()) >= options_.max_failures_per_minute;
}

void Pairing::Failed(const std::string& address, double now) { failures_[address].push_back(now); }

AccessVerdict Pairing::CheckToken(const std::string& address, const std::string& token,
                                  double now) {
  if (Limited(address, now)) return AccessVerdict::kRateLimited;
  if (ConstantTimeEqual(token, token_)) return AccessVerdict::kGranted;
  Failed(address, now);
  return AccessVerdict::kRefused;
}

Result<std::string> Pairing::ExchangeCode(const std::string& address, const std::string& code,
                                          double now) {
  if (Limited(address, now))
    return Error{"too many failed attempts from this address: wait a minute"};
  const auto current = Code(now);
  if (!current || !ConstantTimeEqual(code, *current)) {
    Failed(address, now);
    return Error{current ? "wrong pairing code"
                         : "no pairing code is valid now: show a new one on the tablet"};
  }
  code_.reset();  // single use
  return token_;
}

}  // namespace holonav::bridge
