#include "common/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

namespace holonav::common {

namespace {
std::string Reason() { return std::strerror(errno); }
}  // namespace

Status WriteFileAtomically(const std::string& path, const std::string& contents, unsigned mode) {
  const std::string tmp = path + ".tmp-" + std::to_string(::getpid());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, mode);
  if (fd < 0) return Status::Failure("cannot write " + tmp + ": " + Reason());
  ::fchmod(fd, mode);  // open() applies the umask; the caller's mode is the contract
  std::size_t written = 0;
  while (written < contents.size()) {
    const ssize_t n = ::write(fd, contents.data() + written, contents.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      const std::string reason = Reason();
      ::close(fd);
      ::unlink(tmp.c_str());
      return Status::Failure("cannot write " + tmp + ": " + reason);
    }
    written += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    const std::string reason = Reason();
    ::unlink(tmp.c_str());
    return Status::Failure("cannot flush " + tmp + ": " + reason);
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string reason = Reason();
    ::unlink(tmp.c_str());
    return Status::Failure("cannot replace " + path + ": " + reason);
  }
  return Status::Ok();
}

Result<std::string> ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{"cannot open " + path + ": " + Reason()};
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) return Error{"cannot read " + path};
  return buffer.str();
}

}  // namespace holonav::common
