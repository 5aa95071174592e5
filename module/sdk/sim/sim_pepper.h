#pragma once
// The simulated Pepper: the mocked SDK's ALMotion, deterministic for a seed, on a simulated
// clock. What it models (defaults in SimPepperOptions, documented in docs/simulation.md):
//   - joints follow commands through a servo (time constant servo_time_constant_s) within
//     their velocity limits and joint limits;
//   - encoders report the true angle delayed by encoder_lag_s, plus Gaussian noise, quantised
//     to 12 bits per turn;
//   - torso sway: HipPitch / HipRoll deflect by sway_gain times the low-passed acceleration of
//     HeadPitch / HeadYaw; the encoders do not see it, the true head pose does;
//   - holonomic base with velocity / acceleration limits; wheel odometry with a slowly varying
//     scale error (slip) whose standard deviation is odom_slip_linear of the distance and
//     odom_slip_angular of the rotation;
//   - collision of the base's circle against occupied map cells stops the base and raises
//     ALMotion/MoveFailed.
// Ground truth (map_T_foot, true joints) is on this class, never on the sdk::Motion interface.
// Time only advances through Step() (blocking calls step internally); listeners added with
// AddStepListener run after every step, so the simulated HoloLens samples the same world.
// Not thread-safe: one thread drives it (sim::LiveSim adds a lock and a stepping thread).

#include <Eigen/Geometry>
#include <deque>
#include <functional>
#include <random>
#include <vector>

#include "common/result.h"
#include "sdk/motion.h"
#include "sdk/sim/pepper_kinematics.h"
#include "sdk/sim/sim_memory.h"

namespace holonav::sim {

struct SimPepperOptions {
  std::uint64_t seed = 1;
  double physics_dt_s = 0.005;  ///< simulation step, seconds (200 Hz)
  /// Pace Step() to the wall clock (the demo). Paced runs that fall more than 10 ms of wall time
  /// behind (a stalled host) slow robot time down rather than catch up.
  bool real_time = false;
  /// Without real_time: > 0 paces the simulation at this many times the wall clock (so that
  /// other processes and threads, e.g. a websocket server, keep up); 0: as fast as it can.
  double time_scale = 0.0;

  // Joints and encoders.
  double servo_time_constant_s = 0.02;  ///< joint servo: speed = error / tau, then clamped
  double encoder_lag_s = 0.060;         ///< encoder value = true angle this long ago
  double encoder_noise_rad = 0.002;     ///< Gaussian sigma per reading
  int encoder_bits = 12;                ///< quantisation: 2 pi / 2^bits per count
  double sway_gain_s2 = 0.001;          ///< hip deflection (rad) per head accel (rad/s^2)
  double sway_filter_s = 0.05;          ///< low-pass time constant of the head acceleration

  // Base (Pepper's defaults; hard caps 0.55 m/s and 2.0 rad/s).
  double max_linear_speed = 0.35;   ///< m/s
  double max_angular_speed = 1.0;   ///< rad/s
  double max_linear_accel = 0.3;    ///< m/s^2
  double max_angular_accel = 0.75;  ///< rad/s^2
  double odom_slip_linear = 0.01;   ///< odometry error sigma, fraction of distance
  double odom_slip_angular = 0.02;  ///< odometry error sigma, fraction of rotation
  double slip_correlation_s = 5.0;  ///< how slowly the slip scale error changes
  double robot_radius_m = 0.25;     ///< collision circle

  Eigen::Vector3d initial_map_pose = Eigen::Vector3d::Zero();  ///< x, y, yaw of the foot
  /// True when the map point (x, y) is an obstacle; empty means an empty world.
  std::function<bool(double x, double y)> is_occupied;

  /// Checks ranges; names the first bad option.
  Status Validate() const;
};

inline constexpr double kHardCapLinearSpeed = 0.55;  ///< m/s
inline constexpr double kHardCapAngularSpeed = 2.0;  ///< rad/s

class SimPepper : public sdk::Motion {
 public:
  /// Options must be valid (Validate()); `memory` receives the robot's events.
  SimPepper(const SimPepperOptions& options, SimMemory& memory);

