#pragma once
// The service's methods as NAOqi sees them: the names the libqi adapter binds
// (QI_REGISTER_OBJECT in sdk/naoqi/holonav_qi.cc) and Python behaviors call through
// session.service("HoloNav"). The package test checks every call in behaviors/ against this
// list, and the adapter's registration against it too.

#include <array>
#include <string_view>

namespace holonav::service {

struct MethodInfo {
  std::string_view name;       ///< qi name
  std::string_view signature;  ///< arguments and result, for the docs
};

inline constexpr std::array<MethodInfo, 9> kServiceMethods = {{
    {"calibrate", "(method: str) -> None; raises on a wrong state"},
    {"cancelCalibration", "() -> None"},
    {"getCalibration", "() -> str (JSON: state, progress, step, result)"},
    {"getPairingCode", "() -> str (6 digits, valid 5 minutes)"},
    {"setInitialPose", "(x: float, y: float, theta: float) -> str (JSON: the alignment)"},
    {"navigateTo", "(x: float, y: float, theta: float) -> None"},
    {"stop", "() -> None"},
    {"getRobotPositionInMap", "() -> [x, y, theta]"},
    {"getStatus", "() -> str (JSON: docs/api.md)"},
}};

}  // namespace holonav::service
