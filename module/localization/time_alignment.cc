#include "localization/time_alignment.h"

#include <algorithm>
#include <cmath>

#include "common/correlation.h"
#include "geometry/rigid_transform.h"

namespace holonav::localization {

using Eigen::Quaterniond;

void ClockOffsetEstimator::Add(double device_stamp, double received_robot) {
  samples_.emplace_back(received_robot, device_stamp - received_robot);
  while (!samples_.empty() && samples_.front().first < received_robot - options_.window_s)
    samples_.pop_front();
  if (samples_.size() < options_.min_samples) return;
  if (samples_.size() >= 60 && received_robot - last_refresh_ < options_.refresh_s) return;
  last_refresh_ = received_robot;
  scratch_.clear();
  for (const auto& [unused, v] : samples_) scratch_.push_back(v);
  std::nth_element(scratch_.begin(), scratch_.begin() + scratch_.size() / 2, scratch_.end());
  // stamp - received = offset - latency  =>  offset = median + nominal latency.
  offset_ = scratch_[scratch_.size() / 2] + options_.transport_latency_s;
}

namespace {

/// Linear interpolation of a (time, value) track at t; NaN outside. `hint` walks forward.
double ValueAt(const std::deque<std::pair<double, double>>& track, double t, std::size_t& hint) {
  if (track.empty() || t < track.front().first || t > track.back().first) return NAN;
  while (hint + 1 < track.size() && track[hint + 1].first < t) ++hint;
  if (hint + 1 >= track.size()) return track.back().second;
  const auto& [t0, v0] = track[hint];
  const auto& [t1, v1] = track[hint + 1];
  return t1 > t0 ? v0 + (v1 - v0) * (t - t0) / (t1 - t0) : v0;
}

}  // namespace

EncoderLagEstimator::EncoderLagEstimator(const LagOptions& options) : options_(options) {
  if (options_.prior_s) {
    lag_ = *options_.prior_s;
    variance_ = options_.prior_sigma_s * options_.prior_sigma_s;
  }
}

double EncoderLagEstimator::LagSigma(double now) const {
  if (!lag_ || !std::isfinite(variance_)) return INFINITY;
  // Before the first sample the prior's variance holds; after, the drift adds up.
  const double elapsed = std::isfinite(variance_time_) ? std::max(0.0, now - variance_time_) : 0.0;
  return std::sqrt(variance_ + options_.drift_s_per_sqrt_s * options_.drift_s_per_sqrt_s * elapsed);
}

void EncoderLagEstimator::AddSpeed(SpeedTrack& track,
                                   std::optional<std::pair<double, Quaterniond>>& last, double t,
                                   const Quaterniond& q, double base_yaw_rate, double keep_s) {
  if (last && t <= last->first) return;  // out of order or repeated: ignored
  if (last && t - last->first < 0.2) {
    const double dt = t - last->first;
    // q = last · exp([ω_body]× dt): ω_body in the moving frame, last·ω_body in the fixed one.
    const Eigen::Vector3d w_fixed =
        last->second * (geometry::ToRotationVector(last->second.conjugate() * q) / dt);
    track.emplace_back(0.5 * (t + last->first),
                       (w_fixed - base_yaw_rate * Eigen::Vector3d::UnitZ()).norm());
    while (!track.empty() && track.front().first < t - keep_s) track.pop_front();
  }
  last = std::make_pair(t, q);
}

void EncoderLagEstimator::AddDevice(double device_stamp, double clock_offset,
                                    const Quaterniond& world_q_device, double base_yaw_rate_rad_s) {
  AddSpeed(device_, last_device_, device_stamp, world_q_device, base_yaw_rate_rad_s,
           options_.window_s + options_.max_lag_s - options_.min_lag_s + 1.0);
  clock_offset_ = clock_offset;
  MaybeUpdate(device_stamp - clock_offset);
}

void EncoderLagEstimator::AddEncoders(double robot_time, const Quaterniond& foot_q_head) {
  AddSpeed(encoders_, last_encoders_, robot_time, foot_q_head, 0.0,
           options_.window_s + options_.max_lag_s - options_.min_lag_s + 1.0);
}

void EncoderLagEstimator::MaybeUpdate(double now) {
  if (now - last_update_ < options_.update_every_s) return;
  if (device_.empty() || encoders_.empty()) return;
  const double dt = 1.0 / options_.rate_hz;
  // The device window ends max_lag before the newest encoder speed, so that every candidate
  // lag finds encoder data at its end; at its start a negative candidate may lack up to -min_lag
  // of it on the first window (the correlation skips what is missing).
  // The device's speeds are on its clock; the window is on the robot's (today's offset).
  const double offset = clock_offset_;
  const double t_end =
      std::min(device_.back().first - offset, encoders_.back().first - options_.max_lag_s);
  const double t_begin = t_end - options_.window_s;
  if (t_begin < std::max(device_.front().first - offset, encoders_.front().first)) return;
  last_update_ = now;  // an attempt on a full window (a too-early one retries at once)
  // Candidate k is the lag min_lag + k dt: y[0] is the encoders at t_begin + min_lag.
  const int first_lag = static_cast<int>(std::round(options_.min_lag_s * options_.rate_hz));
  const int lags = static_cast<int>(std::round(options_.max_lag_s * options_.rate_hz)) - first_lag;
  const std::size_t n = static_cast<std::size_t>(options_.window_s * options_.rate_hz);
  std::vector<double> x(n), y(n + lags);
  std::size_t hint = 0;
  double mean_square = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    x[i] = ValueAt(device_, t_begin + offset + i * dt, hint);
    mean_square += std::isnan(x[i]) ? 0.0 : x[i] * x[i];
  }
  if (std::sqrt(mean_square / n) < options_.min_speed_rad_s) return;  // the head is too still
  hint = 0;
  for (std::size_t i = 0; i < y.size(); ++i)
    y[i] = ValueAt(encoders_, t_begin + (first_lag + static_cast<double>(i)) * dt, hint);
  std::vector<double> correlation(lags + 1, -2.0);
  int best = -1;
  for (int k = 0; k <= lags; ++k) {
    const auto c = LaggedCorrelation(x, y, k, 20);  // x[i] against y[i + k]
    if (!c) continue;
    correlation[k] = *c;
    if (best < 0 || correlation[k] > correlation[best]) best = k;
  }
  if (best < 0 || correlation[best] < options_.min_correlation) return;
  double sub = 0.0;
  if (best > 0 && best < lags && correlation[best - 1] > -2.0 && correlation[best + 1] > -2.0) {
    const double denom = correlation[best - 1] - 2.0 * correlation[best] + correlation[best + 1];
    if (denom < 0.0) sub = 0.5 * (correlation[best - 1] - correlation[best + 1]) / denom;
  }
  const double lag = (first_lag + best + sub) * dt;
  correlation_ = correlation[best];