  // --- sdk::Motion ---
  void wakeUp() override;
  void rest() override;
  bool robotIsWakeUp() override { return awake_; }
  void setStiffnesses(const std::vector<std::string>& names,
                      const std::vector<double>& stiffnesses) override;
  void setAngles(const std::vector<std::string>& names, const std::vector<double>& angles,
                 double fraction_max_speed) override;
  void angleInterpolation(const std::vector<std::string>& names,
                          const std::vector<std::vector<double>>& angles,
                          const std::vector<std::vector<double>>& times, bool is_absolute) override;
  void angleInterpolationWithSpeed(const std::vector<std::string>& names,
                                   const std::vector<double>& target_angles,
                                   double max_speed_fraction) override;
  std::vector<double> getAngles(const std::vector<std::string>& names, bool use_sensors) override;
  void killTasksUsingResources(const std::vector<std::string>& names) override;
  void move(double vx, double vy, double wz) override;
  bool moveTo(double x, double y, double theta) override;
  void stopMove() override;
  bool moveIsActive() override;
  std::vector<double> getRobotPosition(bool use_sensors) override;
  std::vector<double> getRobotVelocity() override;
  std::vector<double> getTransform(const std::string& name, sdk::Space space,
                                   bool use_sensors) override;

  // --- simulation control ---
  /// Advances the world by one physics step.
  void Step();
  /// Steps until `seconds` of simulated time have passed.
  void Advance(double seconds);
  double Now() const { return now_; }
  double StepSeconds() const { return options_.physics_dt_s; }
  /// Called after every step with the new time. Listeners must not call blocking methods.
  void AddStepListener(std::function<void(double now)> listener);
  /// A blocking call returns early (as after stopMove) when this returns true; used to cancel.
  void SetInterruptCheck(std::function<bool()> interrupted) {
    interrupted_ = std::move(interrupted);
  }
  /// For a world stepped by a thread of its own (sim::LiveSim): a blocking call then waits for
  /// that thread's next step through `wait_for_step` (instead of stepping the world itself),
  /// so that other calls go on meanwhile, as on the robot. Empty: blocking calls step.
  void SetStepWaiter(std::function<void()> wait_for_step) {
    wait_for_step_ = std::move(wait_for_step);
  }

  // --- ground truth (tests, benchmarks, the simulated HoloLens) ---
  const JointAngles& TrueJoints() const { return q_true_; }
  /// Commanded joints plus sway: what the mechanism actually does.
  Eigen::Isometry3d TrueFootTHead() const;
  Eigen::Isometry3d TrueMapTFoot() const;
  Eigen::Isometry3d TrueMapTHead() const { return TrueMapTFoot() * TrueFootTHead(); }
  /// The encoders' head_T_foot now (with lag and noise), as the robot would compute it.
  Eigen::Isometry3d MeasuredHeadTFoot();
  /// Odometry odom_T_foot (planar), the robot's own estimate.
  Eigen::Isometry3d OdomTFoot() const;
  /// The sway deflection now (rad): {HipRoll, HipPitch}.
  Eigen::Vector2d SwayRad() const { return sway_; }
  int CollisionCount() const { return collisions_; }
  const SimPepperOptions& Options() const { return options_; }

 private:
  struct JointState {
    double target = 0.0;
    double speed_limit = 0.0;  ///< rad/s for the current command
    // Keyframes (absolute time, angle) of a running angleInterpolation; empty when none.
    std::deque<std::pair<double, double>> keyframes;
  };

  Joint CheckedJoint(const std::string& name) const;
  std::vector<Joint> ExpandNames(const std::vector<std::string>& names) const;
  double EncoderReading(Joint joint);
  bool Collides(double x, double y) const;
  void StepJoints(double dt);
  void StepBase(double dt);
  /// Steps until done() or interrupted; false when interrupted.
  bool StepUntil(const std::function<bool()>& done, double timeout_s);

  SimPepperOptions options_;
  SimMemory& memory_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> unit_normal_{0.0, 1.0};
  double now_ = 0.0;
  double wall_start_ = -1.0;
  bool awake_ = false;
  std::function<bool()> interrupted_;
  std::function<void()> wait_for_step_;
  std::vector<std::function<void(double)>> listeners_;

  // Joints.
  JointAngles q_true_{};  ///< commanded mechanism angle (what the encoders measure)
  JointAngles q_velocity_{};
  std::array<JointState, kNumJoints> joints_{};
  std::deque<std::pair<double, JointAngles>> history_;             ///< (time, q_true) for the lag
  Eigen::Vector2d head_accel_filtered_ = Eigen::Vector2d::Zero();  ///< yaw, pitch
  Eigen::Vector2d sway_ = Eigen::Vector2d::Zero();                 ///< roll, pitch

  // Base. Velocities in the robot frame.
  Eigen::Vector3d map_pose_;  ///< true x, y, yaw
  Eigen::Vector3d odom_pose_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_command_ = Eigen::Vector3d::Zero();
  bool move_active_ = false;
  std::optional<Eigen::Vector3d> move_to_goal_odom_;  ///< target of a running moveTo
  Eigen::Vector3d slip_ = Eigen::Vector3d::Zero();    ///< scale error of vx, vy, wz
  int collisions_ = 0;
  bool stopped_early_ = false;  ///< set by stopMove / collision during a blocking call
};

}  // namespace holonav::sim
