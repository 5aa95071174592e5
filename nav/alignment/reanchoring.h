#pragma once
// Re-anchoring (method.md §4): far from its anchor the HoloLens' own frame drifts from the floor
// map (about 1 % of the distance travelled). When the device is farther than distance_m from
// the anchor in use, the part of the spatial mesh within local_radius_m of the device is aligned
// again, starting from the alignment in use; a result is accepted only when the alignment
// accepts it and the correction is within bounds, and the switch is blended linearly over
// blend_s (x, y, yaw), so the pose the local planner follows never jumps. A refused attempt is
// retried after retry_s; the previous alignment stays in force meanwhile.

#include <Eigen/Geometry>
#include <string>

#include "alignment/alignment.h"

namespace holonav::nav {

struct ReanchorOptions {
  double distance_m = 4.0;
  double local_radius_m = 5.0;
  double max_correction_m = 0.5;
  double max_correction_yaw_rad = 0.1;
  double blend_s = 2.0;
  double retry_s = 1.0;
  AlignmentOptions alignment = [] {
    AlignmentOptions o;
    o.search_radius_m = 0.6;  // drift is ~1 % of 4-5 m: a small window
    o.search_yaw_rad = 0.15;
    o.min_inlier_ratio = 0.6;
    return o;
  }();
};

class Reanchorer {
 public:
  Reanchorer(const ChamferField& field, const ReanchorOptions& options = {});

  /// The alignment in use from now on (e.g. the user's initial alignment), anchored where the
  /// device is (world frame).
  void SetAnchor(const Eigen::Isometry3d& map_T_world, const Eigen::Vector2d& anchor_in_world,
                 double now);

  struct Attempt {
    bool attempted = false;
    bool accepted = false;
    std::string reason;
    AlignmentResult alignment;
  };
  /// Every cycle: re-anchors when the device (world x, y) is beyond distance_m from the anchor.
  Attempt Update(double now, const Eigen::Vector2d& device_in_world,
                 const geometry::TriangleMesh& mesh, const Eigen::Vector4d& floor_plane);

  /// The map_T_world to use at `now` (blended during a switch).
  Eigen::Isometry3d MapTWorld(double now) const;
  Eigen::Vector2d AnchorInWorld() const { return anchor_; }
  int Switches() const { return switches_; }

 private:
  const ChamferField& field_;
  ReanchorOptions options_;
  Eigen::Vector3d from_ = Eigen::Vector3d::Zero(), to_ = Eigen::Vector3d::Zero();  ///< x, y, yaw
  double height_ = 0.0;  ///< map_T_world z
  double blend_start_ = -1e300;
  double next_attempt_ = -1e300;
  Eigen::Vector2d anchor_ = Eigen::Vector2d::Zero();
  int switches_ = 0;
};

}  // namespace holonav::nav
