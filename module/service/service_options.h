#pragma once
// The HoloNav service's options. Every default is what Pepper runs with; the config file
// (service_config.h, docs/config.md) may override each.

#include <Eigen/Geometry>
#include <string>

#include "alignment/alignment.h"
#include "alignment/reanchoring.h"
#include "behavior/calibration_motions.h"
#include "calibration/calibrate.h"
#include "common/result.h"
#include "costmap/costmap.h"
#include "dwa/dwa_controller.h"
#include "localization/localizer.h"
#include "service/navigator.h"

namespace holonav::service {

/// The mount before the first calibration: the paper's Table 1 mount rounded to 1 cm and
/// 0.05 rad, i.e. a CAD-level guess. Used only to check free space before a horizontal
/// calibration and to turn the user's alignment guess into map_T_world; navigation needs a
/// real calibration.
Eigen::Isometry3d NominalHeadTDevice();

struct ServiceOptions {
  std::string map_yaml;  ///< the floor map (map_server YAML); required
  std::string calibration_path =
      "holonav-calibration.json";  ///< loaded on start, written atomically
  Eigen::Isometry3d nominal_head_T_device = NominalHeadTDevice();

  /// Pepper's radius 0.25 m (dwa.robot_radius_m) plus 0.10 m of padding (Nav2's
  /// footprint_padding) for the planner: the costmap measures between cell centres and an
  /// obstacle fills its cell, so at willow's 0.10 m cells a robot in the first cell the costmap
  /// calls clear can be 0.14 m nearer the obstacle's edge than the radius says. The padding keeps
  /// planned paths where DWA's own check (the radius plus dwa.clearance_m, to the cells' squares)
  /// leaves room to follow them. Doorways of 0.7 m and more stay open at 0.10 m cells.
  /// Inflation 0.55 m.
  nav::CostmapOptions costmap = [] {
    nav::CostmapOptions o;
    o.inscribed_radius_m = 0.35;
    return o;
  }();
  double footprint_padding_m = 0.10;  ///< of costmap.inscribed_radius_m (the rest: the base)
  /// Pepper's speeds; the goal tolerances are tighter than DWA's 0.10 m / 0.10 rad defaults
  /// (0.05 m / 0.07 rad, as localized) so that with 3-6 cm / 0.5 deg of localization error
  /// the true pose ends within 0.10 m and 5 deg of the goal.
  nav::DwaOptions dwa = [] {
    nav::DwaOptions o;
    o.goal_tolerance_m = 0.05;
    o.goal_tolerance_rad = 0.07;
    return o;
  }();
  NavigatorOptions navigation;  ///< the live obstacle layer, replanning, waiting when blocked
  /// The base lasers not updating (or not answering) for this long: the robot slows to
  /// stalled_speed_mps; for sensor_stop_after_s: it stops and waits, the reason in the status.
  double sensor_slow_after_s = 0.5;  ///< 3 frames at 6.66 Hz
  double sensor_stop_after_s = 1.5;
  double stalled_speed_mps = 0.1;
  behavior::CalibrationMotionOptions motions;  ///< HeadYaw +-0.7, nod -0.35, spins, drives
  calibration::CalibrationOptions calibration;
  localization::LocalizerOptions localizer = [] {
    localization::LocalizerOptions o;
    o.tilt_pivot_in_foot = localization::kPepperHipPivotInFoot;
    // Stale after 9 missed poses at 60 Hz (the normal gap, latency jitter included, is under
    // 30 ms): the robot stops within 200 ms of the device going away.
    o.stale_after_s = 0.15;
    return o;
  }();
  nav::AlignmentOptions alignment;
  bool reanchoring = true;
  /// Re-anchor every 2.5 m (the re-anchoring issue's 4 m leaves 7-9 cm of drift between
  /// anchors; the demo's 10 cm bound along a route needs margin: docs/benchmarks.md).
  nav::ReanchorOptions reanchor = [] {
    nav::ReanchorOptions o;
    o.distance_m = 2.5;
    return o;
  }();

  double robot_sample_period_s = 0.01;  ///< encoders and odometry into the localizer (100 Hz)
  double device_timeout_s = 1.0;        ///< no pose for this long: the device is not connected
  double resume_timeout_s = 30.0;       ///< a navigation paused (lost) this long is abandoned
  double status_period_s = 1.0;         ///< status listeners hear at least this often
  /// Horizontal calibration: free space needed beyond the robot's radius around the spins and
  /// along the drives.
  double calibration_clearance_m = 0.10;
  /// The page's address for the tablet (ServiceHost shows it with the operator key once the
  /// servers listen); empty: http://198.18.0.1:<http.port>/.
  std::string web_url;
  Status Validate() const;
};

}  // namespace holonav::service
