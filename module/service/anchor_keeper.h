#pragma once
// The anchor keeper: where the HoloLens' world frame lies on the floor map (map_T_world), from
// the user's alignment (method.md §3) and then re-anchoring as the robot moves (§4: when the
// device is re-anchor distance from the anchor, the nearby mesh is aligned again and the switch
// is blended, so the pose the local planner follows never jumps).
// Thread-safe: the API thread aligns, the robot loop re-anchors and reads; the expensive
// alignment search runs outside the lock, re-anchoring inside it (it mutates the blend).

#include <Eigen/Geometry>
#include <memory>
#include <mutex>
#include <vector>

#include "alignment/alignment.h"
#include "alignment/reanchoring.h"
#include "common/result.h"
#include "geometry/triangle_mesh.h"
#include "map/occupancy_grid.h"

namespace holonav::service {

struct AnchorKeeperOptions {
  nav::AlignmentOptions alignment;  ///< the user's alignment
  bool reanchoring = true;
  nav::ReanchorOptions reanchor;
};

class AnchorKeeper {
 public:
  /// `map` outlives the keeper.
  AnchorKeeper(const nav::OccupancyGrid& map, const AnchorKeeperOptions& options);

  /// The user's guess: the robot's foot stands at (x, y, theta) on the map while the device
  /// frame puts it at `world_T_foot`; the mesh is aligned around the foot, and on success
  /// becomes the alignment in force, anchored at `device_in_world` at `now`. Refused: an error
  /// with the aligner's reason, and the previous alignment stays in force.
  Result<nav::AlignmentResult> Align(const geometry::TriangleMesh& mesh,
                                     const Eigen::Vector4d& floor_in_world,
                                     const Eigen::Isometry3d& world_T_foot, double x, double y,
                                     double theta, const Eigen::Vector2d& device_in_world,
                                     double now);
  bool Aligned() const;
  /// Re-anchoring is on, the keeper is aligned and the device is beyond the re-anchor distance.
  bool ReanchorDue(const Eigen::Vector2d& device_in_world) const;
  /// One re-anchoring attempt (see nav::Reanchorer::Update).
  nav::Reanchorer::Attempt Reanchor(double now, const Eigen::Vector2d& device_in_world,
                                    const geometry::TriangleMesh& mesh,
                                    const Eigen::Vector4d& floor_in_world);
  /// The alignment to use at `now` (blended during a re-anchoring switch); identity before the
  /// first alignment.
  Eigen::Isometry3d MapTWorld(double now) const;
  Eigen::Vector2d AnchorInWorld() const;
  /// The mesh's walls seen from above (world frame), at most max_points of them (0: all).
  std::vector<Eigen::Vector2d> RenderWalls(const geometry::TriangleMesh& mesh,
                                           const Eigen::Vector4d& floor_in_world,
                                           std::size_t max_points) const;

 private:
  const nav::OccupancyGrid& map_;
  AnchorKeeperOptions options_;
  std::unique_ptr<nav::ChamferField> chamfer_;  ///< the map's distance field (read-only)
  mutable std::mutex mutex_;                    // guards what follows
  std::unique_ptr<nav::Reanchorer> reanchorer_;
  bool aligned_ = false;
};

}  // namespace holonav::service
