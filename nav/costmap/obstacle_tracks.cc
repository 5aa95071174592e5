#include "costmap/obstacle_tracks.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace holonav::nav {

Status ObstacleTrackOptions::Validate() const {
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!positive(cluster_m)) return Status::Failure("tracks cluster_m must be > 0");
  if (!positive(gate_m)) return Status::Failure("tracks gate_m must be > 0");
  if (!positive(max_speed_mps)) return Status::Failure("tracks max_speed_mps must be > 0");
  if (!(std::isfinite(min_speed_mps) && min_speed_mps >= 0.0 && min_speed_mps < max_speed_mps))
    return Status::Failure("tracks min_speed_mps must be in [0, max_speed_mps)");
  if (!(std::isfinite(predict_s) && predict_s >= 0.0 && predict_s <= 10.0))
    return Status::Failure("tracks predict_s must be in [0, 10] s");
  if (!(positive(forget_s) && forget_s >= predict_s))
    return Status::Failure("tracks forget_s must be >= predict_s");
  if (!(std::isfinite(body_radius_m) && body_radius_m >= 0.0 && body_radius_m <= 1.0))
    return Status::Failure("tracks body_radius_m must be in [0, 1] m");
  if (!positive(max_blob_m)) return Status::Failure("tracks max_blob_m must be > 0");
  if (min_frames < 1) return Status::Failure("tracks min_frames must be >= 1");
  return Status::Ok();
}

ObstacleTracks::ObstacleTracks(const ObstacleTrackOptions& options) : options_(options) {}

Eigen::Vector2d ObstacleTracks::Predicted(const Track& track, double now_s) const {
  if (!Moving(track)) return track.position;
  return track.position +
         track.velocity * std::clamp(now_s - track.seen_s, 0.0, options_.predict_s);
}

