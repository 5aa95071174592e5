#include "service/service_options.h"

#include <cmath>
#include <string>

#include "geometry/rigid_transform.h"

namespace holonav::service {

Eigen::Isometry3d NominalHeadTDevice() {
  // The paper's mount (Table 1) rounded: 8 / 3 / 13 cm, a rotation of 1.65 rad about
  // (0.5, -0.5, -0.7).
  const Eigen::Vector3d axis = Eigen::Vector3d(0.5, -0.5, -0.7).normalized();
  return geometry::MakeTransform(Eigen::Vector3d(0.08, 0.03, 0.13),
                                 Eigen::Quaterniond(Eigen::AngleAxisd(1.65, axis)));
}

Status ServiceOptions::Validate() const {
  auto in = [](double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; };
  if (map_yaml.empty()) return Status::Failure("map: a floor map (map_server YAML) is required");
  if (calibration_path.empty()) return Status::Failure("calibration_file: must not be empty");
  if (Status s = costmap.Validate(); !s.ok) return s;
  if (Status s = dwa.Validate(); !s.ok) return s;
  if (std::abs(costmap.inscribed_radius_m - footprint_padding_m - dwa.robot_radius_m) > 1e-9)
    return Status::Failure(
        "the costmap's inscribed radius must be the robot's radius plus footprint_padding_m");
  if (dwa.robot_radius_m + dwa.clearance_m > costmap.inflation_radius_m + 1e-9)
    return Status::Failure("robot.inflation_radius_m must be at least robot.radius_m + " +
                           std::to_string(dwa.clearance_m) + " m (the controller's clearance)");
  if (Status s = motions.Validate(); !s.ok) return s;
  if (Status s = calibration.Validate(); !s.ok) return s;
  if (Status s = localizer.Validate(); !s.ok) return s;
  if (Status s = alignment.Validate(); !s.ok) return s;
  if (!in(robot_sample_period_s, 0.001, 0.1))
    return Status::Failure("robot_sample_period_s must be in [0.001, 0.1] s");
  if (!in(device_timeout_s, 0.05, 60.0))
    return Status::Failure("device_timeout_s must be in [0.05, 60] s");
  if (!in(resume_timeout_s, 0.0, 3600.0))
    return Status::Failure("resume_timeout_s must be in [0, 3600] s");
  if (!in(status_period_s, 0.05, 60.0))
    return Status::Failure("status_period_s must be in [0.05, 60] s");
  if (!in(calibration_clearance_m, 0.0, 2.0))
    return Status::Failure("calibration clearance_m must be in [0, 2] m");
  return Status::Ok();
}

}  // namespace holonav::service
