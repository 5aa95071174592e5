#include "common/secrets.h"

#include <sys/random.h>
#include <sys/stat.h>

#include <cctype>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <vector>

#include "common/atomic_file.h"

namespace holonav::common {

namespace {

Status FillRandom(unsigned char* out, std::size_t size) {
  std::size_t done = 0;
  while (done < size) {
    const ssize_t n = ::getrandom(out + done, size - done, 0);
    if (n < 0) {
      if (errno == EINTR) continue;
      return Status::Failure(std::string("getrandom: ") + std::strerror(errno));
    }
    done += static_cast<std::size_t>(n);
  }
  return Status::Ok();
}

}  // namespace

Result<std::string> RandomHex(int bytes) {
  std::vector<unsigned char> raw(static_cast<std::size_t>(bytes > 0 ? bytes : 0));
  if (Status s = FillRandom(raw.data(), raw.size()); !s.ok) return Error{s.message};
  std::string hex;
  char buffer[3];
  for (unsigned char b : raw) {
    std::snprintf(buffer, sizeof buffer, "%02x", static_cast<unsigned>(b));
    hex += buffer;
  }
  return hex;
}

Result<unsigned> RandomBelow(unsigned bound) {
  if (bound == 0) return Error{"RandomBelow: the bound must be >= 1"};
  // Values at or above the largest multiple of `bound` are drawn again.
  const unsigned long long range = 1ULL << 32;
  const unsigned long long limit = range - range % bound;
  for (;;) {
    std::uint32_t v = 0;
    if (Status s = FillRandom(reinterpret_cast<unsigned char*>(&v), sizeof v); !s.ok)
      return Error{s.message};
    if (v < limit) return static_cast<unsigned>(v % bound);
  }
}

bool ConstantTimeEqual(const std::string& a, const std::string& b) {
  if (a.size() != b.size()) return false;
  unsigned char diff = 0;
  for (std::size_t i = 0; i < a.size(); ++i) diff |= static_cast<unsigned char>(a[i] ^ b[i]);
  return diff == 0;
}

Result<std::string> LoadOrCreateSecret(const std::string& path, int bytes,
                                       const std::string& what) {
  if (path.empty()) return Error{what + ": no file given"};
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0) {
    if (!S_ISREG(st.st_mode)) return Error{what + " " + path + ": not a regular file"};
    if ((st.st_mode & 077) != 0) {
      char mode[8];
      std::snprintf(mode, sizeof mode, "%03o", static_cast<unsigned>(st.st_mode & 0777));
      return Error{what + " " + path + " has mode " + mode +
                   ": others may read it, so it is refused. Fix it with `chmod 600 " + path +
                   "` (or delete it to make a new one; paired clients must then pair again)"};
    }
    auto contents = ReadFile(path);
    if (!contents) return Error{what + ": " + contents.error()};
    std::string secret = *contents;
    while (!secret.empty() && std::isspace(static_cast<unsigned char>(secret.back())))
      secret.pop_back();
    bool hex = secret.size() >= static_cast<std::size_t>(2 * bytes);
    for (char c : secret) hex = hex && std::isxdigit(static_cast<unsigned char>(c));
    if (!hex) {
      return Error{what + " " + path + ": not a HoloNav secret (expected at least " +
                   std::to_string(2 * bytes) + " hex digits)"};
    }
    return secret;
  }
  if (errno != ENOENT) return Error{what + " " + path + ": " + std::strerror(errno)};
  auto secret = RandomHex(bytes);
  if (!secret) return Error{what + ": " + secret.error()};
  if (Status s = WriteFileAtomically(path, *secret + "\n", 0600); !s.ok)
    return Error{what + ": " + s.message};
  return secret;
}

}  // namespace holonav::common
