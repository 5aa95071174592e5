#include "tools/sim_system.h"

#include <boost/asio/post.hpp>
#include <chrono>
#include <future>

#include "protocol/messages.h"
#include "service/status_json.h"

namespace holonav::tools {

namespace {

double SteadySeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace

class SimSystem::Http {};

Result<std::unique_ptr<SimSystem>> SimSystem::Start(const SimSystemOptions& options) {
  std::unique_ptr<SimSystem> s(new SimSystem());
  s->options_ = options;
  auto sim = service::SimService::Create(options.config.service, options.sim);
  if (!sim) return Error{sim.error()};
  s->sim_ = std::move(sim).value();
  auto pairing = bridge::Pairing::Open({options.config.token_path, 300.0, 5});
  if (!pairing) return Error{pairing.error()};
  s->pairing_ = std::make_unique<bridge::Pairing>(std::move(pairing).value());
  s->token_ = s->pairing_->Token();

  SimSystem* raw = s.get();
  service::HoloNavService& service = s->sim_->Service();
  s->sim_->World().pepper.AddStepListener([raw](double now) { raw->robot_now_ = now; });
  s->robot_now_ = s->sim_->World().pepper.Now();

  bridge::ServerOptions server_options;
  server_options.address = options.config.bridge.address;
  server_options.port = static_cast<unsigned short>(options.config.bridge.port);
  server_options.allowed_origins = options.config.bridge.allowed_origins;
  server_options.tls_certificate = options.config.bridge.tls_certificate;
  server_options.tls_private_key = options.config.bridge.tls_private_key;
  if (!server_options.tls_certificate.empty() && options.companion) {
    return Error{
        "the bridge is configured for TLS (wss://), and the simulated companion app "
        "speaks ws:// only: run with --no-companion and connect a wss:// client"};
  }
  s->bridge_ = std::make_unique<bridge::BridgeServer>(
      s->io_, server_options, *s->pairing_, SteadySeconds,
      [raw, &service](const bridge::Inbound& in) {
        switch (in.kind) {
          case bridge::Inbound::Kind::kDevicePose:
            service.OnDevicePose(in.pose.stamp_s, raw->robot_now_.load(), in.pose.world_T_device);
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
  if (Status st = s->bridge_->Start(); !st.ok) return Error{st.message};
  s->bridge_port_ = s->bridge_->Port();

  // The service's outputs onto the bridge's topics (posted: the bridge lives on its thread).
  service.SetPairingCodeSource([raw]() -> Result<std::string> {
    std::promise<std::string> code;
    boost::asio::post(raw->io_, [&] { code.set_value(raw->pairing_->NewCode(SteadySeconds())); });
    return code.get_future().get();
  });
  service.AddStatusListener([raw](const service::ServiceStatus& status) {
    nlohmann::json text = bridge::StringToJson(service::StatusToJson(status).dump());
    std::optional<nlohmann::json> path;
    {
      std::lock_guard<std::mutex> lock(raw->path_mutex_);
      if (status.navigation.path != raw->published_path_) {
        raw->published_path_ = status.navigation.path;
        path = bridge::PathToJson(status.time_s, status.navigation.path);
      }
    }
    boost::asio::post(raw->io_, [raw, text = std::move(text), path = std::move(path)] {
      raw->bridge_->Broadcast("/holonav/status", text);
      if (path) raw->bridge_->Broadcast("/holonav/path", *path);
    });
  });
  service.AddFootPoseListener([raw](const localization::FootPose& foot) {
    const bridge::PoseStamped out{foot.robot_time, "map", foot.map_T_foot};
    boost::asio::post(raw->io_, [raw, json = bridge::PoseStampedToJson(out)] {
      raw->bridge_->Broadcast("/holonav/foot_pose", json);
    });
  });
  s->io_thread_ = std::thread([raw] { raw->io_.run(); });

  if (options.companion) {
    if (Status st = s->ReconnectCompanion(); !st.ok) {
      s->Shutdown();
      return Error{"the simulated companion app could not connect: " + st.message};
    }
    s->sim_->SetDeviceSink({[raw](const sim::DeviceMeasurement& m) { raw->PublishFromDevice(m); },
                            [raw](const geometry::TriangleMesh& mesh) {
                              std::lock_guard<std::mutex> lock(raw->app_mutex_);
                              if (raw->app_) (void)raw->app_->PublishMesh(mesh);
                            }});
  } else {
    s->sim_->SetDeviceSink({});  // an outside client is the device
  }
  return s;
}

SimSystem::~SimSystem() { Shutdown(); }

void SimSystem::PublishFromDevice(const sim::DeviceMeasurement& m) {
  std::lock_guard<std::mutex> lock(app_mutex_);
  if (!app_) return;
  const double now = m.sample.received;
  if (!tracking_sent_ || m.sample.tracking_ok != last_tracking_ok_) {
    (void)app_->PublishTracking(m.sample.tracking_ok);
    tracking_sent_ = true;
    last_tracking_ok_ = m.sample.tracking_ok;
  }
  if (now >= next_floor_s_) {
    next_floor_s_ = now + options_.floor_period_s;
    (void)app_->PublishFloor(m.floor_plane_world);
  }
  if (Status s = app_->PublishPose(m.sample); !s.ok) app_.reset();  // the robot went away
}

void SimSystem::DisconnectCompanion() {
  std::lock_guard<std::mutex> lock(app_mutex_);
  if (app_) app_->Close();
  app_.reset();
}

Status SimSystem::ReconnectCompanion() {
  bridge::CompanionOptions app_options;
  app_options.port = bridge_port_;
  app_options.token = token_;
  app_options.ros_sharp_frames = options_.ros_sharp_frames;
  auto app = std::make_unique<bridge::CompanionApp>(app_options);
  if (Status s = app->Connect(); !s.ok) return s;
  std::lock_guard<std::mutex> lock(app_mutex_);
  app_ = std::move(app);
  tracking_sent_ = false;
  next_floor_s_ = 0.0;  // the floor at once; the mesh with the next periodic resend
  return Status::Ok();
}

void SimSystem::Shutdown() {
  DisconnectCompanion();
  if (io_thread_.joinable()) {
    boost::asio::post(io_, [this] { bridge_->Stop(); });
    io_thread_.join();
  }
}

}  // namespace holonav::tools
