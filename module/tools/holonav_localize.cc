// holonav-localize: replays a localization stream (docs/formats.md) through the on-line
// localizer and writes the foot's 2D pose per device pose.
//   holonav-localize --calibration calibration.json --input stream.jsonl --output poses.csv
//                    [--map-T-world x,y,z,yaw] [--no-floor-correction] [--no-lag-compensation]
//                    [--pivot pepper-hip|head] [--transport-latency s] [--lag-prior s,sigma]
// The encoder lag's prior (the localizer's start-up): --lag-prior, else the calibration file's
// "encoder_lag" when it has one, else 60 ± 40 ms; poses are `initializing` until it is known
// well enough for the head's motion (localization/localizer.h).
// Output: `stamp,x,y,yaw,state` (robot clock, map frame, metres and radians). Bad lines are
// counted and reported, never fatal. Exit status: 0 done, 1 a file could not be read or
// written, 2 bad arguments.

#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>

#include "common/atomic_file.h"
#include "geometry/rigid_transform.h"
#include "io/calibration_json.h"
#include "io/json_fields.h"
#include "io/stream_json.h"
#include "localization/localizer.h"
#include "tools/args.h"
#include "tools/tool_main.h"

namespace holonav {
namespace {

constexpr const char* kTool = "holonav-localize";
constexpr const char* kUsage =
    "usage: holonav-localize --calibration calibration.json --input stream.jsonl --output "
    "poses.csv\n"
    "         [--map-T-world x,y,z,yaw] [--no-floor-correction] [--no-lag-compensation]\n"
    "         [--pivot pepper-hip|head] [--transport-latency s] [--lag-prior s,sigma]\n";

int Main(int argc, char** argv) {
  auto args = tools::Args::Parse(
      argc, argv, 1,
      {"calibration", "input", "output", "map-T-world", "pivot", "transport-latency", "lag-prior"},
      {"no-floor-correction", "no-lag-compensation", "help"});
  if (!args) return tools::Usage(kTool, args.error(), kUsage);
  if (args->Has("help")) {
    std::cout << kUsage;
    return 0;
  }
  auto calibration_path = args->Required("calibration");
  auto input_path = args->Required("input");
  auto output_path = args->Required("output");
  for (const auto* r : {&calibration_path, &input_path, &output_path}) {
    if (!*r) return tools::Usage(kTool, r->error(), kUsage);
  }
  localization::LocalizerOptions options;
  options.floor_correction = !args->Has("no-floor-correction");
  options.lag_compensation = !args->Has("no-lag-compensation");
  const std::string pivot = args->Get("pivot", "pepper-hip");
  if (pivot == "pepper-hip") {
    options.tilt_pivot_in_foot = localization::kPepperHipPivotInFoot;
  } else if (pivot != "head") {
    return tools::Usage(kTool, "--pivot must be pepper-hip or head", kUsage);
  }
  auto latency = args->Number("transport-latency", options.clock.transport_latency_s);
  if (!latency || *latency < 0.0)
    return tools::Usage(kTool, "--transport-latency must be a number >= 0", kUsage);
  options.clock.transport_latency_s = *latency;
  Eigen::Isometry3d map_T_world = Eigen::Isometry3d::Identity();
  if (args->Has("map-T-world")) {
    auto v = args->Numbers("map-T-world", 4);
    if (!v) return tools::Usage(kTool, v.error(), kUsage);
    map_T_world = geometry::FromPlanar((*v)[0], (*v)[1], (*v)[3]);
    map_T_world.translation().z() = (*v)[2];
  }

  auto calibration_text = common::ReadFile(*calibration_path);
  if (!calibration_text) return tools::Fail(kTool, calibration_text.error());
  auto calibration_json = io::ParseJson(*calibration_text, *calibration_path);
  if (!calibration_json) return tools::Fail(kTool, calibration_json.error());
  auto head_T_device = io::HeadTDeviceFromCalibrationJson(*calibration_json);
  if (!head_T_device) return tools::Fail(kTool, *calibration_path + ": " + head_T_device.error());

  auto recorded_lag = io::EncoderLagFromCalibrationJson(*calibration_json);
  if (!recorded_lag) return tools::Fail(kTool, *calibration_path + ": " + recorded_lag.error());
  if (*recorded_lag) {
    options.lag.prior_s = (*recorded_lag)->lag_s;
    options.lag.prior_sigma_s = (*recorded_lag)->sigma_s;
  }
  if (args->Has("lag-prior")) {
    auto v = args->Numbers("lag-prior", 2);
    if (!v) return tools::Usage(kTool, v.error(), kUsage);
    if (!((*v)[0] >= options.lag.min_lag_s && (*v)[0] <= options.lag.max_lag_s && (*v)[1] > 0.0 &&
          (*v)[1] <= 1.0))
      return tools::Usage(kTool, "--lag-prior: a lag in [-0.1, 0.25] s and a sigma in (0, 1] s",
                          kUsage);
    options.lag.prior_s = (*v)[0];
    options.lag.prior_sigma_s = (*v)[1];
  }

  std::ifstream in(*input_path);
  if (!in) return tools::Fail(kTool, "cannot open " + *input_path);
  localization::Localizer localizer(*head_T_device, options);
  localizer.SetMapTWorld(map_T_world);
  std::ostringstream out;
  out.precision(10);
  out << "stamp,x,y,yaw,state\n";
  std::size_t lines = 0, bad = 0, device = 0, robot = 0;
  std::string first_bad;
  std::string line;
  double last_robot_time = 0.0;
  auto flush = [&] {
    for (const auto& pose : localizer.TakeReady()) {
      last_robot_time = pose.robot_time;
      out << pose.robot_time << "," << pose.x << "," << pose.y << "," << pose.yaw << ","
          << localization::StateName(pose.state) << "\n";
    }
  };
  while (std::getline(in, line)) {
    ++lines;
    if (line.empty()) continue;
    auto record = io::ParseStreamLine(line);
    if (!record) {
      if (bad++ == 0) first_bad = "line " + std::to_string(lines) + ": " + record.error();
      continue;
    }
    if (const auto* d = std::get_if<localization::DeviceSample>(&*record)) {
      ++device;
      localizer.AddDeviceSample(*d);
    } else {
      ++robot;
      localizer.AddRobotSample(std::get<localization::RobotSample>(*record));
    }
    flush();
  }
  if (Status s = common::WriteFileAtomically(*output_path, out.str()); !s.ok)
    return tools::Fail(kTool, s.message);
  const auto& c = localizer.Counters();
  std::printf("read %zu lines: %zu device, %zu robot, %zu bad%s%s\n", lines, device, robot, bad,
              bad ? " (first: " : "", bad ? (first_bad + ")").c_str() : "");
  std::printf(
      "wrote %zu poses to %s; dropped: %zu out of order, %zu duplicate, %zu without robot data; "
      "%zu jumps\n",
      c.emitted, output_path->c_str(), c.out_of_order, c.duplicates, c.no_robot_data, c.jumps);
  if (localizer.ClockOffset())
    std::printf("clock offset %.4f s (device - robot)\n", *localizer.ClockOffset());
  if (localizer.EncoderLag()) {
    std::printf("encoder lag %.1f ms ± %.1f ms (%zu windows measured)%s\n",
                1000.0 * *localizer.EncoderLag(),
                1000.0 * localizer.EncoderLagSigma(last_robot_time), localizer.LagMeasurements(),
                options.lag_compensation ? "" : " (estimated, not applied)");
  }
  return 0;
}

}  // namespace
}  // namespace holonav

int main(int argc, char** argv) {
  return holonav::tools::RunTool(holonav::kTool, [&] { return holonav::Main(argc, argv); });
}
