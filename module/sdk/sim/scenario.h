#pragma once
// Scenario files: JSON overriding any default of the simulated world (docs/simulation.md).
//   {"pepper": {"encoder_lag_s": 0.08, ...},
//    "hololens": {"latency_s": 0.05, "head_T_device": Pose, "map_T_world": [x, y, yaw],
//                 "losses": [[t0, t1], ...], "jumps": [[t, dx, dy, dyaw], ...], ...},
//    "mesh": {"hole_fraction": 0.3, ...}}
// Unknown keys are errors (a typo must not silently keep a default).

#include <nlohmann/json.hpp>
#include <string>

#include "common/result.h"
#include "sdk/sim/sim_world.h"

namespace holonav::sim {

/// Applies a scenario onto `options` (which keeps what the scenario does not name).
Status ApplyScenario(const nlohmann::json& scenario, SimWorldOptions& options);

/// Reads and applies a scenario file; errors name the file and the key.
Status ApplyScenarioFile(const std::string& path, SimWorldOptions& options);

}  // namespace holonav::sim
