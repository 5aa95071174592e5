#pragma once
// Moving obstacles followed through the lasers' blind sectors. Pepper's three lasers leave gaps
// (30-70 deg to either side of the front, and behind): a person who walks beside the robot
// into a gap is in no laser's field, the live layer's rays clear where they were, and nothing
// marks where they went. In the demo a person seen walking beside the robot at 0.8 m/s went on
// in the gap on the inside of a bend, stopped there 1.2 m from where a laser last saw them, and
// the robot turned into them. The tracks keep such a mover: each laser frame's returns off what
// the floor map lacks are grouped into blobs, each blob continues the nearest track (its
// velocity from the positions), and a track no laser sees moves on at that velocity for at most
// predict_s: it is somewhere on the capsule from where it was last seen to where it would be
// now, `Phantoms()` (what DWA keeps off, and where the navigator looks). A track is dropped when
// the lasers see the whole capsule and nothing on it, or after forget_s.
// Units: metres, seconds; points in the floor map's frame. Not thread-safe.

#include <Eigen/Core>
#include <cmath>
#include <functional>
#include <vector>

#include "common/result.h"

namespace holonav::nav {

struct ObstacleTrackOptions {
  /// Returns this close to each other are one obstacle (a person is about 0.45 x 0.3 m).
  double cluster_m = 0.3;
  /// A blob continues a track when it is within this of where the track would be now (its
  /// speed times the time since it was seen, plus this: the blob's centre moves across a body
  /// as the view of it changes).
  double gate_m = 0.4;
  double max_speed_mps = 1.5;  ///< people walk at 0.5-1.4 m/s (issue 17); faster is noise
  /// Slower than this a track is standing: the live layer's marks keep it (a blob's centre
  /// wanders by some cm a frame as the robot's view of it turns, which is not walking).
  double min_speed_mps = 0.25;
  /// An unseen mover goes on at its speed for at most this: a person takes a few steps more,
  /// or stops (the capsule covers both).
  double predict_s = 2.0;
  double forget_s = 10.0;      ///< an unseen track is dropped after this (the layer's decay)
  double body_radius_m = 0.3;  ///< the phantom's radius about the capsule (see below)
  /// A blob wider than this is not one mover (a wall's or a cabinet's side, whose centre slides
  /// along it as the robot's view moves); not followed.
  double max_blob_m = 0.7;
  /// Frames a track must have been seen in before it counts as a mover: two give a velocity
  /// (a person crossing a side laser's field at 0.8 m/s is in it for two or three frames;
  /// with three, one the demo lost walked on in the gap, stopped, and was hit). A standing
  /// thing's blob centre wanders some cm between two frames: a short capsule, on the safe side.
  int min_frames = 2;
  Status Validate() const;
};

class ObstacleTracks {
 public:
  /// `in_view(p)`: would a laser see map point p now (in a field, in range, in sight)?
  using InView = std::function<bool(const Eigen::Vector2d&)>;

  explicit ObstacleTracks(const ObstacleTrackOptions& options = {});

  /// One laser frame taken at `now_s`: the returns off what the floor map lacks (map frame;
  /// the caller leaves out those near the map's walls, where a pose error makes the wall
  /// itself look like something else).
  void Update(const std::vector<Eigen::Vector2d>& returns, double now_s, const InView& in_view);
  /// Where the followed obstacles may be: each one's body (body_radius_m round where it was
  /// last seen: a blob is the side the lasers see, and a body at the edge of a field is partly
  /// in the gap beside it) and, for a mover no laser sees now, the capsule to where it would be
  /// now (header); points every ~0.1 m.
  enum class Which { kAll, kSeen, kUnseen };  ///< seen: in the last frame
  std::vector<Eigen::Vector2d> Phantoms(double now_s, Which which = Which::kAll) const;
  /// Whether a track was seen moving (a mover, in a frame at or after `since_s`) within
  /// `radius_m` of `p`.
  bool MovedNear(const Eigen::Vector2d& p, double radius_m, double since_s) const;
  std::size_t Size() const { return tracks_.size(); }
  void Clear() { tracks_.clear(); }

 private:
  struct Track {
    Eigen::Vector2d position = Eigen::Vector2d::Zero();  ///< where last seen
    Eigen::Vector2d velocity = Eigen::Vector2d::Zero();  ///< m/s, map frame
    double seen_s = 0.0;                                 ///< when last seen
    int frames = 1;                                      ///< laser frames it was seen in
    double moved_s = -INFINITY;  ///< the last frame it was seen in as a mover
  };
  /// Where `track` would be at `now_s` (it moves on for at most predict_s).
  Eigen::Vector2d Predicted(const Track& track, double now_s) const;
  bool Moving(const Track& track) const {
    return track.frames >= options_.min_frames && track.velocity.norm() >= options_.min_speed_mps;
  }
  /// Points along the capsule from `a` to `b`, every ~0.1 m, and body_radius_m round them.
  void AddCapsule(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                  std::vector<Eigen::Vector2d>& points) const;

  ObstacleTrackOptions options_;
  std::vector<Track> tracks_;
  double last_frame_s_ = -INFINITY;  ///< the last Update's time
};

}  // namespace holonav::nav
