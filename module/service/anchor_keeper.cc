#include "service/anchor_keeper.h"

#include "geometry/rigid_transform.h"

namespace holonav::service {

using Eigen::Isometry3d;
using Eigen::Vector2d;
using Eigen::Vector3d;

AnchorKeeper::AnchorKeeper(const nav::OccupancyGrid& map, const AnchorKeeperOptions& options)
    : map_(map),
      options_(options),
      chamfer_(std::make_unique<nav::ChamferField>(map)),
      reanchorer_(std::make_unique<nav::Reanchorer>(*chamfer_, options.reanchor)) {}

Result<nav::AlignmentResult> AnchorKeeper::Align(const geometry::TriangleMesh& mesh,
                                                 const Eigen::Vector4d& floor_in_world,
                                                 const Isometry3d& world_T_foot, double x, double y,
                                                 double theta, const Vector2d& device_in_world,
                                                 double now) {
  // The guess: map_T_world = map_T_foot · world_T_foot⁻¹ (planar), turned about the robot.
  const Vector3d world_foot = geometry::ToPlanar(world_T_foot);
  const Isometry3d guess_T =
      geometry::FromPlanar(x, y, theta) *
      geometry::FromPlanar(world_foot.x(), world_foot.y(), world_foot.z()).inverse(Eigen::Isometry);
  nav::AlignmentOptions alignment_options = options_.alignment;
  alignment_options.pivot_in_world = world_foot.head<2>();
  const nav::AlignmentResult result =
      nav::Align(mesh, floor_in_world, *chamfer_, geometry::ToPlanar(guess_T), alignment_options);
  if (!result.accepted) return Error{result.reason};
  std::lock_guard<std::mutex> lock(mutex_);
  reanchorer_->SetAnchor(result.map_T_world, device_in_world, now);
  aligned_ = true;
  return result;
}

bool AnchorKeeper::Aligned() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return aligned_;
}

bool AnchorKeeper::ReanchorDue(const Vector2d& device_in_world) const {
  std::lock_guard<std::mutex> lock(mutex_);
  return options_.reanchoring && aligned_ &&
         (device_in_world - reanchorer_->AnchorInWorld()).norm() > options_.reanchor.distance_m;
}

nav::Reanchorer::Attempt AnchorKeeper::Reanchor(double now, const Vector2d& device_in_world,
                                                const geometry::TriangleMesh& mesh,
                                                const Eigen::Vector4d& floor_in_world) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!options_.reanchoring || !aligned_) return {};
  return reanchorer_->Update(now, device_in_world, mesh, floor_in_world);
}

Isometry3d AnchorKeeper::MapTWorld(double now) const {
  std::lock_guard<std::mutex> lock(mutex_);
  return aligned_ ? reanchorer_->MapTWorld(now) : Isometry3d::Identity();
}

Vector2d AnchorKeeper::AnchorInWorld() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return reanchorer_->AnchorInWorld();
}

std::vector<Vector2d> AnchorKeeper::RenderWalls(const geometry::TriangleMesh& mesh,
                                                const Eigen::Vector4d& floor_in_world,
                                                std::size_t max_points) const {
  std::vector<Vector2d> points =
      nav::RenderWallPoints(mesh, floor_in_world, map_.resolution, options_.alignment);
  if (max_points == 0 || points.size() <= max_points) return points;
  std::vector<Vector2d> some;
  some.reserve(max_points);
  const double step = static_cast<double>(points.size()) / max_points;
  for (std::size_t i = 0; i < max_points; ++i)
    some.push_back(points[static_cast<std::size_t>(i * step)]);
  return some;
}

}  // namespace holonav::service
