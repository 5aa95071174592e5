#include "sdk/sim/sim_world.h"

namespace holonav::sim {

void SimWorldOptions::SetSeed(std::uint64_t seed) {
  pepper.seed = seed;
  hololens.seed = seed + 1000003;
  mesh.seed = seed + 2000003;
}

Status SimWorldOptions::Validate() const {
  if (Status s = pepper.Validate(); !s.ok) return s;
  if (Status s = hololens.Validate(); !s.ok) return s;
  return mesh.Validate();
}

SimWorld::SimWorld(const SimWorldOptions& options)
    : pepper(options.pepper, memory),
      hololens(options.hololens, pepper),
      clock(pepper),
      options_(options) {
  hololens.SetListener([this](const DeviceMeasurement& m) {
    behavior::DeviceReading reading;
    reading.received_s = m.sample.received;
    reading.device_stamp = m.sample.stamp;
    reading.world_T_device = m.sample.world_T_device;
    reading.tracking_ok = m.sample.tracking_ok;
    // As the service does with the plane the app sends.
    reading.floor = behavior::FloorSampleFromPlane(m.floor_plane_world, m.sample.world_T_device);
    feed.Push(reading);
  });
}

}  // namespace holonav::sim
