#include "http/operator_access.h"

#include "common/secrets.h"

namespace holonav::http {

Result<OperatorAccess> OperatorAccess::Open(const std::string& key_path,
                                            const OperatorAccessOptions& options) {
  auto key = common::LoadOrCreateSecret(key_path, 16, "the operator key");
  if (!key) return Error{key.error()};
  return OperatorAccess(*key, options);
}

OperatorAccess::OperatorAccess(std::string key, OperatorAccessOptions options)
    : key_(std::move(key)), options_(options), failures_(options.max_failures_per_minute, 60.0) {}

std::string OperatorAccess::CookieValue(const std::string& cookie_header, const std::string& name) {
  std::size_t pos = 0;
  while (pos < cookie_header.size()) {
    const std::size_t semi = cookie_header.find(';', pos);
    const std::size_t end = semi == std::string::npos ? cookie_header.size() : semi;
    std::size_t start = pos;
    while (start < end && cookie_header[start] == ' ') ++start;
    const std::size_t eq = cookie_header.find('=', start);
    if (eq != std::string::npos && eq < end && cookie_header.compare(start, eq - start, name) == 0)
      return cookie_header.substr(eq + 1, end - eq - 1);
    pos = end + 1;
  }
  return "";
}

AccessVerdict OperatorAccess::Check(const std::string& address, const std::string& authorization,
                                    const std::string& cookie, double now) {
  const std::string session = CookieValue(cookie, kCookieName);
  if (!session.empty()) {
    const auto it = sessions_.find(session);
    if (it != sessions_.end()) {
      if (now < it->second) return {AccessKind::kGranted, ""};
      sessions_.erase(it);
    }
  }
  static const std::string kBearer = "Bearer ";
  if (authorization.compare(0, kBearer.size(), kBearer) != 0) return {AccessKind::kMissing, ""};
  if (failures_.Limited(address, now)) return {AccessKind::kRateLimited, ""};
  if (common::ConstantTimeEqual(authorization.substr(kBearer.size()), key_))
    return {AccessKind::kGranted, ""};
  failures_.Failed(address, now);
  return {AccessKind::kRefused, ""};
}

AccessVerdict OperatorAccess::NewSession(double now) {
  auto id = common::RandomHex(16);
  if (!id) return {AccessKind::kRefused, ""};  // no randomness: no session (never a weak one)
  for (auto it = sessions_.begin(); it != sessions_.end();) {
    it = now >= it->second ? sessions_.erase(it) : std::next(it);
  }
  while (sessions_.size() >= options_.max_sessions) {  // log out the one that expires first
    auto oldest = sessions_.begin();
    for (auto it = sessions_.begin(); it != sessions_.end(); ++it)
      if (it->second < oldest->second) oldest = it;
    sessions_.erase(oldest);
  }
  sessions_[*id] = now + options_.session_lifetime_s;
  return {AccessKind::kGranted, *id};
}

AccessVerdict OperatorAccess::Login(const std::string& address, const std::string& key,
                                    double now) {
  if (failures_.Limited(address, now)) return {AccessKind::kRateLimited, ""};
  if (!common::ConstantTimeEqual(key, key_)) {
    failures_.Failed(address, now);
    return {AccessKind::kRefused, ""};
  }
  return NewSession(now);
}

AccessVerdict OperatorAccess::RedeemLink(const std::string& address, const std::string& link,
                                         double now) {
  if (failures_.Limited(address, now)) return {AccessKind::kRateLimited, ""};
  if (link_.empty() || now >= link_expires_ || !common::ConstantTimeEqual(link, link_)) {
    failures_.Failed(address, now);
    return {AccessKind::kRefused, ""};
  }
  link_.clear();  // once
  return NewSession(now);
}

void OperatorAccess::Logout(const std::string& session) { sessions_.erase(session); }

Result<std::string> OperatorAccess::NewLoginLink(double now) {
  auto link = common::RandomHex(16);
  if (!link) return Error{link.error()};
  link_ = *link;
  link_expires_ = now + options_.login_link_lifetime_s;
  return link_;
}

}  // namespace holonav::http
