#pragma once
// Re-anchoring (method.md §4): far from its anchor the HoloLens' own frame drifts from the floor
// map (about 1 % of the distance travelled). When the device is farther than distance_m from
// the anchor in use, the part of the spatial mesh within local_radius_m of the device is aligned
// again, starting from the alignment in use; a result is accepted only when the alignment
// accepts it and the correction is one the drift since the anchor can explain (a bigger one is a
// wrong match: people or furniture in the mesh, a corridor that repeats itself), and the switch
// is blended linearly over
// blend_s (x, y, yaw), so the pose the local planner follows never jumps. A refused attempt is
// retried after retry_s; the previous alignment stays in force meanwhile.

#include <Eigen/Geometry>
#include <string>

#include "alignment/alignment.h"

namespace holonav::nav {

struct ReanchorOptions {
  double distance_m = 4.0;
  double local_radius_m = 5.0;
  /// The correction (at the device) may be at most max_correction_base_m + max_drift_per_m x
  /// the device's distance from the anchor, and its yaw max_correction_base_yaw_rad +
  /// max_yaw_drift_per_m x that distance; never more than max_correction_m /
  /// max_correction_yaw_rad. The bases are the anchor's own alignment error; the rates are 5x
  /// the HoloLens' nominal drift of about 1 % of the distance travelled (the simulator's model:
  /// 1 % and 0.1 deg per sqrt(m), docs/simulation.md), so that a device drifting more than its
  /// specification is still followed. The distance is the straight one: a route that turned
  /// travelled more, which only leaves more drift unexplained. At 2.5 m: 0.175 m and 2.6 deg.
  /// (With the 0.5 m / 0.1 rad caps alone, a demo run among people had `ok` poses 0.48 m off
  /// the truth, where the rest stayed within 0.12 m; a wrong re-anchoring is what could move the
  /// pose that far while it stayed `ok`.)
  double max_correction_base_m = 0.05;
  double max_drift_per_m = 0.05;
  double max_correction_base_yaw_rad = 0.02;
  double max_yaw_drift_per_m = 0.01;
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
