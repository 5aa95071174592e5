#include "calibration/hand_eye_streams.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numeric>
#include <sstream>

#include "common/correlation.h"
#include "geometry/rigid_transform.h"

namespace holonav::calibration {

using Eigen::Isometry3d;

namespace {

/// Index of the last sample with t <= time (streams are sorted); -1 before the first.
long Before(const PoseStream& s, double time) {
  const auto it = std::upper_bound(s.begin(), s.end(), time,
                                   [](double t, const StampedPose& p) { return t < p.t; });
  return static_cast<long>(it - s.begin()) - 1;
}

/// |angular speed| (rad/s) on a regular grid t0 + k / rate, by a central difference of span w.
std::vector<double> AngularSpeed(const PoseStream& s, double t0, std::size_t n, double rate,
                                 double w, double max_gap) {
  std::vector<double> speed(n, NAN);
  for (std::size_t k = 0; k < n; ++k) {
    const double t = t0 + k / rate;
    const auto a = PoseAt(s, t - 0.5 * w, max_gap);
    const auto b = PoseAt(s, t + 0.5 * w, max_gap);
    if (a && b) {
      speed[k] = geometry::AngleBetween(geometry::RotationOf(*a), geometry::RotationOf(*b)) / w;
    }
  }
  return speed;
}

struct PairSet {
  std::vector<MotionPair> pairs;
};

PairSet SelectPairs(const PoseStream& hand, const PoseStream& eye, double offset,
                    EyeConvention convention, const StreamCalibrationOptions& o) {
  // Samples: the hand at anchor_rate_hz, the eye interpolated at the same instants.
  struct Sample {
    Isometry3d hand, eye;
  };
  std::vector<Sample> samples;
  std::vector<double> times;
  const double step = 1.0 / o.anchor_rate_hz;
  for (double t = hand.front().t; t <= hand.back().t; t += step / 2.0) {  // pairs need finer ends
    const auto h = PoseAt(hand, t, o.max_interpolation_gap_s);
    auto e = PoseAt(eye, t + offset, o.max_interpolation_gap_s);
    if (!h || !e) continue;
    if (convention == EyeConvention::kTargetInEye) e = e->inverse(Eigen::Isometry);
    samples.push_back({*h, *e});
    times.push_back(t);
  }
  PairSet set;
  for (std::size_t i = 0; i < samples.size(); i += 2) {
    for (std::size_t j = i + 1; j < samples.size() && times[j] - times[i] <= o.max_pair_span_s;
         ++j) {
      MotionPair p;
      p.A = samples[i].hand.inverse(Eigen::Isometry) * samples[j].hand;
      const double angle = RotationAngle(p.A);
      if (angle < o.min_pair_rotation_rad) continue;
      p.B = samples[i].eye.inverse(Eigen::Isometry) * samples[j].eye;
      if (std::abs(angle - RotationAngle(p.B)) <= o.max_angle_mismatch_rad && angle < M_PI - 0.2) {
        p.kind = TransitionKind::kRotation;
        p.from = i;
        p.to = j;
        set.pairs.push_back(p);
      }
      break;  // the first sample far enough: short, well-timed motions
    }
  }
  if (set.pairs.size() > o.max_pairs) {  // thin out evenly
    std::vector<MotionPair> thinned;
    for (std::size_t k = 0; k < o.max_pairs; ++k) {
      thinned.push_back(set.pairs[k * set.pairs.size() / o.max_pairs]);
    }
    set.pairs = std::move(thinned);
  }
  return set;
}

/// The per-pair AX = XB rotation error of a solution (rad).
double PairRotationError(const MotionPair& p, const Isometry3d& X) {
  const Isometry3d E = (p.A * X).inverse(Eigen::Isometry) * (X * p.B);
  return RotationAngle(E);
}

struct Attempt {
  StreamCalibration result;
  double rotation_rms = INFINITY;
};

Attempt Solve(const PoseStream& hand, const PoseStream& eye, const TimeOffset& offset,
              EyeConvention convention, const StreamCalibrationOptions& o) {
  Attempt attempt;
  attempt.result.time_offset_s = offset.offset_s;
  attempt.result.correlation = offset.correlation;
  attempt.result.eye_convention = convention;
  PairSet set = SelectPairs(hand, eye, offset.offset_s, convention, o);
  CalibrationOutcome first = SolveTwoRotation(set.pairs, o.calibration);
  if (!first.ok()) {
    attempt.result.calibration = first;
    return attempt;
  }
  // Reject pairs far beyond the median residual, then solve again.
  std::vector<double> errors;
  for (const MotionPair& p : set.pairs)
    errors.push_back(PairRotationError(p, first.result->head_T_device));
  std::vector<double> sorted = errors;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  const double median = sorted[sorted.size() / 2];
  std::vector<MotionPair> kept;
  for (std::size_t i = 0; i < set.pairs.size(); ++i) {
    if (errors[i] <= o.outlier_factor * median) kept.push_back(set.pairs[i]);
  }
  attempt.result.pairs_rejected = set.pairs.size() - kept.size();
  attempt.result.pairs_used = kept.size();
  attempt.result.calibration = SolveTwoRotation(kept, o.calibration);
  if (attempt.result.calibration.ok()) {
    attempt.rotation_rms = attempt.result.calibration.result->residual_rms["rotation_rad"];
  }
  return attempt;
}

}  // namespace

std::optional<Isometry3d> PoseAt(const PoseStream& s, double t, double max_gap_s) {
  if (s.empty() || t < s.front().t || t > s.back().t) return std::nullopt;
  const long i = Before(s, t);
  if (i < 0) return std::nullopt;
  if (static_cast<std::size_t>(i) + 1 >= s.size()) return s.back().pose;
  const StampedPose& a = s[static_cast<std::size_t>(i)];
  const StampedPose& b = s[static_cast<std::size_t>(i) + 1];
  if (b.t - a.t > max_gap_s) return std::nullopt;
  return geometry::InterpolateStamped({a.t, a.pose}, {b.t, b.pose}, t);
}

Result<TimeOffset> EstimateTimeOffset(const PoseStream& hand, const PoseStream& eye,
                                      const StreamCalibrationOptions& o) {
  if (hand.size() < 10 || eye.size() < 10) return Error{"each stream needs at least 10 poses"};
  const double rate = o.speed_rate_hz;
  const double gap = o.max_interpolation_gap_s;
  // The hand on its own span; the eye on a span wide enough for every candidate offset.
  const double h0 = hand.front().t;
  const std::size_t nh = static_cast<std::size_t>((hand.back().t - h0) * rate);
  const double e0 = eye.front().t;
  const std::size_t ne = static_cast<std::size_t>((eye.back().t - e0) * rate);
  if (nh < 20 || ne < 20) return Error{"the streams are too short (under 0.4 s)"};
  const std::vector<double> wh = AngularSpeed(hand, h0, nh, rate, o.speed_window_s, gap);
  const std::vector<double> we = AngularSpeed(eye, e0, ne, rate, o.speed_window_s, gap);
  // eye index k' = k + lag  <=>  e0 + k'/rate = h0 + k/rate + offset
  //                          <=>  offset = (e0 - h0) + lag / rate.
  const double base = e0 - h0;
  const long lag_center = static_cast<long>(std::lround(-base * rate));
  const long lag_span = static_cast<long>(std::ceil(o.max_time_offset_s * rate));
  double best = -2.0;
  long best_lag = 0;
  std::vector<double> corr(2 * lag_span + 1, -2.0);
  const std::size_t min_overlap = std::max<std::size_t>(20, std::min(nh, ne) / 4);
  for (long d = -lag_span; d <= lag_span; ++d) {
    const auto c = LaggedCorrelation(wh, we, lag_center + d, min_overlap);
    if (!c) continue;
    corr[d + lag_span] = *c;
    if (*c > best) {
      best = *c;
      best_lag = d;
    }
  }
  if (best <= -2.0) {
    return Error{"the streams do not overlap in time within " +
                 std::to_string(o.max_time_offset_s) + " s (hand " +
                 std::to_string(hand.front().t) + "-" + std::to_string(hand.back().t) + " s, eye " +
                 std::to_string(eye.front().t) + "-" + std::to_string(eye.back().t) +
                 " s), or neither rotates"};
  }
  // Parabolic refinement around the peak.
  double sub = 0.0;
  const long i = best_lag + lag_span;
  if (i > 0 && i + 1 < static_cast<long>(corr.size()) && corr[i - 1] > -2.0 && corr[i + 1] > -2.0) {
    const double denom = corr[i - 1] - 2.0 * corr[i] + corr[i + 1];
    if (denom < 0.0) sub = 0.5 * (corr[i - 1] - corr[i + 1]) / denom;
  }
  return TimeOffset{base + (lag_center + best_lag + sub) / rate, best};
}

StreamCalibration CalibrateFromStreams(const PoseStream& hand, const PoseStream& eye,
                                       const StreamCalibrationOptions& options) {
  auto offset = EstimateTimeOffset(hand, eye, options);
  if (!offset) {
    StreamCalibration failed;
    failed.calibration = CalibrationOutcome::Failure(FailureKind::kInvalidInput, offset.error());
    return failed;
  }
  std::vector<EyeConvention> conventions;
  if (options.eye_convention == EyeConvention::kAuto) {
    conventions = {EyeConvention::kEyeInWorld, EyeConvention::kTargetInEye};
  } else {
    conventions = {options.eye_convention};
  }
  Attempt best;
  for (EyeConvention c : conventions) {
    Attempt attempt = Solve(hand, eye, *offset, c, options);
    if (!best.result.calibration.ok() && best.rotation_rms == INFINITY &&
        attempt.rotation_rms == INFINITY && best.result.calibration.message.empty()) {
      best = attempt;  // keep the first failure's message
    }
    if (attempt.rotation_rms < best.rotation_rms) best = attempt;
  }
  if (best.result.calibration.ok() && conventions.size() == 2) {
    best.result.calibration.result->warnings.push_back(
        std::string("eye poses read as ") +
        (best.result.eye_convention == EyeConvention::kTargetInEye ? "target in eye (inverted)"
                                                                   : "eye in world") +
        ": the other reading fits worse");
  }
  return best.result;
}

Result<PoseStreamFile> ReadPoseStreamCsv(const std::string& path) {
  std::ifstream in(path);
  if (!in) return Error{"cannot open " + path};
  PoseStreamFile file;
  std::string line;
  std::size_t number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.find_first_not_of(" \t\r") == std::string::npos || line[0] == '#') continue;
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream fields(line);
    double v[8];
    for (int k = 0; k < 8; ++k) {
      if (!(fields >> v[k]) || !std::isfinite(v[k])) {
        return Error{path + ":" + std::to_string(number) +
                     ": expected 8 finite numbers (t, x, y, z, qx, qy, qz, qw)"};
      }
    }
    const Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);
    if (std::abs(q.norm() - 1.0) > 1e-3) {
      return Error{path + ":" + std::to_string(number) + ": quaternion norm " +
                   std::to_string(q.norm()) + " is not 1"};
    }
    if (!file.poses.empty() && v[0] < file.poses.back().t) ++file.out_of_order;
    file.poses.push_back(
        {v[0], geometry::MakeTransform(Eigen::Vector3d(v[1], v[2], v[3]), q.normalized())});
  }
  std::stable_sort(file.poses.begin(), file.poses.end(),
                   [](const StampedPose& a, const StampedPose& b) { return a.t < b.t; });
  const std::size_t before = file.poses.size();
  file.poses.erase(
      std::unique(file.poses.begin(), file.poses.end(),
                  [](const StampedPose& a, const StampedPose& b) { return a.t == b.t; }),
      file.poses.end());
  file.repeated = before - file.poses.size();
  if (file.poses.size() < 2) return Error{path + ": fewer than 2 poses"};
  return file;
}

}  // namespace holonav::calibration
