#include "tools/service_host.h"

#include <boost/asio/post.hpp>
#include <cstdio>
#include <future>

#include "common/steady_seconds.h"
#include "http/http_server.h"
#include "protocol/messages.h"
#include "service/status_json.h"

namespace holonav::tools {

Result<std::unique_ptr<ServiceHost>> ServiceHost::Start(service::HoloNavService& service,
                                                        const service::HoloNavConfig& config,
                                                        std::function<double()> robot_now,
                                                        sdk::Tablet* tablet,
                                                        const std::string& tablet_host) {
  std::unique_ptr<ServiceHost> h(new ServiceHost());
  auto access = http::OperatorAccess::Open(config.operator_key_path);
  if (!access) return Error{access.error()};
  h->access_ = std::make_unique<http::OperatorAccess>(std::move(access).value());
  auto pairing = bridge::Pairing::Open({config.token_path, 300.0, 5});
  if (!pairing) return Error{pairing.error()};
  h->pairing_ = std::make_unique<bridge::Pairing>(std::move(pairing).value());
  h->token_ = h->pairing_->Token();
  ServiceHost* raw = h.get();

  bridge::ServerOptions options;
  options.address = config.bridge.address;
  options.port = static_cast<unsigned short>(config.bridge.port);
  options.allowed_origins = config.bridge.allowed_origins;
  options.tls_certificate = config.bridge.tls_certificate;
  options.tls_private_key = config.bridge.tls_private_key;
  options.auth_timeout_s = config.bridge.auth_timeout_s;
  options.max_connections_per_address =
      static_cast<std::size_t>(config.bridge.max_connections_per_address);
  options.max_connections = static_cast<std::size_t>(config.bridge.max_connections);
  // The pairing code's 5 minutes are wall-clock minutes, whatever the robot clock does.
  h->bridge_ = std::make_unique<bridge::BridgeServer>(
      h->io_, options, *h->pairing_, common::SteadySeconds,
      [raw, &service, robot_now](const bridge::Inbound& in) {
        switch (in.kind) {
          case bridge::Inbound::Kind::kDevicePose:
            service.OnDevicePose(in.pose.stamp_s, robot_now(), in.pose.world_T_device);
            raw->bridge_->Broadcast("/holonav/device_pose", bridge::PoseStampedToJson(in.pose));
            break;
          case bridge::Inbound::Kind::kFloor:
            service.OnFloor(in.floor);
            break;
          case bridge::Inbound::Kind::kTracking:
            service.OnTracking(bridge::TrackingStateName(in.tracking));
            break;
          case bridge::Inbound::Kind::kMesh:
            service.OnMesh(in.mesh);
            break;
        }
      });
  h->bridge_->SetRosTime(robot_now);  // /rosapi/get_time: the clock of the topics' stamps
  if (Status st = h->bridge_->Start(); !st.ok) return Error{st.message};
  h->bridge_port_ = h->bridge_->Port();
  {  // The floor map, latched on /map (the servers' thread has not started: no race).
    const nav::OccupancyGrid& map = service.Map();  // row-major from the lower-left, as ROS's
    h->bridge_->Latch("/map", bridge::OccupancyGridToJson(robot_now(), map.width, map.height,
                                                          map.resolution, map.origin, map.data));
  }

  // The service's outputs onto the bridge's topics (posted: the bridge lives on its thread).
  service.SetPairingCodeSource([raw]() -> Result<std::string> {
    // The pairing lives on the servers' thread: call it there (the web API already is).
    if (raw->io_.get_executor().running_in_this_thread()) {
      return raw->pairing_->NewCode(common::SteadySeconds());
    }
    std::promise<Result<std::string>> code;
    boost::asio::post(raw->io_,
                      [&] { code.set_value(raw->pairing_->NewCode(common::SteadySeconds())); });
    return code.get_future().get();
  });
  service.AddStatusListener([raw, &service](const service::ServiceStatus& status) {
    nlohmann::json text = bridge::StringToJson(service::StatusToJson(status).dump());
    // What the sensors see that the map does not have, with every status (at least 1 Hz).
    const service::HoloNavService::LiveObstacles live = service.GetLiveObstacles();
    nlohmann::json obstacles =
        bridge::GridCellsToJson(status.time_s, live.resolution_m, live.cells);
    std::optional<nlohmann::json> path;
    {
      std::lock_guard<std::mutex> lock(raw->path_mutex_);
      if (status.navigation.path != raw->published_path_) {
        raw->published_path_ = status.navigation.path;
        path = bridge::PathToJson(status.time_s, status.navigation.path);
      }
    }
    boost::asio::post(raw->io_, [raw, text = std::move(text), path = std::move(path),
                                 obstacles = std::move(obstacles)] {
      raw->bridge_->Broadcast("/holonav/status", text);
      raw->bridge_->Broadcast("/holonav/obstacles", obstacles);
      if (path) raw->bridge_->Broadcast("/holonav/path", *path);
      raw->http_->PushState();
    });
  });
  service.AddFootPoseListener([raw](const localization::FootPose& foot) {
    const bridge::PoseStamped out{foot.robot_time, "map", foot.map_T_foot};
    std::optional<nlohmann::json> tf;  // map -> odom -> base_footprint, while localized
    if (foot.state == localization::LocalizationState::kOk) {
      tf = bridge::TfToJson(foot.robot_time, foot.map_T_foot * foot.odom_T_foot.inverse(),
                            foot.odom_T_foot);
    }
    boost::asio::post(raw->io_, [raw, json = bridge::PoseStampedToJson(out), tf = std::move(tf)] {
      raw->bridge_->Broadcast("/holonav/foot_pose", json);
      if (tf) raw->bridge_->Broadcast("/tf", *tf);
    });
  });
  // The web page.
  h->api_ = std::make_unique<http::Api>(
      service,
      http::ApiContext{h->bridge_port_, !options.tls_certificate.empty(), h->token_,
                       config.http.public_url},
      *h->access_);
  http::HttpServerOptions http_options;
  http_options.address = config.http.address;
  http_options.port = static_cast<unsigned short>(config.http.port);
  http_options.web_root = config.http.web_root;
  http_options.request_timeout_s = config.http.request_timeout_s;
  http_options.max_connections_per_address =
      static_cast<std::size_t>(config.http.max_connections_per_address);
  http_options.max_connections = static_cast<std::size_t>(config.http.max_connections);
  h->http_ = std::make_unique<http::HttpServer>(h->io_, http_options, *h->api_);
  if (Status st = h->http_->Start(); !st.ok) return Error{st.message};
  h->http_port_ = h->http_->Port();
  h->thread_ = std::thread([raw] { raw->io_.run(); });
  h->web_url_ = config.service.web_url;
  if (tablet) h->ShowOnTablet(*tablet, tablet_host);
  return h;
}

bool ServiceHost::ShowOnTablet(sdk::Tablet& tablet, const std::string& tablet_host) {
  std::string url = PageUrl(tablet_host);
  if (!web_url_.empty()) url = web_url_.substr(0, web_url_.find('#')) + "#key=" + OperatorKey();
  bool shown = false;
  try {
    shown = tablet.showWebview(url);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "holonav: the tablet did not answer: %s\n", e.what());
  }
  // Not fatal: any browser can log in with the key.
  if (!shown) std::fprintf(stderr, "holonav: the tablet did not open the page\n");
  return shown;
}

std::string ServiceHost::PageUrl(const std::string& host) const {
  return "http://" + host + ":" + std::to_string(http_port_) + "/#key=" + OperatorKey();
}

ServiceHost::~ServiceHost() { Shutdown(); }

void ServiceHost::Shutdown() {
  if (!thread_.joinable()) return;
  boost::asio::post(io_, [this] {
    bridge_->Stop();
    http_->Stop();
  });
  thread_.join();
}

}  // namespace holonav::tools
