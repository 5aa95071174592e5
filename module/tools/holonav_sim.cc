// holonav-sim: runs the simulated Pepper + HoloLens and writes what they produce.
//   holonav-sim calib-log --method two-rotation|horizontal --seed N [--scenario f.json]
//                         --out log.json --truth truth.json
//   holonav-sim stream --scenario shake|drive --seconds S --seed N [--scenario-file f.json]
//                      --out stream.jsonl --truth truth.csv
//   holonav-sim mesh --map M.yaml --seed N [--scenario f.json] --out mesh.json
//                    --floor plane.json --truth truth.json
//   holonav-sim demo [--seconds S] [--seed N] [--real-time]
// Formats: docs/formats.md. Exit status: 0 done, 1 failed (a message says why), 2 bad usage.

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>

#include "behavior/calibration_motions.h"
#include "common/atomic_file.h"
#include "geometry/rigid_transform.h"
#include "io/calibration_log_json.h"
#include "io/mesh_json.h"
#include "io/pose_json.h"
#include "io/stream_json.h"
#include "map/map_io.h"
#include "sdk/sim/scenario.h"
#include "sdk/sim/sim_world.h"
#include "tools/args.h"

namespace holonav {
namespace {

using nlohmann::json;

constexpr const char* kUsage =
    "usage:\n"
    "  holonav-sim calib-log --method two-rotation|horizontal --seed N [--scenario f.json]\n"
    "                        --out log.json --truth truth.json\n"
    "  holonav-sim stream --scenario shake|drive --seconds S --seed N [--scenario-file f.json]\n"
    "                     --out stream.jsonl --truth truth.csv\n"
    "  holonav-sim mesh --map M.yaml --seed N [--scenario f.json] --out mesh.json\n"
    "                   --floor plane.json --truth truth.json\n"
    "  holonav-sim demo [--seconds S] [--seed N] [--real-time]\n";

struct UsageError {
  std::string message;
};

int Fail(const std::string& message) {
  std::cerr << "holonav-sim: " << message << "\n";
  return 1;
}

template <class T>
T OrUsage(Result<T> r) {
  if (!r) throw UsageError{r.error()};
  return std::move(r).value();
}

Result<sim::SimWorldOptions> WorldOptions(long long seed, const std::string& scenario_path) {
  if (seed < 0) return Error{"--seed must be >= 0"};
  sim::SimWorldOptions options;
  options.SetSeed(static_cast<std::uint64_t>(seed));
  if (!scenario_path.empty()) {
    if (Status s = sim::ApplyScenarioFile(scenario_path, options); !s.ok) return Error{s.message};
  }
  if (Status s = options.Validate(); !s.ok) return Error{s.message};
  return options;
}

json TruthJson(const sim::SimWorld& world, long long seed) {
  return {{"format", "holonav.sim-truth.v1"},
          {"seed", seed},
          {"head_T_device", io::PoseToJson(world.hololens.Options().head_T_device)},
          {"map_T_world", io::PoseToJson(world.hololens.Options().MapTWorld())}};
}

int CalibLog(const tools::Args& args) {
  const std::string method = OrUsage(args.Required("method"));
  if (method != "two-rotation" && method != "horizontal") {
    throw UsageError{"--method must be two-rotation or horizontal, not \"" + method + "\""};
  }
  const long long seed = OrUsage(args.Integer("seed", 1));
  const std::string out = OrUsage(args.Required("out"));
  const std::string truth = OrUsage(args.Required("truth"));
  auto options = WorldOptions(seed, args.Get("scenario"));
  if (!options) return Fail(options.error());
  sim::SimWorld world(*options);
  behavior::CalibrationMotions motions(world.pepper, world.clock, world.feed, {});
  auto progress = [](const behavior::Progress& p) {
    std::fprintf(stderr, "  [%3.0f%%] %s\n", 100.0 * p.fraction, p.step.c_str());
  };
  auto log = method == "two-rotation" ? motions.RunTwoRotation(progress, nullptr)
                                      : motions.RunHorizontal(progress, nullptr);
  if (!log) return Fail("calibration motions failed: " + log.error());
  if (Status s = common::WriteFileAtomically(out, io::CalibrationLogToJson(*log).dump(2) + "\n");
      !s.ok) {
    return Fail(s.message);
  }
  if (Status s = common::WriteFileAtomically(truth, TruthJson(world, seed).dump(2) + "\n"); !s.ok) {
    return Fail(s.message);
  }
  std::cout << "wrote " << out << " (" << log->stations.size() << " stations, "
            << log->transitions.size() << " transitions, " << world.pepper.Now()
            << " s simulated) and " << truth << "\n";
  return 0;
}

int Stream(const tools::Args& args) {
  const std::string scenario = OrUsage(args.Required("scenario"));
  if (scenario != "shake" && scenario != "drive") {
    throw UsageError{"--scenario must be shake or drive, not \"" + scenario + "\""};
  }
  const double seconds = OrUsage(args.Number("seconds", 20.0));
  if (!(seconds > 0.0 && seconds <= 3600.0)) throw UsageError{"--seconds must be in (0, 3600]"};
  const long long seed = OrUsage(args.Integer("seed", 1));
  const std::string out_path = OrUsage(args.Required("out"));
  const std::string truth_path = OrUsage(args.Required("truth"));
  auto options = WorldOptions(seed, args.Get("scenario-file"));
  if (!options) return Fail(options.error());
  sim::SimWorld world(*options);
  world.pepper.wakeUp();

  std::ostringstream stream, truth;
  truth << "robot_time,device_stamp,x,y,yaw\n";
  truth.precision(10);
  stream.precision(10);
  world.hololens.SetListener([&](const sim::DeviceMeasurement& m) {
    stream << io::StreamLine(m.sample) << "\n";
    const Eigen::Isometry3d& map_T_foot = m.true_map_T_foot;
    truth << m.true_time_s << "," << m.sample.stamp << "," << map_T_foot.translation().x() << ","
          << map_T_foot.translation().y() << "," << *geometry::YawOnFloor(map_T_foot) << "\n";
  });
  double next_robot_sample = 0.0;
  const double t_end = world.pepper.Now() + seconds;
  world.pepper.AddStepListener([&](double now) {
    if (now + 1e-9 < next_robot_sample) return;
    next_robot_sample = now + 0.01;  // 100 Hz
    localization::RobotSample r;
    r.stamp = now;
    r.head_T_foot = world.pepper.MeasuredHeadTFoot();
    r.odom_T_foot = world.pepper.OdomTFoot();
    stream << io::StreamLine(r) << "\n";
  });
  if (scenario == "shake") {
    // The paper's Fig. 6: the foot still, the head shaken violently.
    world.pepper.AddStepListener([&](double now) {
      const double t = now;
      world.pepper.setAngles(
          {"HeadYaw", "HeadPitch"},
          {1.0 * std::sin(2.0 * M_PI * 1.2 * t), 0.5 * std::sin(2.0 * M_PI * 1.5 * t)}, 1.0);
    });
    world.pepper.Advance(seconds);
  } else {
    // A rectangular route (3 m x 2 m, counter-clockwise), the head looking around gently.
    world.pepper.AddStepListener([&](double now) {
      world.pepper.setAngles({"HeadYaw"}, {0.3 * std::sin(2.0 * M_PI * 0.2 * now)}, 0.5);
    });
    world.pepper.SetInterruptCheck([&] { return world.pepper.Now() >= t_end; });
    const double legs[][3] = {
        {3.0, 0.0, 0.0}, {0.0, 0.0, M_PI / 2}, {2.0, 0.0, 0.0}, {0.0, 0.0, M_PI / 2}};
    for (int k = 0; world.pepper.Now() < t_end; ++k) {
      const double* leg = legs[k % 4];
      world.pepper.moveTo(leg[0], leg[1], leg[2]);
    }
    world.pepper.SetInterruptCheck(nullptr);
    if (world.pepper.Now() < t_end) world.pepper.Advance(t_end - world.pepper.Now());
  }
  if (Status s = common::WriteFileAtomically(out_path, stream.str()); !s.ok) return Fail(s.message);
  if (Status s = common::WriteFileAtomically(truth_path, truth.str()); !s.ok)
    return Fail(s.message);
  std::cout << "wrote " << out_path << " and " << truth_path << " (" << seconds << " s of "
            << scenario << ")\n";
  return 0;
}

int Mesh(const tools::Args& args) {
  const std::string map_path = OrUsage(args.Required("map"));
  const long long seed = OrUsage(args.Integer("seed", 1));
  const std::string out = OrUsage(args.Required("out"));
  const std::string floor = OrUsage(args.Required("floor"));
  const std::string truth = OrUsage(args.Required("truth"));
  auto options = WorldOptions(seed, args.Get("scenario"));
  if (!options) return Fail(options.error());
  auto grid = nav::LoadMapServerMap(map_path);
  if (!grid) return Fail(grid.error());
  const Eigen::Isometry3d map_T_world = options->hololens.MapTWorld();
  const geometry::TriangleMesh mesh =
      sim::MakeSpatialMesh(*grid, map_T_world.inverse(Eigen::Isometry), options->mesh);
  const Eigen::Vector4d plane(0.0, 0.0, 1.0, options->hololens.world_origin_height_m);
  json truth_json = {{"format", "holonav.sim-truth.v1"},
                     {"seed", seed},
                     {"map_T_world", io::PoseToJson(map_T_world)}};
  for (auto [path, text] :
       {std::pair{out, io::MeshToJson(mesh).dump()},
        std::pair{floor, io::PlaneToJson(plane).dump()}, std::pair{truth, truth_json.dump(2)}}) {
    if (Status s = common::WriteFileAtomically(path, text + "\n"); !s.ok) return Fail(s.message);
  }
  std::cout << "wrote " << out << " (" << mesh.vertices.size() << " vertices, "
            << mesh.triangles.size() << " triangles), " << floor << " and " << truth << "\n";
  return 0;
}

int Demo(const tools::Args& args) {
  const double seconds = OrUsage(args.Number("seconds", 12.0));
  if (!(seconds > 0.0 && seconds <= 3600.0)) throw UsageError{"--seconds must be in (0, 3600]"};
  const long long seed = OrUsage(args.Integer("seed", 1));
  auto options = WorldOptions(seed, "");
  if (!options) return Fail(options.error());
  options->pepper.real_time = args.Has("real-time");
  sim::SimWorld world(*options);
  auto report = [&](const std::string& what) {
    const Eigen::Isometry3d map_T_foot = world.pepper.TrueMapTFoot();
    const auto latest = world.feed.Latest();
    std::printf("t=%6.2f s  %-28s foot (%.3f, %.3f, %5.1f deg)  head yaw %+.2f  device %s\n",
                world.pepper.Now(), what.c_str(), map_T_foot.translation().x(),
                map_T_foot.translation().y(), *geometry::YawOnFloor(map_T_foot) * 180.0 / M_PI,
                world.pepper.getAngles({"HeadYaw"}, true)[0],
                latest ? (latest->tracking_ok ? "tracking" : "lost") : "silent");
  };
  std::printf(
      "Simulated Pepper with a HoloLens (seed %lld); the mount is the paper's Table-1 mean.\n",
      seed);
  world.pepper.wakeUp();
  report("woke up");
  world.pepper.angleInterpolationWithSpeed({"HeadYaw"}, {0.7}, 0.2);
  report("turned head left");
  world.pepper.angleInterpolationWithSpeed({"HeadYaw", "HeadPitch"}, {0.0, -0.35}, 0.2);
  report("nodded");
  world.pepper.angleInterpolationWithSpeed({"HeadYaw", "HeadPitch"}, {0.0, 0.0}, 0.2);
  world.pepper.moveTo(1.0, 0.0, 0.0);
  report("drove 1 m forward");
  world.pepper.moveTo(0.0, 0.0, M_PI / 2);
  report("turned 90 deg");
  if (world.pepper.Now() < seconds) world.pepper.Advance(seconds - world.pepper.Now());
  const Eigen::Vector3d drift = world.hololens.DriftPosition();
  std::printf("odometry (%.3f, %.3f)  HoloLens drift %.1f mm  collisions %d\n",
              world.pepper.getRobotPosition(true)[0], world.pepper.getRobotPosition(true)[1],
              drift.norm() * 1000.0, world.pepper.CollisionCount());
  return 0;
}

int Main(int argc, char** argv) {
  if (argc < 2 || std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h") {
    std::cout << kUsage;
    return argc < 2 ? 2 : 0;
  }
  const std::string command = argv[1];
  try {
    if (command == "calib-log") {
      return CalibLog(OrUsage(
          tools::Args::Parse(argc, argv, 2, {"method", "seed", "scenario", "out", "truth"}, {})));
    }
    if (command == "stream") {
      return Stream(OrUsage(tools::Args::Parse(
          argc, argv, 2, {"scenario", "seconds", "seed", "scenario-file", "out", "truth"}, {})));
    }
    if (command == "mesh") {
      return Mesh(OrUsage(tools::Args::Parse(
          argc, argv, 2, {"map", "seed", "scenario", "out", "floor", "truth"}, {})));
    }
    if (command == "demo") {
      return Demo(OrUsage(tools::Args::Parse(argc, argv, 2, {"seconds", "seed"}, {"real-time"})));
    }
    throw UsageError{"unknown command \"" + command + "\""};
  } catch (const UsageError& e) {
    std::cerr << "holonav-sim: " << e.message << "\n" << kUsage;
    return 2;
  }
}

}  // namespace
}  // namespace holonav

int main(int argc, char** argv) {
  try {
    return holonav::Main(argc, argv);
  } catch (const std::exception& e) {  // the one boundary: a bug or an SDK error
    std::cerr << "holonav-sim: internal error: " << e.what() << "\n";
    return 1;
  }
}
