#pragma once
// What every holonav command-line tool shares: one exception boundary, and the two ways out
// (bad usage: exit 2 with the usage; a failure: exit 1 with a message). Messages start with the
// tool's name, as `holonav-plan: ...`.

#include <exception>
#include <iostream>
#include <string>

namespace holonav::tools {

/// Prints "name: message" and the usage to stderr; returns 2.
inline int Usage(const char* name, const std::string& message, const char* usage) {
  std::cerr << name << ": " << message << "\n" << usage;
  return 2;
}

/// Prints "name: message" to stderr; returns `status` (1 unless told).
inline int Fail(const char* name, const std::string& message, int status = 1) {
  std::cerr << name << ": " << message << "\n";
  return status;
}

/// Runs a tool's main; an exception that escapes it (a bug, an SDK error) becomes a message and
/// exit status 1, never a crash.
template <class Main>
int RunTool(const char* name, Main&& main) {
  try {
    return main();
  } catch (const std::exception& e) {
    return Fail(name, std::string("internal error: ") + e.what());
  }
}

}  // namespace holonav::tools
