// holonav-bench-cycle: the cost of the per-cycle work (Google Benchmark).
//   BM_LocalizationCycle: one device pose through the localizer (clock mapping, encoder-lag
//     estimator bookkeeping, interpolation of the robot state, floor correction, health), with
//     the 100 Hz robot samples that arrive between two 60 Hz device poses.
//   BM_DecodePoseStamped: one rosbridge geometry_msgs/PoseStamped JSON message to a pose.
// Targets (issue: on-line localization): <= 2 us and <= 10 us here; Pepper's Atom E3845 is
// several times slower, and 60 Hz of both must stay far below 1 % of a core.

#include <benchmark/benchmark.h>

#include <cmath>
#include <string>

#include "geometry/rigid_transform.h"
#include "io/json_fields.h"
#include "io/pose_json.h"
#include "localization/localizer.h"

namespace holonav {
namespace {

void BM_LocalizationCycle(benchmark::State& state) {
  localization::LocalizerOptions options;
  options.tilt_pivot_in_foot = localization::kPepperHipPivotInFoot;
  const Eigen::Isometry3d head_T_device =
      geometry::Translation(0.08, 0.03, 0.13) * geometry::RotationX(1.6);
  localization::Localizer localizer(head_T_device, options);
  double robot_time = 0.0, device_time = 0.0;
  std::size_t emitted = 0;
  auto head_T_foot = [](double t) {
    return geometry::RotationZ(std::sin(7.5 * t)) * geometry::RotationY(0.5 * std::sin(9.4 * t)) *
           geometry::Translation(0.038, 0.0, -0.99);
  };
  for (auto _ : state) {
    device_time += 1.0 / 60.0;
    while (robot_time < device_time + 0.1) {  // robot data runs ahead of the device poses
      robot_time += 0.01;
      localizer.AddRobotSample(
          {robot_time, head_T_foot(robot_time), geometry::FromPlanar(0.3 * robot_time, 0.0, 0.0)});
    }
    localization::DeviceSample d;
    d.stamp = 1000.0 + device_time;
    d.received = device_time + 0.03;
    d.world_T_device = geometry::FromPlanar(0.3 * device_time, 0.0, 0.0) *
                       head_T_foot(device_time).inverse(Eigen::Isometry) * head_T_device;
    localizer.AddDeviceSample(d);
    const auto poses = localizer.TakeReady();
    emitted += poses.size();
    benchmark::DoNotOptimize(poses.data());
  }
  state.counters["poses"] = static_cast<double>(emitted);
}
BENCHMARK(BM_LocalizationCycle);

void BM_DecodePoseStamped(benchmark::State& state) {
  const std::string message =
      R"({"op":"publish","topic":"/hololens/pose","msg":{"header":{"seq":1042,"stamp":{"secs":1702560000,"nsecs":123456789},"frame_id":"holonav_unity"},"pose":{"position":{"x":1.2345678,"y":1.4567891,"z":-0.2345678},"orientation":{"x":0.0123456,"y":0.7071067,"z":-0.0234567,"w":0.7066543}}}})";
  for (auto _ : state) {
    auto j = io::ParseJson(message, "message");
    auto pose = io::PoseFromJson((*j)["msg"]["pose"], "msg.pose");
    const double stamp = (*j)["msg"]["header"]["stamp"]["secs"].get<double>() +
                         1e-9 * (*j)["msg"]["header"]["stamp"]["nsecs"].get<double>();
    benchmark::DoNotOptimize(pose);
    benchmark::DoNotOptimize(stamp);
  }
}
BENCHMARK(BM_DecodePoseStamped);

}  // namespace
}  // namespace holonav

BENCHMARK_MAIN();
