#pragma once
// Time alignment between the device and the robot (method.md §1 needs the robot state at the
// instant of each device pose).
//   ClockOffsetEstimator: device stamps are on the device's clock, arrivals on the robot's.
//     received - stamp = -offset + latency. One-way messages cannot tell a fixed transport delay
//     from a clock offset, so the estimator takes the median of (stamp - received) over a
//     sliding window (robust to jitter and to late packets) and adds the configured nominal
//     latency: offset = device clock - robot clock. A wrong nominal latency shifts the mapping
//     by a constant, which the lag estimate below absorbs (it is measured against this mapping).
//   EncoderLagEstimator: the head's rotation speed seen by the device (|w| of world_T_device)
//     and by the joint encoders (|w| of odom_T_head) are cross-correlated over a sliding window;
//     the peak is the encoders' lag behind the device, refined by a parabola. Speeds are taken
//     between consecutive samples as they arrive (O(1) each); an update resamples the two
//     scalar signals on a grid and correlates them, once per update_every_s.

#include <Eigen/Geometry>
#include <deque>
#include <optional>
#include <vector>

namespace holonav::localization {

struct ClockOffsetOptions {
  double window_s = 10.0;              ///< arrivals considered (robot clock)
  std::size_t min_samples = 1;         ///< before an estimate is given
  double transport_latency_s = 0.030;  ///< nominal (mean) transport delay, seconds
  double refresh_s = 0.5;              ///< the median is recomputed this often (and while
                                       ///< fewer than 60 samples have arrived)
};

class ClockOffsetEstimator {
 public:
  explicit ClockOffsetEstimator(const ClockOffsetOptions& options = {}) : options_(options) {}
  void Add(double device_stamp, double received_robot);
  /// device clock - robot clock; empty until min_samples arrived.
  std::optional<double> Offset() const { return offset_; }
  double ToRobotTime(double device_stamp) const { return device_stamp - offset_.value_or(0.0); }

 private:
  ClockOffsetOptions options_;
  std::deque<std::pair<double, double>> samples_;  ///< (received, stamp - received)
  std::vector<double> scratch_;
  std::optional<double> offset_;
  double last_refresh_ = -1e300;
};

struct LagOptions {
  double window_s = 3.0;         ///< span of the correlated signals
  double rate_hz = 100.0;        ///< resampling grid (the peak is refined below one step)
  double max_lag_s = 0.25;       ///< search range [0, max_lag]
  double min_speed_rad_s = 0.5;  ///< the head must turn faster than this (RMS) to estimate
  double min_correlation = 0.8;
  double update_every_s = 1.0;
  double smoothing = 0.3;  ///< new estimate weight (exponential smoothing)
};

class EncoderLagEstimator {
 public:
  explicit EncoderLagEstimator(const LagOptions& options = {}) : options_(options) {}
  /// Device orientation at robot time t (mapped from the device clock).
  void AddDevice(double robot_time, const Eigen::Quaterniond& world_q_device);
  /// Head orientation in the odometry frame (odometry and joint encoders), at robot time t.
  void AddEncoders(double robot_time, const Eigen::Quaterniond& odom_q_head);
  /// The lag (s) of the encoders behind the device; empty until the head has moved enough.
  std::optional<double> Lag() const { return lag_; }
  double LastCorrelation() const { return correlation_; }

 private:
  /// (time, |angular speed|) at the midpoint between consecutive samples.
  using SpeedTrack = std::deque<std::pair<double, double>>;
  void MaybeUpdate(double now);
  static void AddSpeed(SpeedTrack& track,
                       std::optional<std::pair<double, Eigen::Quaterniond>>& last, double t,
                       const Eigen::Quaterniond& q, double keep_s);
  LagOptions options_;
  SpeedTrack device_, encoders_;
  std::optional<std::pair<double, Eigen::Quaterniond>> last_device_, last_encoders_;
  std::optional<double> lag_;
  double correlation_ = 0.0;
  double last_update_ = -1e9;
};

}  // namespace holonav::localization
