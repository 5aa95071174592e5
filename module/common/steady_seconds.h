#pragma once
// Seconds on the steady clock: the servers' clock for pairing codes, sessions and rate limits
// (wall time that never jumps, whatever the robot clock does).

#include <chrono>

namespace holonav::common {

inline double SteadySeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace holonav::common
