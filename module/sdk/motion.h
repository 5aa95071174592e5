#pragma once
// The robot's motion service, mirroring NAOqi's ALMotion so that the libqi adapter
// (sdk/naoqi/) is a mechanical mapping and the simulated Pepper (sdk/sim/) is a drop-in.
// Units: radians, metres, seconds; velocities in the robot frame (x forward, y left, z up).
// Calls and semantics follow the ALMotion API reference (NAOqi 2.5):
//   - setAngles: non-blocking, fraction of each joint's max speed in (0, 1].
//   - angleInterpolation / angleInterpolationWithSpeed / moveTo: blocking until done.
//   - getAngles(names, useSensors): sensor (encoder) values when true, commands otherwise.
// Unknown joint names or mismatched list sizes throw std::invalid_argument (ALMotion throws
// too): a programmer error at the call site, caught at the service boundary.

#include <string>
#include <vector>

namespace holonav::sdk {

/// ALMotion's frame constants.
enum class Space : int { kTorso = 0, kWorld = 1, kRobot = 2 };

class Motion {
 public:
  virtual ~Motion() = default;

  virtual void wakeUp() = 0;
  virtual void rest() = 0;
  virtual bool robotIsWakeUp() = 0;
  /// Stiffness in [0, 1] per joint name (or "Body" for all).
  virtual void setStiffnesses(const std::vector<std::string>& names,
                              const std::vector<double>& stiffnesses) = 0;

  /// Non-blocking: each joint starts towards its target at fraction_max_speed of its limit.
  virtual void setAngles(const std::vector<std::string>& names, const std::vector<double>& angles,
                         double fraction_max_speed) = 0;
  /// Blocking: joint i passes through angles[i][k] at times[i][k] (seconds from now,
  /// increasing). isAbsolute=false makes the angles relative to the current commands.
  virtual void angleInterpolation(const std::vector<std::string>& names,
                                  const std::vector<std::vector<double>>& angles,
                                  const std::vector<std::vector<double>>& times,
                                  bool is_absolute) = 0;
  /// Blocking: move each joint to its target at max_speed_fraction of its limit.
  virtual void angleInterpolationWithSpeed(const std::vector<std::string>& names,
                                           const std::vector<double>& target_angles,
                                           double max_speed_fraction) = 0;
  virtual std::vector<double> getAngles(const std::vector<std::string>& names,
                                        bool use_sensors) = 0;
  /// Stops every joint task on these joints (or chains: "Head", "Body"); each joint holds
  /// where it is now. A blocking interpolation on them returns early.
  virtual void killTasksUsingResources(const std::vector<std::string>& names) = 0;

  /// Velocity command in the robot frame (m/s, m/s, rad/s); clamped to the base's limits.
  virtual void move(double vx, double vy, double wz) = 0;
  /// Blocking: move by (x, y, theta) in the robot frame at the start. False when stopped
  /// early (stopMove, collision).
  virtual bool moveTo(double x, double y, double theta) = 0;
  virtual void stopMove() = 0;
  virtual bool moveIsActive() = 0;
  /// [x, y, theta] of the robot in NAOqi's world frame (= HoloNav's odom frame).
  virtual std::vector<double> getRobotPosition(bool use_sensors) = 0;
  /// [vx, vy, wz] in the robot frame.
  virtual std::vector<double> getRobotVelocity() = 0;
  /// A link's pose as 16 numbers, row-major 4x4 (ALMotion's layout), in `space`.
  /// Links: "Head", "Torso" at least.
  virtual std::vector<double> getTransform(const std::string& name, Space space,
                                           bool use_sensors) = 0;
};

}  // namespace holonav::sdk
