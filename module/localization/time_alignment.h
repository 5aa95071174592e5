#pragma once
// Time alignment between the device and the robot (method.md §1 needs the robot state at the
// instant of each device pose).
//   ClockOffsetEstimator: device stamps are on the device's clock, arrivals on the robot's.
//     received - stamp = -offset + latency. One-way messages cannot tell a fixed transport delay
//     from a clock offset, so the estimator takes the median of (stamp - received) over a
//     sliding window (robust to jitter and to late packets) and adds the configured nominal
//     latency: offset = device clock - robot clock. A wrong nominal latency shifts the mapping
//     by a constant, which the lag estimate below absorbs (it is measured against this mapping).
//   EncoderLagEstimator: the head's rotation speed relative to the robot's base, seen by the
//     device (|ω_world_device - ω_base|, the base's turn from wheel odometry, which is not
//     lagged like the joints) and by the joint encoders (|ω| of foot_q_head), is
//     cross-correlated over a sliding window (odometry in both signals would make the driving
//     base's unlagged turn look like part of the joints' lagged one and bias the lag);
//     the peak is the encoders' lag behind the device, refined by a parabola. Speeds are taken
//     between consecutive samples as they arrive (O(1) each); an update resamples the two
//     scalar signals on a grid and correlates them, once per update_every_s.
//     Each window's lag comes with its standard error, from the least-squares delay model
//       e(t) = a·d(t - τ) + b + n(t),   σ_τ² = σ_n² / (a² Σ ḋ(t_i)²) · (grid samples / raw samples)
//     (the Fisher information of a delay: the residual's variance over the signal's slope
//     energy; the last factor because the grid oversamples what arrived). That holds for white
//     n; what the two speeds do not share is not white (the torso's sway, the speed of a
//     rotation taken between noisy samples), so the window also takes the Newey-West
//     (heteroscedasticity and autocorrelation consistent) variance of the same estimate,
//       σ_τ² = Σ_|k|≤L (1 - |k|/(L+1)) Σ_i g_i g_(i+k) / (a² Σ ḋ(t_i)²)²,   g_i = a·ḋ(t_i)·r_i,
//     over L = residual_correlation_s, and keeps the larger of the two. (With the white formula
//     alone, one stream's first window was 3.6σ off; StartUp tests.) The windows feed a scalar
//     Kalman filter on the lag, which starts from the prior (a calibration's measured lag, or
//     the configured nominal one, with its σ) and lets the lag drift by drift_s_per_sqrt_s.
//     Overlapping windows share samples: a window counts only for what is new since the last
//     accepted one (its variance times window_s / the new span); the first counts whole. A
//     window whose lag is more than 4σ from the filter's is an outlier (a false correlation
//     peak) and is dropped.

#include <Eigen/Geometry>
#include <cmath>
#include <deque>
#include <optional>
#include <vector>

namespace holonav::localization {

struct ClockOffsetOptions {
  double window_s = 10.0;       ///< arrivals considered (robot clock)
  std::size_t min_samples = 1;  ///< before an estimate is given
  /// Before the estimate is backed (Backed()): the median of this many stamps has a standard
  /// error of about 1.25·σ_jitter/√n, 1.1 ms for 5 ms of jitter.
  std::size_t backed_samples = 30;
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
  /// Whether the offset rests on backed_samples stamps of the current window.
  bool Backed() const { return offset_ && samples_.size() >= options_.backed_samples; }
  double ToRobotTime(double device_stamp) const { return device_stamp - offset_.value_or(0.0); }

