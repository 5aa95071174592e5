#include "companion-sim/companion_app.h"

#include <boost/asio/connect.hpp>
#include <boost/beast/core.hpp>
#include <cmath>
#include <nlohmann/json.hpp>

#include "geometry/rigid_transform.h"
#include "io/mesh_json.h"
#include "protocol/messages.h"

namespace holonav::bridge {

namespace beast = boost::beast;
using nlohmann::json;
using tcp = boost::asio::ip::tcp;

CompanionApp::CompanionApp(const CompanionOptions& options)
    : options_(options), token_(options.token) {}

CompanionApp::~CompanionApp() { Close(); }

Status CompanionApp::Connect() {
  beast::error_code ec;
  ws_ = std::make_unique<beast::websocket::stream<tcp::socket>>(io_);
  tcp::resolver resolver(io_);
  const auto endpoints = resolver.resolve(options_.host, std::to_string(options_.port), ec);
  if (!ec) boost::asio::connect(ws_->next_layer(), endpoints, ec);
  if (ec)
    return Status::Failure("companion app: cannot connect to " + options_.host + ":" +
                           std::to_string(options_.port) + ": " + ec.message());
  ws_->handshake(options_.host, token_.empty() ? "/" : "/?token=" + token_, ec);
  if (ec)
    return Status::Failure("companion app: the robot refused the connection: " + ec.message());
  if (token_.empty()) {
    if (Status s = Write(json{{"op", "auth"}, {"pairing_code", options_.pairing_code}}.dump());
        !s.ok)
      return s;
    beast::flat_buffer buffer;
    ws_->read(buffer, ec);
    if (ec) return Status::Failure("companion app: no answer to pairing: " + ec.message());
    const json reply = json::parse(beast::buffers_to_string(buffer.data()), nullptr, false);
    if (reply.is_discarded() || !reply.contains("token"))
      return Status::Failure("companion app: pairing refused");
    token_ = reply["token"].get<std::string>();
  }
  for (const auto& [topic, type] : {std::pair{"/hololens/pose", "geometry_msgs/PoseStamped"},
                                    std::pair{"/hololens/floor", "shape_msgs/Plane"},
                                    std::pair{"/hololens/tracking", "std_msgs/String"},
                                    std::pair{"/hololens/mesh", "shape_msgs/Mesh"}}) {
    if (Status s = Write(json{{"op", "advertise"}, {"topic", topic}, {"type", type}}.dump()); !s.ok)
      return s;
  }
  return Status::Ok();
}

Status CompanionApp::Write(const std::string& text) {
  if (!ws_) return Status::Failure("companion app: not connected");
  beast::error_code ec;
  if (options_.ros_sharp_frames) {
    ws_->binary(true);
    ws_->auto_fragment(true);
    ws_->write_buffer_bytes(1024);
  } else {
    ws_->text(true);
    ws_->auto_fragment(false);
  }
  ws_->write(boost::asio::buffer(text), ec);
  if (ec) return Status::Failure("companion app: send failed: " + ec.message());
  return Status::Ok();
}

Status CompanionApp::PublishPose(const localization::DeviceSample& sample) {
  const Eigen::Vector3d p = RosToUnity(Eigen::Vector3d(sample.world_T_device.translation()));
  const Eigen::Quaterniond q = RosToUnity(geometry::RotationOf(sample.world_T_device));
  const double secs = std::floor(sample.stamp);
  const json msg = {{"header",
                     {{"stamp",
                       {{"secs", static_cast<long long>(secs)},
                        {"nsecs", static_cast<long long>((sample.stamp - secs) * 1e9)}}},
                      {"frame_id", bridge::kUnityRawFrame}}},
                    {"pose",
                     {{"position", {{"x", p.x()}, {"y", p.y()}, {"z", p.z()}}},
                      {"orientation", {{"x", q.x()}, {"y", q.y()}, {"z", q.z()}, {"w", q.w()}}}}}};
  return Write(json{{"op", "publish"}, {"topic", "/hololens/pose"}, {"msg", msg}}.dump());
}

Status CompanionApp::PublishFloor(const Eigen::Vector4d& plane) {
  return Write(
      json{{"op", "publish"}, {"topic", "/hololens/floor"}, {"msg", io::PlaneToJson(plane)}}
          .dump());
}

Status CompanionApp::PublishTracking(bool tracking_ok) {
  return Write(json{
      {"op", "publish"},
      {"topic", "/hololens/tracking"},
      {"msg", {{"data", tracking_ok ? "PositionalTrackingActive" : "PositionalTrackingInhibited"}}}}
                   .dump());
}

Status CompanionApp::PublishMesh(const geometry::TriangleMesh& mesh) {
  return Write(
      json{{"op", "publish"}, {"topic", "/hololens/mesh"}, {"msg", io::MeshToJson(mesh)}}.dump());
}

Status CompanionApp::Send(const std::string& text) { return Write(text); }

std::vector<std::string> CompanionApp::Replies() {
  // A marker the robot answers with an error: every reply before it is what it had to say.
  std::vector<std::string> replies;
  if (!Write(R"({"op":"holonav.companion.sync","id":"sync"})").ok) return replies;
  beast::error_code ec;
  for (int i = 0; i < 10000; ++i) {
    beast::flat_buffer buffer;
    ws_->read(buffer, ec);
    if (ec) break;
    const std::string reply = beast::buffers_to_string(buffer.data());
    if (reply.find("\"sync\"") != std::string::npos) break;
    replies.push_back(reply);
  }
  return replies;
}

void CompanionApp::Close() {
  // Drops the connection (the robot sees the disconnect at once). A websocket close handshake
  // would block forever on a robot that no longer answers.
  if (!ws_) return;
  beast::error_code ignored;
  ws_->next_layer().shutdown(tcp::socket::shutdown_both, ignored);
  ws_->next_layer().close(ignored);
  ws_.reset();
}

}  // namespace holonav::bridge
