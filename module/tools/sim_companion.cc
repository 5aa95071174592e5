#include "tools/sim_companion.h"

namespace holonav::tools {

Status SimCompanion::Connect(const bridge::CompanionOptions& options) {
  auto app = std::make_unique<bridge::CompanionApp>(options);
  if (Status s = app->Connect(); !s.ok) return s;
  std::lock_guard<std::mutex> lock(mutex_);
  app_ = std::move(app);
  tracking_sent_ = false;
  next_floor_s_ = 0.0;  // the floor at once
  return Status::Ok();
}

void SimCompanion::Disconnect() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (app_) app_->Close();
  app_.reset();
}

bool SimCompanion::Connected() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return app_ != nullptr;
}

sim::DeviceSink SimCompanion::Sink() {
  return {[this](const sim::DeviceMeasurement& m) { Publish(m); },
          [this](const geometry::TriangleMesh& mesh) { PublishMesh(mesh); }};
}

void SimCompanion::Publish(const sim::DeviceMeasurement& m) {
  if (tap_) tap_(m);
  std::lock_guard<std::mutex> lock(mutex_);
  if (!app_) return;
  const double now = m.sample.received;
  if (!tracking_sent_ || m.sample.tracking_ok != last_tracking_ok_) {
    (void)app_->PublishTracking(m.sample.tracking_ok);
    tracking_sent_ = true;
    last_tracking_ok_ = m.sample.tracking_ok;
  }
  if (now >= next_floor_s_) {
    next_floor_s_ = now + floor_period_s_;
    (void)app_->PublishFloor(m.floor_plane_world);
  }
  if (Status s = app_->PublishPose(m.sample); !s.ok) app_.reset();
}

void SimCompanion::PublishMesh(const geometry::TriangleMesh& mesh_in_world) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (app_) (void)app_->PublishMesh(mesh_in_world);
}

}  // namespace holonav::tools
