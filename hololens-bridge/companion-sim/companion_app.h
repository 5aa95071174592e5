#pragma once
// The simulated HoloLens companion app: a real websocket client that speaks rosbridge v2 to
// the robot as a Unity app with ROS# (binary frames split into 1024-byte fragments) or a
// roslibjs app (text frames) would, publishing in Unity's frame:
//   /hololens/pose (geometry_msgs/PoseStamped, frame_id "holonav_unity"), /hololens/floor
//   (shape_msgs/Plane), /hololens/tracking (std_msgs/String), /hololens/mesh (shape_msgs/Mesh).
// Synchronous (one thread drives it). Errors are Status results, never exceptions.

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/websocket.hpp>
#include <memory>
#include <string>
#include <vector>

#include "common/result.h"
#include "geometry/triangle_mesh.h"
#include "localization/stream_records.h"

namespace holonav::bridge {

struct CompanionOptions {
  std::string host = "127.0.0.1";
  unsigned short port = 9090;
  std::string token;             ///< in the URL when set
  std::string pairing_code;      ///< exchanged for the token otherwise
  bool ros_sharp_frames = true;  ///< binary, 1024-byte fragments (false: roslibjs text frames)
};

class CompanionApp {
 public:
  explicit CompanionApp(const CompanionOptions& options);
  ~CompanionApp();

  /// Connects, pairs (token in the URL, or the pairing code by message) and advertises.
  Status Connect();
  /// The token, after pairing with a code (what the app would store).
  const std::string& Token() const { return token_; }

  /// A device pose (REP-103 in; sent in Unity's frame) stamped on the device clock.
  Status PublishPose(const localization::DeviceSample& sample);
  Status PublishFloor(const Eigen::Vector4d& plane);
  Status PublishTracking(bool tracking_ok);
  Status PublishMesh(const geometry::TriangleMesh& mesh);
  /// Any raw text (tests of bad input).
  Status Send(const std::string& text);
  /// What the robot has answered so far (status messages): sends a marker op and reads up to
  /// its error reply.
  std::vector<std::string> Replies();
  /// Drops the connection.
  void Close();

 private:
  Status Write(const std::string& text);

  CompanionOptions options_;
  std::string token_;
  boost::asio::io_context io_;
  std::unique_ptr<boost::beast::websocket::stream<boost::asio::ip::tcp::socket>> ws_;
};

}  // namespace holonav::bridge