void ObstacleTracks::Update(const std::vector<Eigen::Vector2d>& returns, double now_s,
                            const InView& in_view) {
  last_frame_s_ = now_s;
  // Blobs: returns chained by cluster_m (single linkage), each its points' centre.
  std::vector<Eigen::Vector2d> blobs;
  {
    std::vector<int> blob_of(returns.size(), -1);
    for (std::size_t i = 0; i < returns.size(); ++i) {
      if (blob_of[i] >= 0 || !returns[i].allFinite()) continue;
      blob_of[i] = static_cast<int>(blobs.size());
      Eigen::Vector2d sum = Eigen::Vector2d::Zero();
      Eigen::Vector2d lo = returns[i], hi = returns[i];
      int count = 0;
      std::vector<std::size_t> open{i};
      while (!open.empty()) {
        const std::size_t k = open.back();
        open.pop_back();
        sum += returns[k];
        lo = lo.cwiseMin(returns[k]);
        hi = hi.cwiseMax(returns[k]);
        ++count;
        for (std::size_t j = 0; j < returns.size(); ++j) {
          if (blob_of[j] < 0 && returns[j].allFinite() &&
              (returns[j] - returns[k]).norm() <= options_.cluster_m) {
            blob_of[j] = blob_of[i];
            open.push_back(j);
          }
        }
      }
      if ((hi - lo).norm() <= options_.max_blob_m) blobs.push_back(sum / count);
    }
  }
  // Each track takes the nearest free blob within its gate, nearest pairs first.
  struct Pair {
    double distance;
    std::size_t track, blob;
  };
  std::vector<Pair> pairs;
  for (std::size_t t = 0; t < tracks_.size(); ++t) {
    const Eigen::Vector2d at = Predicted(tracks_[t], now_s);
    const double dt = std::max(0.0, now_s - tracks_[t].seen_s);
    const double gate = options_.gate_m + options_.max_speed_mps * std::min(dt, 1.0);
    for (std::size_t b = 0; b < blobs.size(); ++b) {
      const double d = (blobs[b] - at).norm();
      if (d <= gate) pairs.push_back({d, t, b});
    }
  }
  std::sort(pairs.begin(), pairs.end(),
            [](const Pair& a, const Pair& b) { return a.distance < b.distance; });
  std::vector<char> track_done(tracks_.size(), 0), blob_done(blobs.size(), 0);
  for (const Pair& p : pairs) {
    if (track_done[p.track] || blob_done[p.blob]) continue;
    track_done[p.track] = blob_done[p.blob] = 1;
    Track& track = tracks_[p.track];
    const double dt = now_s - track.seen_s;
    if (dt > 1e-3) {
      Eigen::Vector2d v = (blobs[p.blob] - track.position) / dt;
      if (v.norm() > options_.max_speed_mps) v *= options_.max_speed_mps / v.norm();
      // Smoothed: a blob's centre jitters as the view of the body changes.
      track.velocity = track.frames > 1 && dt < 1.0 ? 0.5 * (track.velocity + v) : v;
    }
    track.position = blobs[p.blob];
    track.seen_s = now_s;
    ++track.frames;
    if (Moving(track)) track.moved_s = now_s;
  }
  // Unseen tracks: dropped when the lasers see all of where they may be and nothing there, or
  // when forgotten.
  std::vector<Track> kept;
  for (std::size_t t = 0; t < tracks_.size(); ++t) {
    const Track& track = tracks_[t];
    if (track_done[t]) {
      kept.push_back(track);
      continue;
    }
    if (now_s - track.seen_s > options_.forget_s) continue;
    // All of it: the line from where it was to where it may be now, and the body round both
    // ends (one at the edge of a field is partly in the gap beside it).
    const Eigen::Vector2d to = Predicted(track, now_s);
    std::vector<Eigen::Vector2d> extent;
    const int n = 1 + static_cast<int>(std::ceil((to - track.position).norm() / 0.2));
    for (int k = 0; k <= n; ++k)
      extent.push_back(track.position + (to - track.position) * (static_cast<double>(k) / n));
    for (int j = 0; j < 8; ++j) {
      const Eigen::Vector2d ring =
          options_.body_radius_m * Eigen::Vector2d(std::cos(j * M_PI / 4), std::sin(j * M_PI / 4));
      extent.push_back(track.position + ring);
      extent.push_back(to + ring);
    }
    if (!std::all_of(extent.begin(), extent.end(), in_view)) kept.push_back(track);
  }
  tracks_ = std::move(kept);
  for (std::size_t b = 0; b < blobs.size(); ++b) {
    if (blob_done[b]) continue;
    Track track;
    track.position = blobs[b];
    track.seen_s = now_s;
    tracks_.push_back(track);
  }
}

void ObstacleTracks::AddCapsule(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                                std::vector<Eigen::Vector2d>& points) const {
  const int n = 1 + static_cast<int>(std::ceil((b - a).norm() / 0.1));
  const double r = options_.body_radius_m;
  for (int k = 0; k <= n; ++k) {
    const Eigen::Vector2d c = a + (b - a) * (static_cast<double>(k) / n);
    points.push_back(c);
    if (r <= 0.0) continue;
    for (int j = 0; j < 8; ++j) {
      const double angle = j * M_PI / 4.0;
      points.push_back(c + r * Eigen::Vector2d(std::cos(angle), std::sin(angle)));
    }
  }
}

std::vector<Eigen::Vector2d> ObstacleTracks::Phantoms(double now_s, Which which) const {
  std::vector<Eigen::Vector2d> points;
  for (const Track& track : tracks_) {
    const bool seen = track.seen_s >= last_frame_s_;
    if ((which == Which::kSeen && !seen) || (which == Which::kUnseen && seen)) continue;
    AddCapsule(track.position, Predicted(track, now_s), points);
  }
  return points;
}

bool ObstacleTracks::MovedNear(const Eigen::Vector2d& p, double radius_m, double since_s) const {
  return std::any_of(tracks_.begin(), tracks_.end(), [&](const Track& track) {
    return track.moved_s >= since_s && (track.position - p).norm() <= radius_m;
  });
}

}  // namespace holonav::nav