  // The window's standard error (header): fit e = a·d + b at the lag, then the residual's
  // variance over the slope energy of the scaled encoder signal.
  const double shift = (best + sub);  // in grid steps
  auto encoder_at = [&](double i) {   // y at fractional grid index i (linear)
    const double f = std::floor(i);
    const std::size_t k = static_cast<std::size_t>(f);
    if (k + 1 >= y.size()) return static_cast<double>(NAN);
    return y[k] + (y[k + 1] - y[k]) * (i - f);
  };
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  std::size_t m = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double e = encoder_at(i + shift);
    if (std::isnan(x[i]) || std::isnan(e)) continue;
    sx += x[i], sy += e, sxx += x[i] * x[i], sxy += x[i] * e, ++m;
  }
  const double var_x = sxx - sx * sx / m;
  if (m < 20 || var_x <= 1e-12) return;
  const double a = (sxy - sx * sy / m) / var_x, b = (sy - a * sx) / m;
  // The slope over ±kSlope grid steps (50 ms): the signals are noisy speeds, and differences
  // of neighbouring samples would count their noise as slope (and shrink σ).
  constexpr std::size_t kSlope = 5;
  double residual2 = 0, slope2 = 0;
  std::size_t used = 0;
  std::vector<double> score(n, 0.0);  ///< slope x residual: the delay's score, per grid step
  for (std::size_t i = kSlope; i + kSlope < n; ++i) {
    const double e = encoder_at(i + shift);
    if (std::isnan(x[i]) || std::isnan(x[i - kSlope]) || std::isnan(x[i + kSlope]) || std::isnan(e))
      continue;
    const double r = e - a * x[i] - b;
    const double slope = a * (x[i + kSlope] - x[i - kSlope]) / (2.0 * kSlope * dt);
    residual2 += r * r, slope2 += slope * slope, ++used;
    score[i] = slope * r;
  }
  if (used < 20 || slope2 <= 0.0) return;
  // Raw samples in the window: the sparser of the two streams.
  auto count_in = [&](const SpeedTrack& track, double begin, double end) {
    std::size_t c = 0;
    for (const auto& [t, v] : track) c += (t >= begin && t <= end) ? 1 : 0;
    return c;
  };
  const std::size_t raw = std::min(count_in(device_, t_begin + offset, t_end + offset),
                                   count_in(encoders_, t_begin + lag, t_end + lag));
  const double oversampling =
      std::max(1.0, static_cast<double>(used) / std::max<std::size_t>(raw, 1));
  const double white_sigma = std::sqrt(residual2 / (used - 2) / slope2 * oversampling);
  // The same with the residual's own correlation (header: Newey-West, Bartlett weights).
  const int bandwidth = static_cast<int>(std::lround(options_.residual_correlation_s / dt));
  double long_run = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    if (score[i] == 0.0) continue;
    long_run += score[i] * score[i];
    for (int k = 1; k <= bandwidth && i + k < n; ++k)
      long_run += 2.0 * (1.0 - k / (bandwidth + 1.0)) * score[i] * score[i + k];
  }
  const double correlated_sigma = std::sqrt(std::max(0.0, long_run)) / slope2;
  const double sigma = std::max({options_.min_sigma_s, white_sigma, correlated_sigma});

  // The Kalman filter (header): predict to now, gate, update.
  // Only what came since the last accepted window is new (the header): the first window counts
  // whole, a later one for its new span.
  const double new_span =
      std::clamp(t_end - last_window_end_, 0.1 * options_.window_s, options_.window_s);
  const double measured_variance = sigma * sigma * options_.window_s / new_span;
  const double predicted = LagSigma(now) * LagSigma(now);
  if (lag_ && std::isfinite(predicted) && measurements_ > 0 &&
      std::abs(lag - *lag_) > 4.0 * std::sqrt(predicted + measured_variance)) {
    return;  // an outlier against what earlier windows measured
  }
  if (!lag_ || !std::isfinite(predicted)) {
    lag_ = lag;
    variance_ = measured_variance;
  } else {
    const double gain = predicted / (predicted + measured_variance);
    lag_ = *lag_ + gain * (lag - *lag_);
    variance_ = (1.0 - gain) * predicted;
  }
  variance_time_ = now;
  last_window_end_ = t_end;
  ++measurements_;
}

}  // namespace holonav::localization
