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

void EncoderLagEstimator::AddSpeed(SpeedTrack& track,
                                   std::optional<std::pair<double, Quaterniond>>& last, double t,
                                   const Quaterniond& q, double keep_s) {
  if (last && t <= last->first) return;  // out of order or repeated: ignored
  if (last && t - last->first < 0.2) {
    const double dt = t - last->first;
    track.emplace_back(0.5 * (t + last->first), geometry::AngleBetween(last->second, q) / dt);
    while (!track.empty() && track.front().first < t - keep_s) track.pop_front();
  }
  last = std::make_pair(t, q);
}

void EncoderLagEstimator::AddDevice(double robot_time, const Quaterniond& world_q_device) {
  AddSpeed(device_, last_device_, robot_time, world_q_device,
           options_.window_s + options_.max_lag_s + 1.0);
  MaybeUpdate(robot_time);
}

void EncoderLagEstimator::AddEncoders(double robot_time, const Quaterniond& odom_q_head) {
  AddSpeed(encoders_, last_encoders_, robot_time, odom_q_head,
           options_.window_s + options_.max_lag_s + 1.0);
}

void EncoderLagEstimator::MaybeUpdate(double now) {
  if (now - last_update_ < options_.update_every_s) return;
  if (device_.empty() || encoders_.empty()) return;
  const double dt = 1.0 / options_.rate_hz;
  // The device window ends max_lag before the newest encoder speed, so that every candidate
  // lag finds encoder data.
  const double t_end = std::min(device_.back().first, encoders_.back().first - options_.max_lag_s);
  const double t_begin = t_end - options_.window_s;
  if (t_begin < std::max(device_.front().first, encoders_.front().first)) return;
  last_update_ = now;  // an attempt on a full window (a too-early one retries at once)
  const int lags = static_cast<int>(std::round(options_.max_lag_s * options_.rate_hz));
  const std::size_t n = static_cast<std::size_t>(options_.window_s * options_.rate_hz);
  std::vector<double> x(n), y(n + lags);
  std::size_t hint = 0;
  double mean_square = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    x[i] = ValueAt(device_, t_begin + i * dt, hint);
    mean_square += std::isnan(x[i]) ? 0.0 : x[i] * x[i];
  }
  if (std::sqrt(mean_square / n) < options_.min_speed_rad_s) return;  // the head is too still
  hint = 0;
  for (std::size_t i = 0; i < y.size(); ++i) y[i] = ValueAt(encoders_, t_begin + i * dt, hint);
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
  const double lag = (best + sub) * dt;
  correlation_ = correlation[best];
  lag_ = lag_ ? (1.0 - options_.smoothing) * *lag_ + options_.smoothing * lag : lag;
}

}  // namespace holonav::localization