 private:
  ClockOffsetOptions options_;
  std::deque<std::pair<double, double>> samples_;  ///< (received, stamp - received)
  std::vector<double> scratch_;
  std::optional<double> offset_;
  double last_refresh_ = -1e300;
};

struct LagOptions {
  double window_s = 3.0;   ///< span of the correlated signals
  double rate_hz = 100.0;  ///< resampling grid (the peak is refined below one step)
  /// Search range [min_lag, max_lag]. The lag is measured against the clock mapping, whose
  /// nominal transport delay (ClockOffsetOptions) may be shorter than the real one: the lag
  /// then reads the encoders' own lag minus the difference, below zero when the transport is
  /// longer than nominal by more than the encoders' lag (a 120 ms Wi-Fi delay against 30 ms
  /// nominal and 40 ms of encoder lag reads -50 ms). -0.1 s allows 100 ms beyond that.
  double min_lag_s = -0.1;
  double max_lag_s = 0.25;
  double min_speed_rad_s = 0.2;  ///< the head must turn faster than this (RMS) to estimate
  double min_correlation = 0.8;
  double update_every_s = 1.0;
  /// The lag before any window is measured, and its standard deviation (s). Empty prior: none
  /// (Lag() is empty and LagSigma() infinite until a window is measured). The service sets the
  /// calibration file's measured lag, else the config's nominal one.
  /// Default 60 ± 40 ms: Pepper's encoder lags (40-100 ms, issue 16) shifted by what the clock
  /// mapping's nominal transport delay can be off (the lag is measured against it), at ±1.5σ.
  std::optional<double> prior_s = 0.060;
  double prior_sigma_s = 0.040;
  /// Random-walk drift of the lag: the encoders' lag is a fixed pipeline delay (DCM cycle and
  /// ALMemory's update), but the clock mapping it is measured against moves with the median of
  /// the transport delay; 0.1 ms/√s allows 1 ms over 100 s.
  double drift_s_per_sqrt_s = 0.0001;
  /// How long the residual of a window's delay fit stays correlated (the Newey-West bandwidth,
  /// header): half a period of the head's ~1 Hz swings, which covers a residual that follows
  /// the swing (sway, a mis-modelled speed) and the grid's oversampling of the raw samples.
  double residual_correlation_s = 0.5;
  /// Floor on a window's σ: the parabola's sub-step refinement on the 10 ms grid is good to a
  /// fiftieth of a step on smooth signals, not better.
  double min_sigma_s = 0.0002;
};

class EncoderLagEstimator {
 public:
  explicit EncoderLagEstimator(const LagOptions& options = {});
  /// Device orientation at its stamp (device clock), the clock offset in use (device - robot,
  /// ClockOffsetEstimator), and the base's yaw rate (rad/s, wheel odometry) then: the world
  /// frame is gravity-aligned, so the base turns about its z axis. Speeds are taken on the
  /// device's clock, so an offset estimate that still moves cannot distort them; the window is
  /// mapped to the robot clock with the newest offset.
  void AddDevice(double device_stamp, double clock_offset, const Eigen::Quaterniond& world_q_device,
                 double base_yaw_rate_rad_s);
  /// Head orientation relative to the foot (joint encoders alone), at robot time t.
  void AddEncoders(double robot_time, const Eigen::Quaterniond& foot_q_head);
  /// The lag (s) of the encoders behind the device: the filter's estimate (the prior until a
  /// window is measured); empty without a prior until the head has moved enough.
  std::optional<double> Lag() const { return lag_; }
  /// Its standard deviation (s) at robot time `now`; infinite when there is no estimate.
  double LagSigma(double now) const;
  /// Windows measured and accepted (0: the lag is the prior's).
  std::size_t Measurements() const { return measurements_; }
  double LastCorrelation() const { return correlation_; }

 private:
  /// (time, |angular speed|) at the midpoint between consecutive samples.
  using SpeedTrack = std::deque<std::pair<double, double>>;
  void MaybeUpdate(double now);
  /// Appends |ω - base_rate·z| (ω of q in the frame q is expressed in) between the last
  /// sample and this one.
  static void AddSpeed(SpeedTrack& track,
                       std::optional<std::pair<double, Eigen::Quaterniond>>& last, double t,
                       const Eigen::Quaterniond& q, double base_yaw_rate, double keep_s);
  LagOptions options_;
  SpeedTrack device_, encoders_;  ///< device_ on the device clock, encoders_ on the robot's
  double clock_offset_ = 0.0;
  std::optional<std::pair<double, Eigen::Quaterniond>> last_device_, last_encoders_;
  /// The filter: mean lag_, variance variance_ at time variance_time_ (robot clock).
  std::optional<double> lag_;
  double variance_ = INFINITY;
  double variance_time_ = -INFINITY;
  std::size_t measurements_ = 0;
  double correlation_ = 0.0;
  double last_update_ = -1e9;
  double last_window_end_ = -INFINITY;  ///< robot time the last accepted window ended
};

}  // namespace holonav::localization
