#include "tools/sim_system.h"

namespace holonav::tools {

Result<std::unique_ptr<SimSystem>> SimSystem::Start(const SimSystemOptions& options) {
  if (!options.config.bridge.tls_certificate.empty() && options.companion) {
    return Error{
        "the bridge is configured for TLS (wss://), and the simulated companion app "
        "speaks ws:// only: run with --no-companion and connect a wss:// client"};
  }
  std::unique_ptr<SimSystem> s(new SimSystem());
  s->options_ = options;
  auto sim = service::SimService::Create(options.config.service, options.sim);
  if (!sim) return Error{sim.error()};
  s->sim_ = std::move(sim).value();
  SimSystem* raw = s.get();
  s->sim_->World().pepper.AddStepListener([raw](double now) { raw->robot_now_ = now; });
  s->robot_now_ = s->sim_->World().pepper.Now();
  auto host = ServiceHost::Start(
      s->sim_->Service(), options.config, [raw] { return raw->robot_now_.load(); },
      &s->sim_->World().tablet, "127.0.0.1");
  if (!host) return Error{host.error()};
  s->host_ = std::move(host).value();

  if (options.companion) {
    if (!options.companion_waits_for_code) {
      if (Status st = s->ReconnectCompanion(); !st.ok) {
        s->Shutdown();
        return Error{"the simulated companion app could not connect: " + st.message};
      }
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
  if (tap_) tap_(m);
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

Status SimSystem::ReconnectCompanion(const std::string& pairing_code) {
  bridge::CompanionOptions app_options;
  app_options.port = host_->BridgePort();
  if (pairing_code.empty()) {
    app_options.token = host_->Token();
  } else {
    app_options.pairing_code = pairing_code;
  }
  app_options.ros_sharp_frames = options_.ros_sharp_frames;
  auto app = std::make_unique<bridge::CompanionApp>(app_options);
  if (Status s = app->Connect(); !s.ok) return s;
  std::lock_guard<std::mutex> lock(app_mutex_);
  app_ = std::move(app);
  tracking_sent_ = false;
  next_floor_s_ = 0.0;  // the floor at once, and the whole mesh with the next step
  if (sim_) sim_->ResendFullMesh();
  return Status::Ok();
}

void SimSystem::Shutdown() {
  DisconnectCompanion();
  if (host_) host_->Shutdown();
}

}  // namespace holonav::tools
