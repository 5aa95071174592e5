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
  s->app_ = std::make_unique<SimCompanion>(options.floor_period_s);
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
    s->sim_->SetDeviceSink(s->app_->Sink());
  } else {
    s->sim_->SetDeviceSink({});  // an outside client is the device
  }
  return s;
}

SimSystem::~SimSystem() { Shutdown(); }

void SimSystem::DisconnectCompanion() {
  if (app_) app_->Disconnect();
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
  if (Status s = app_->Connect(app_options); !s.ok) return s;
  if (sim_) sim_->ResendFullMesh();  // the whole mesh with the next step
  return Status::Ok();
}

void SimSystem::Shutdown() {
  DisconnectCompanion();
  if (host_) host_->Shutdown();
}

}  // namespace holonav::tools
