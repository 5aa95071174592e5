#include "support/willow_drive.h"

#include <cmath>
#include <map>
#include <optional>

#include "alignment/alignment.h"
#include "alignment/reanchoring.h"
#include "behavior/calibration_motions.h"
#include "calibration/calibrate.h"
#include "costmap/costmap.h"
#include "dwa/dwa_controller.h"
#include "geometry/rigid_transform.h"
#include "localization/localizer.h"
#include "map/map_io.h"
#include "planning/grid_planner.h"
#include "sdk/sim/sim_world.h"
#include "sdk/sim/spatial_mesh.h"

namespace holonav::testing {

using Eigen::Isometry3d;
using Eigen::Vector2d;
using Eigen::Vector3d;

DriveReport DriveWillowRoute(bool reanchoring, std::uint64_t seed, const std::string& shared_data) {
  DriveReport report;
  auto grid = nav::LoadMapServerMap(shared_data + "/maps/willow-2010-02-18-0.10.yaml");
  if (!grid) {
    report.failure = grid.error();
    return report;
  }
  const nav::Costmap costmap(*grid, nav::CostmapOptions{});
  const nav::ChamferField field(*grid);
  // Down the long corridor, into the room, and back up the corridor: ~59 m.
  const std::vector<Vector2d> route = {{40.0, 45.0}, {33.0, 29.0}, {25.0, 18.0}, {33.0, 29.0}};

  sim::SimWorldOptions options;
  options.SetSeed(seed);
  options.pepper.initial_map_pose = Vector3d(route[0].x(), route[0].y(), -2.0);
  options.pepper.is_occupied = [&grid](double x, double y) {
    const auto c = grid->CellAt(x, y);
    return !c || grid->At(*c) != nav::kFree;
  };
  options.hololens.map_T_world_planar = Vector3d(1.0, 2.0, 0.3);
  options.mesh.changes = sim::ChangedSite();  // the default, said here since it matters
  sim::SimWorld world(options);
  world.pepper.wakeUp();
  const Isometry3d map_T_world_true = world.hololens.Options().MapTWorld();
  const geometry::TriangleMesh mesh =
      sim::MakeSpatialMesh(*grid, map_T_world_true.inverse(Eigen::Isometry), options.mesh);
  const Eigen::Vector4d floor(0.0, 0.0, 1.0, world.hololens.Options().world_origin_height_m);

  // The mount, as the calibration behavior measures it on this robot.
  behavior::CalibrationMotions motions(world.pepper, world.clock, world.feed, {});
  const auto log = motions.RunTwoRotation(nullptr, nullptr);
  if (!log) {
    report.failure = "calibration motions: " + log.error();
    return report;
  }
  const calibration::CalibrationOutcome calibrated =
      calibration::Calibrate(*log, calibration::Method::kTwoRotation);
  if (!calibrated.ok()) {
    report.failure = "calibration: " + calibrated.message;
    return report;
  }
  const Isometry3d head_T_device = calibrated.result->head_T_device;
  const Isometry3d& true_mount = world.hololens.Options().head_T_device;
  report.mount_error_mm = 1000.0 * (head_T_device.translation() - true_mount.translation()).norm();
  report.mount_error_mrad = 1000.0 * geometry::AngleBetween(geometry::RotationOf(head_T_device),
                                                            geometry::RotationOf(true_mount));

  // Initial alignment from a person's guess at the device, about its reported position.
  const auto reading = world.feed.Latest();
  if (!reading) {
    report.failure = "no device pose after calibration";
    return report;
  }
  const Vector2d start_device = reading->world_T_device.translation().head<2>();
  const Vector3d truth = options.hololens.map_T_world_planar;
  const Vector2d device_in_map =
      Vector2d(truth.x(), truth.y()) + Eigen::Rotation2Dd(truth.z()) * start_device;
  const double guess_yaw = truth.z() + 12.0 * M_PI / 180.0;
  const Vector2d guess_t =
      device_in_map + Vector2d(0.4, -0.45) - Eigen::Rotation2Dd(guess_yaw) * start_device;
  nav::AlignmentOptions align_options;
  align_options.pivot_in_world = start_device;
  align_options.local_radius_m = 8.0;
  align_options.local_centre_in_world = start_device;
  const nav::AlignmentResult initial =
      nav::Align(mesh, floor, field, Vector3d(guess_t.x(), guess_t.y(), guess_yaw), align_options);
  if (!initial.accepted) {
    report.failure = "initial alignment refused: " + initial.reason;
    return report;
  }
  report.initial_alignment_error_m =
      (Vector2d(initial.x, initial.y) + Eigen::Rotation2Dd(initial.yaw) * start_device -
       device_in_map)
          .norm();
  localization::LocalizerOptions localizer_options;
  localizer_options.tilt_pivot_in_foot = localization::kPepperHipPivotInFoot;
  localization::Localizer localizer(head_T_device, localizer_options);
  nav::Reanchorer reanchorer(field);
  reanchorer.SetAnchor(initial.map_T_world, start_device, 0.0);
  localizer.SetMapTWorld(initial.map_T_world, Vector3d(start_device.x(), start_device.y(), 0.0));

  std::map<double, Isometry3d> truth_at;  // device stamp -> true map_T_foot
  Vector2d latest_device = start_device;
  world.hololens.SetListener([&](const sim::DeviceMeasurement& m) {
    truth_at[m.sample.stamp] = m.true_map_T_foot;
    latest_device = m.sample.world_T_device.translation().head<2>();
    localizer.AddDeviceSample(m.sample);
  });
  double next_robot = 0.0;
  world.pepper.AddStepListener([&](double now) {
    if (now + 1e-9 < next_robot) return;
    next_robot = now + 0.01;
    localizer.AddRobotSample({now, world.pepper.MeasuredHeadTFoot(), world.pepper.OdomTFoot()});
  });

  nav::GridPlanner planner(costmap);
  nav::DwaController dwa(costmap);
  auto true_pose = [&] { return geometry::ToPlanar(world.pepper.TrueMapTFoot()); };
  // The robot steers on what it believes: the latest ok localized pose.
  std::optional<Vector3d> localized;
  auto believed_pose = [&] { return *localized; };
  for (int wait = 0; wait < 500 && !localized; ++wait) {
    world.pepper.Advance(0.02);
    for (const auto& pose : localizer.TakeReady()) {
      if (pose.state == localization::LocalizationState::kOk)
        localized = geometry::ToPlanar(pose.map_T_foot);
    }
  }
  if (!localized) {
    report.failure = "no ok localized pose before the drive";
    return report;
  }
  double sum_sq = 0.0;
  std::size_t count = 0;
  Vector2d last_position = true_pose().head<2>();
  for (std::size_t leg = 1; leg < route.size(); ++leg) {
    nav::Plan plan = planner.PlanPath(believed_pose().head<2>(), route[leg]);
    if (!plan.found()) {
      report.failure = "no plan for leg " + std::to_string(leg) + ": " + plan.reason;
      return report;
    }
    const double goal_yaw = std::atan2(route[leg].y() - plan.path[plan.path.size() - 2].y(),
                                       route[leg].x() - plan.path[plan.path.size() - 2].x());
    dwa.SetPath(plan.path, goal_yaw);
    bool reached = false;
    for (int cycle = 0; cycle < 3000 && !reached; ++cycle) {
      const auto v = world.pepper.getRobotVelocity();
      const nav::DwaCommand command = dwa.Compute(believed_pose(), {v[0], v[1], v[2]}, true);
      if (command.status == nav::DwaCommand::Status::kGoalReached) {
        reached = true;
        break;
      }
      if (command.status == nav::DwaCommand::Status::kBlocked) {
        plan = planner.PlanPath(believed_pose().head<2>(), route[leg]);
        if (plan.found()) dwa.SetPath(plan.path, goal_yaw);
      }
      world.pepper.move(command.vx, command.vy, command.wz);
      world.pepper.Advance(0.1);
      const double now = world.pepper.Now();
      if (reanchoring && (latest_device - reanchorer.AnchorInWorld()).norm() > 4.0) {
        // The mesh around the device as it sees it now: the true walls through its drift.
        const Isometry3d& E = world.hololens.DriftTransform();
        geometry::TriangleMesh seen;
        seen.vertices.reserve(mesh.vertices.size());
        for (const Vector3d& x : mesh.vertices) seen.vertices.push_back(E * x);
        seen.triangles = mesh.triangles;
        const auto attempt = reanchorer.Update(now, latest_device, seen, floor);
        if (attempt.attempted && !attempt.accepted) ++report.reanchor_refusals;
      }
      if (reanchoring) {
        const Vector2d anchor = reanchorer.AnchorInWorld();
        localizer.SetMapTWorld(reanchorer.MapTWorld(now), Vector3d(anchor.x(), anchor.y(), 0.0));
      }
      for (const auto& pose : localizer.TakeReady()) {
        if (pose.state == localization::LocalizationState::kOk)
          localized = geometry::ToPlanar(pose.map_T_foot);
        const auto it = truth_at.find(pose.device_stamp);
        if (it == truth_at.end() || pose.state != localization::LocalizationState::kOk) continue;
        const double error =
            (pose.map_T_foot.translation() - it->second.translation()).head<2>().norm();
        report.max_error_m = std::max(report.max_error_m, error);
        sum_sq += error * error;
        ++count;
        truth_at.erase(truth_at.begin(), it);
      }
      const Vector2d position = true_pose().head<2>();
      report.distance_m += (position - last_position).norm();
      last_position = position;
    }
    if (!reached) {
      report.failure = "leg " + std::to_string(leg) + " not reached";
      break;
    }
  }
  report.completed = report.failure.empty();
  report.rms_error_m = count ? std::sqrt(sum_sq / count) : NAN;
  report.final_drift_m = world.hololens.DriftPosition().norm();
  report.reanchors = reanchorer.Switches();
  report.collisions = world.pepper.CollisionCount();
  report.sim_seconds = world.pepper.Now();
  return report;
}

}  // namespace holonav::testing
