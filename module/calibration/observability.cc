#include "calibration/observability.h"

#include <cmath>
#include <sstream>

namespace holonav::calibration {

namespace {

std::string Degrees(double rad) {
  std::ostringstream s;
  s.precision(3);
  s << rad * 180.0 / M_PI << " deg";
  return s.str();
}

/// "z" for an axis within 10° of the head's z axis, else the vector.
std::string AxisName(const Eigen::Vector3d& k) {
  const char* names[] = {"x", "y", "z"};
  for (int i = 0; i < 3; ++i) {
    if (std::abs(k[i]) > std::cos(10.0 * M_PI / 180.0)) return names[i];
  }
  std::ostringstream s;
  s.precision(2);
  s << "(" << k.x() << ", " << k.y() << ", " << k.z() << ")";
  return s.str();
}

}  // namespace

const char* MethodName(Method method) {
  switch (method) {
    case Method::kTwoRotation:
      return "two-rotation";
    case Method::kHorizontal:
      return "horizontal";
    case Method::kAuto:
      return "auto";
  }
  return "auto";
}

Observability AnalyzeObservability(const std::vector<MotionPair>& pairs, std::size_t height_samples,
                                   const ObservabilityOptions& options) {
  Observability o;
  o.height_samples = height_samples;
  std::vector<Eigen::Vector3d> axes;
  Eigen::Vector3d axis_sum = Eigen::Vector3d::Zero();
  for (const MotionPair& p : pairs) {
    o.largest_rotation_rad = std::max(o.largest_rotation_rad, RotationAngle(p.A));
    if (p.kind == TransitionKind::kRotation) {
      Eigen::Vector3d k = RotationAxis(p.A);
      if (!axes.empty() && k.dot(axes.front()) < 0.0) k = -k;  // axes are lines
      axes.push_back(k);
      axis_sum += k;
      ++o.rotations;
    } else if (p.kind == TransitionKind::kTranslation) {
      ++o.translations;
    }
  }
  for (std::size_t i = 0; i < axes.size(); ++i) {
    for (std::size_t j = i + 1; j < axes.size(); ++j) {
      const double angle = std::acos(std::min(1.0, std::abs(axes[i].dot(axes[j]))));
      o.axis_spread_rad = std::max(o.axis_spread_rad, angle);
    }
  }
  if (axis_sum.norm() > 0.0) o.common_axis = axis_sum.normalized();
  const std::string k = AxisName(o.common_axis);

  // Translation transitions that are not along the common axis fix the rotation about it.
  std::size_t useful_translations = 0;
  for (const MotionPair& p : pairs) {
    if (p.kind != TransitionKind::kTranslation) continue;
    const Eigen::Vector3d d = p.A.translation().normalized();
    if (std::acos(std::min(1.0, std::abs(d.dot(o.common_axis)))) >=
        options.min_translation_to_axis_rad) {
      ++useful_translations;
    }
  }

  if (pairs.size() < 2) {
    const std::string problem =
        "only " + std::to_string(pairs.size()) +
        " transition: AX = XB needs at least two (each rotation constrains two of the six "
        "parameters); record more stations";
    o.two_rotation_problem = o.horizontal_problem = problem;
    return o;
  }
  if (o.rotations == 0) {
    const std::string problem =
        "rotation and translation unobservable: no transition turns the head by 0.1 rad or more "
        "(largest " +
        Degrees(o.largest_rotation_rad) + "); turn or nod the head, or spin the robot";
    o.two_rotation_problem = o.horizontal_problem = problem;
    return o;
  }
  o.two_rotation_ok = o.rotations >= 2 && o.axis_spread_rad >= options.min_axis_spread_rad;
  if (!o.two_rotation_ok) {
    o.two_rotation_problem =
        "rotation about " + k + " and " + k +
        " translation unobservable: all rotation axes are "
        "parallel (spread " +
        Degrees(o.axis_spread_rad) + ", " + std::to_string(o.rotations) + " rotation" +
        (o.rotations == 1 ? "" : "s") +
        "); add a rotation about another axis "
        "(nod the head), or use the horizontal method with a drive and a floor height sample";
  }
  std::vector<std::string> missing;
  if (useful_translations == 0) {
    missing.push_back("rotation about " + k +
                      " unobservable: no translation-only transition across the rotation axis; "
                      "drive straight (without turning) at least 0.05 m");
  }
  if (height_samples == 0) {
    missing.push_back(k +
                      " translation unobservable: all rotation axes are parallel and there is "
                      "no floor height sample; add a floor height sample or a rotation about "
                      "another axis");
  }
  o.horizontal_ok = missing.empty();
  for (std::size_t i = 0; i < missing.size(); ++i) {
    o.horizontal_problem += (i ? "; " : "") + missing[i];
  }
  return o;
}

Result<Method> ChooseMethod(const Observability& o, Method requested) {
  switch (requested) {
    case Method::kTwoRotation:
      if (o.two_rotation_ok) return Method::kTwoRotation;
      return Error{o.two_rotation_problem};
    case Method::kHorizontal:
      if (o.horizontal_ok) return Method::kHorizontal;
      return Error{o.horizontal_problem};
    case Method::kAuto:
      if (o.two_rotation_ok) return Method::kTwoRotation;
      if (o.horizontal_ok) return Method::kHorizontal;
      return Error{o.two_rotation_problem +
                   (o.horizontal_problem == o.two_rotation_problem
                        ? ""
                        : "; for the horizontal method: " + o.horizontal_problem)};
  }
  return Error{"unknown method"};
}

}  // namespace holonav::calibration
