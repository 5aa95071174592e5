#include "alignment/reanchoring.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "geometry/rigid_transform.h"

namespace holonav::nav {

using Eigen::Isometry3d;
using Eigen::Vector2d;
using Eigen::Vector3d;

Reanchorer::Reanchorer(const ChamferField& field, const ReanchorOptions& options)
    : field_(field), options_(options) {}

void Reanchorer::SetAnchor(const Isometry3d& map_T_world, const Eigen::Vector2d& anchor_in_world,
                           double now) {
  from_ = to_ = geometry::ToPlanar(map_T_world);
  height_ = map_T_world.translation().z();
  anchor_ = anchor_in_world;
  blend_start_ = now - options_.blend_s;
  next_attempt_ = now;
}

Isometry3d Reanchorer::MapTWorld(double now) const {
  const double s =
      options_.blend_s > 0 ? std::clamp((now - blend_start_) / options_.blend_s, 0.0, 1.0) : 1.0;
  const double yaw = from_.z() + s * std::remainder(to_.z() - from_.z(), 2.0 * M_PI);
  Isometry3d map_T_world = Isometry3d::Identity();
  map_T_world.linear() = Eigen::AngleAxisd(yaw, Vector3d::UnitZ()).toRotationMatrix();
  map_T_world.translation() = Vector3d(from_.x() + s * (to_.x() - from_.x()),
                                       from_.y() + s * (to_.y() - from_.y()), height_);
  return map_T_world;
}

Reanchorer::Attempt Reanchorer::Update(double now, const Eigen::Vector2d& device,
                                       const geometry::TriangleMesh& mesh,
                                       const Eigen::Vector4d& floor_plane) {
  Attempt attempt;
  if ((device - anchor_).norm() <= options_.distance_m || now < next_attempt_) return attempt;
  attempt.attempted = true;
  next_attempt_ = now + options_.retry_s;
  AlignmentOptions o = options_.alignment;
  o.local_radius_m = options_.local_radius_m;
  o.local_centre_in_world = device;
  o.pivot_in_world = device;
  const Isometry3d current = MapTWorld(now);
  const Vector3d guess = geometry::ToPlanar(current);
  attempt.alignment = Align(mesh, floor_plane, field_, guess, o);
  if (!attempt.alignment.accepted) {
    attempt.reason = "re-anchoring refused: " + attempt.alignment.reason;
    return attempt;
  }
  const Vector3d result(attempt.alignment.x, attempt.alignment.y, attempt.alignment.yaw);
  // How far the correction moves the device on the map (not the world origin, which may be
  // tens of metres away and swings with any yaw correction).
  auto on_map = [&device](const Vector3d& map_T_world) {
    return Vector2d(map_T_world.head<2>() + Eigen::Rotation2Dd(map_T_world.z()) * device);
  };
  const double moved = (on_map(result) - on_map(guess)).norm();
  const double turned = std::abs(std::remainder(result.z() - guess.z(), 2.0 * M_PI));
  const double away = (device - anchor_).norm();
  const double max_moved = std::min(
      options_.max_correction_m, options_.max_correction_base_m + options_.max_drift_per_m * away);
  const double max_turned =
      std::min(options_.max_correction_yaw_rad,
               options_.max_correction_base_yaw_rad + options_.max_yaw_drift_per_m * away);
  if (moved > max_moved || turned > max_turned) {
    std::ostringstream why;
    why.precision(2);
    why << std::fixed << "re-anchoring refused: the correction (" << moved << " m, "
        << turned * 180 / M_PI << " deg) is more than drift over " << away << " m explains ("
        << max_moved << " m, " << max_turned * 180 / M_PI << " deg)";
    attempt.reason = why.str();
    return attempt;
  }
  from_ = guess;
  to_ = result;
  blend_start_ = now;
  anchor_ = device;
  ++switches_;
  attempt.accepted = true;
  return attempt;
}

}  // namespace holonav::nav
