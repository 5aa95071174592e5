// The HoloNav service on the mocked SDK (the service issue's "done when"): calibrations run as
// robot behaviors end within the calibration targets of the true mount; cancel leaves the robot
// still and the calibration file byte-identical; a kill during a write leaves the old or the new
// file; methods in the wrong state return their documented errors; a goal is reached.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <random>
#include <thread>

#include "common/atomic_file.h"
#include "geometry/rigid_transform.h"
#include "io/calibration_json.h"
#include "io/json_fields.h"
#include "service/holonav_service.h"
#include "service/service_config.h"
#include "service/sim_service.h"
#include "service/status_json.h"
#include "test_dir.h"

namespace holonav::service {
namespace {

using Eigen::Isometry3d;
using Eigen::Vector3d;

const std::string kWillow = std::string(HOLONAV_SHARED_DATA) + "/maps/willow-2010-02-18-0.10.yaml";

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

/// Translation (m) and rotation (rad) between two mounts.
std::pair<double, double> MountError(const Isometry3d& a, const Isometry3d& b) {
  const Isometry3d e = a.inverse(Eigen::Isometry) * b;
  return {e.translation().norm(), geometry::ToRotationVector(geometry::RotationOf(e)).norm()};
}

struct Fixture {
  explicit Fixture(const std::string& name, std::uint64_t seed = 5,
                   Vector3d initial = Vector3d(40.0, 45.0, -2.0)) {
    dir = holonav::testing::FreshTestDir(name);
    options.map_yaml = kWillow;
    options.calibration_path = dir + "/calibration.json";
    sim.seed = seed;
    sim.initial_map_pose = initial;
  }
  void Start() {
    auto created = SimService::Create(options, sim);
    ASSERT_TRUE(created.ok()) << created.error();
    s = std::move(created).value();
    s->RunFor(2.0);  // the device connects and streams
  }
  HoloNavService& service() { return s->Service(); }
  Isometry3d TrueMount() { return s->World().hololens.Options().head_T_device; }
  Vector3d TruePose() { return geometry::ToPlanar(s->World().pepper.TrueMapTFoot()); }
  /// Aligns from a guess off the truth by (0.3 m, -0.2 m, 0.1 rad).
  void Align() {
    const Vector3d guess = TruePose() + Vector3d(0.3, -0.2, 0.1);
    auto aligned = service().SetInitialPose(guess.x(), guess.y(), guess.z());
    ASSERT_TRUE(aligned.ok()) << aligned.error();
    s->RunFor(0.5);  // localized on the new alignment
  }
  bool CalibrationRunning() {
    return service().GetCalibration().state == CalibrationState::kRunning;
  }
  std::vector<std::string> EventsNamed(const std::string& name) {
    std::vector<std::string> out;
    for (const auto& [n, v] : s->World().memory.RaisedEvents()) {
      if (n == name) out.push_back(v.dump());
    }
    return out;
  }

  std::string dir;
  ServiceOptions options;
  SimServiceOptions sim;
  std::unique_ptr<SimService> s;
};

TEST(Service, StartsWaitingThenNeedsCalibration) {
  Fixture f("start");
  auto created = SimService::Create(f.options, f.sim);
  ASSERT_TRUE(created.ok()) << created.error();
  EXPECT_EQ((*created)->Service().GetStatus().state, "waiting_for_device");
  (*created)->RunFor(1.0);
  const ServiceStatus status = (*created)->Service().GetStatus();
  EXPECT_EQ(status.state, "needs_calibration") << status.reason;
  EXPECT_TRUE(status.device.connected);
  EXPECT_EQ(status.device.tracking, "PositionalTrackingActive");
  // Each transition was an event with a reason.
  std::vector<std::string> states;
  for (const auto& [name, value] : (*created)->World().memory.RaisedEvents()) {
    if (name != "HoloNav/Status") continue;
    EXPECT_FALSE(value["reason"].get<std::string>().empty());
    if (states.empty() || states.back() != value["state"]) states.push_back(value["state"]);
  }
  EXPECT_EQ(states, (std::vector<std::string>{"waiting_for_device", "needs_calibration"}));
}

TEST(Service, TwoRotationCalibrationOnTheRobotMeetsTheTarget) {
  Fixture f("two-rotation");
  f.Start();
  ASSERT_TRUE(f.service().Calibrate("two-rotation").ok);
  EXPECT_EQ(f.service().GetStatus().state, "calibrating");
  ASSERT_TRUE(f.s->RunUntil([&] { return !f.CalibrationRunning(); }, 180.0));
  const CalibrationStatus c = f.service().GetCalibration();
  ASSERT_EQ(c.state, CalibrationState::kDone) << c.last_error;
  const auto [translation, rotation] = MountError(c.result->head_T_device, f.TrueMount());
  // One run against the benchmark's 100-seed p95 (1.51 mm, 2.23 mrad, the app's floor plane
  // with its documented error): the target is on the median (1 mm), a single run must stay
  // within the spread.
  EXPECT_LT(translation, 0.0015);
  EXPECT_LT(rotation, 0.0025);
  EXPECT_TRUE(c.result->stddev_translation_m.allFinite());
  // Persisted, and loaded again by a new service.
  auto doc = io::ReadJsonFile(f.options.calibration_path);
  ASSERT_TRUE(doc.ok()) << doc.error();
  auto saved = io::HeadTDeviceFromCalibrationJson(*doc);
  ASSERT_TRUE(saved.ok());
  EXPECT_LT(MountError(*saved, c.result->head_T_device).first, 1e-9);
  // The head moves measured the encoders' lag, which the file keeps for the localizer's prior
  // (the simulated robot's lag is 60 ms).
  auto lag = io::EncoderLagFromCalibrationJson(*doc);
  ASSERT_TRUE(lag.ok()) << lag.error();
  ASSERT_TRUE(lag->has_value());
  EXPECT_NEAR((*lag)->lag_s, 0.060, 4.0 * (*lag)->sigma_s);
  EXPECT_LT((*lag)->sigma_s, 0.010);
  // Progress: monotonic, every step named, ending at 1.
  double last = -1.0;
  const auto progress = f.EventsNamed("HoloNav/CalibrationProgress");
  ASSERT_GE(progress.size(), 12u);
  for (const std::string& text : progress) {
    const auto j = nlohmann::json::parse(text);
    EXPECT_GE(j["fraction"].get<double>(), last);
    last = j["fraction"];
    EXPECT_FALSE(j["step"].get<std::string>().empty());
  }
  EXPECT_EQ(last, 1.0);
  EXPECT_EQ(f.service().GetStatus().state, "needs_alignment");
  auto again = SimService::Create(f.options, f.sim);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ((*again)->Service().GetCalibration().state, CalibrationState::kDone);
}

TEST(Service, HorizontalCalibrationChecksFreeSpaceThenMeetsTheTarget) {
  // Facing so that after the two spins (2 x 1.5 rad) the drives go down the corridor, where it
  // leaves 0.5 m to the walls' cells along the drives (the check needs 0.35 m: the 0.25 m base
  // and 0.10 m; at (40, 45) the 1 m drive passes 0.39 m from a wall, too close to rely on).
  Fixture f("horizontal", 6, Vector3d(40.0, 44.5, -1.98 - 3.0));
  f.Start();
  const Status before = f.service().Calibrate("horizontal");
  EXPECT_FALSE(before.ok);
  EXPECT_NE(before.message.find("align"), std::string::npos) << before.message;
  f.Align();
  const Status started = f.service().Calibrate("horizontal");
  ASSERT_TRUE(started.ok) << started.message;
  ASSERT_TRUE(f.s->RunUntil([&] { return !f.CalibrationRunning(); }, 240.0));
  const CalibrationStatus c = f.service().GetCalibration();
  ASSERT_EQ(c.state, CalibrationState::kDone) << c.last_error;
  const auto [translation, rotation] = MountError(c.result->head_T_device, f.TrueMount());
  // Against the 100-seed p95 (2.3 mm, 8.5 mrad): docs/benchmarks.md.
  EXPECT_LT(translation, 0.003);
  EXPECT_LT(rotation, 0.010);
  EXPECT_EQ(f.s->World().pepper.CollisionCount(), 0);
}

TEST(Service, HorizontalCalibrationRefusesWhenTheDriveWouldHitAWall) {
  // Facing so that after the spins the robot would drive east, into a wall.
  Fixture f("horizontal-wall", 7, Vector3d(40.0, 45.0, 0.0 - 3.0));  // a wall 1 m east
  f.Start();
  f.Align();
  const Status s = f.service().Calibrate("horizontal");
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.message.find("no room to drive"), std::string::npos) << s.message;
  EXPECT_EQ(f.service().GetCalibration().state, CalibrationState::kNone);
}

TEST(Service, CancelStopsTheRobotAndKeepsTheCalibrationFileByteIdentical) {
  Fixture f("cancel");
  f.Start();
  ASSERT_TRUE(f.service().Calibrate("two-rotation").ok);
  ASSERT_TRUE(f.s->RunUntil([&] { return !f.CalibrationRunning(); }, 180.0));
  const std::string before = Slurp(f.options.calibration_path);
  ASSERT_FALSE(before.empty());
  const Isometry3d mount_before = f.service().GetCalibration().result->head_T_device;

  for (const char* method : {"two-rotation", "horizontal"}) {
    SCOPED_TRACE(method);
    if (std::string(method) == "horizontal") {
      // Re-start facing down the corridor so that the drive is allowed.
      f.s.reset();
      f.sim.initial_map_pose = Vector3d(40.0, 45.0, -1.98 - 3.0);
      f.Start();
      f.Align();
    }
    ASSERT_TRUE(f.service().Calibrate(method).ok);
    // Cancel from another thread while the robot moves (2.5 s in: the head is turning, or the
    // base spinning).
    const double cancel_at = f.s->World().pepper.Now() + 2.5;
    std::atomic<bool> cancel_sent{false};
    std::thread canceller;
    f.s->World().pepper.AddStepListener([&](double now) {
      if (now >= cancel_at && !cancel_sent.exchange(true)) {
        canceller = std::thread([&] { EXPECT_TRUE(f.service().CancelCalibration().ok); });
        canceller.join();
      }
    });
    ASSERT_TRUE(f.s->RunUntil([&] { return !f.CalibrationRunning(); }, 60.0));
    const double cancelled_at = f.s->World().pepper.Now();
    EXPECT_LT(cancelled_at - cancel_at, 0.1) << "the sequence returns at once";
    const CalibrationStatus c = f.service().GetCalibration();
    EXPECT_EQ(c.state, CalibrationState::kDone);
    EXPECT_EQ(c.last_error, "cancelled");
    EXPECT_LT(MountError(c.result->head_T_device, mount_before).first, 1e-12);
    EXPECT_EQ(Slurp(f.options.calibration_path), before);
    // Still: after the base has decelerated, neither the head nor the base moves.
    f.s->RunFor(2.0);
    const auto joints = f.s->World().pepper.TrueJoints();
    const Vector3d pose = f.TruePose();
    f.s->RunFor(1.0);
    const auto later = f.s->World().pepper.TrueJoints();
    for (std::size_t i = 0; i < joints.size(); ++i) EXPECT_NEAR(joints[i], later[i], 1e-3) << i;
    EXPECT_LT((f.TruePose() - pose).norm(), 1e-3);
  }
}

TEST(Service, AFailedCalibrationKeepsThePreviousOne) {
  Fixture f("failed");
  f.Start();
  // Drop the device: the sequence cannot find still HoloLens poses.
  f.s->SetDeviceSink({});
  const double settle = f.options.motions.settle_timeout_s;
  f.s->RunFor(f.options.device_timeout_s + 0.1);
  EXPECT_FALSE(f.service().Calibrate("two-rotation").ok) << "no device: refused at once";
  EXPECT_EQ(f.service().GetStatus().state, "waiting_for_device");
  f.s->SetDeviceSink(f.s->InProcessSink());
  f.s->RunFor(0.5);
  ASSERT_TRUE(f.service().Calibrate("two-rotation").ok);
  // The app goes away mid-way (the sequence blocks the robot loop: switch from the world).
  const double drop_at = f.s->World().pepper.Now() + 3.0;
  f.s->World().pepper.AddStepListener([&](double now) {
    if (now >= drop_at) f.s->SetDeviceSink({});
  });
  ASSERT_TRUE(f.s->RunUntil([&] { return !f.CalibrationRunning(); }, settle + 60.0));
  const CalibrationStatus c = f.service().GetCalibration();
  EXPECT_EQ(c.state, CalibrationState::kNone);
  EXPECT_NE(c.last_error.find("HoloLens"), std::string::npos) << c.last_error;
  EXPECT_FALSE(std::filesystem::exists(f.options.calibration_path));
  EXPECT_FALSE(f.EventsNamed("HoloNav/Error").empty());
}

TEST(Service, MethodsInTheWrongStateReturnTheDocumentedErrors) {
  Fixture f("wrong-state");
  f.Start();
  HoloNavService& s = f.service();
  auto has = [](const Status& st, const std::string& text) {
    return !st.ok && st.message.find(text) != std::string::npos;
  };
  EXPECT_TRUE(has(s.Calibrate("spin"), "unknown method"));
  EXPECT_TRUE(has(s.CancelCalibration(), "no calibration is running"));
  EXPECT_TRUE(has(s.NavigateTo(33.0, 29.0, 0.0), "not calibrated"));
  EXPECT_TRUE(has(s.NavigateTo(1e6, 0.0, 0.0), "outside the floor map"));
  EXPECT_TRUE(has(s.NavigateTo(0.5, 0.5, 0.0), "in an obstacle"));
  EXPECT_TRUE(has(s.NavigateTo(NAN, 0.0, 0.0), "finite"));
  EXPECT_FALSE(s.GetRobotPositionInMap().ok());
  EXPECT_FALSE(s.SetInitialPose(-1e4, 0.0, 0.0).ok());
  EXPECT_FALSE(s.GetPairingCode().ok()) << "no bridge in this test";
  ASSERT_TRUE(s.Calibrate("two-rotation").ok);
  EXPECT_TRUE(has(s.Calibrate("two-rotation"), "already running"));
  EXPECT_TRUE(has(s.NavigateTo(33.0, 29.0, 0.0), "calibration is running"));
  EXPECT_FALSE(s.SetInitialPose(40.0, 45.0, 0.0).ok());
  ASSERT_TRUE(f.s->RunUntil([&] { return !f.CalibrationRunning(); }, 180.0));
  EXPECT_TRUE(has(s.NavigateTo(33.0, 29.0, 0.0), "not aligned"));
  f.Align();
  EXPECT_TRUE(f.s->RunUntil([&] { return s.GetStatus().state == "idle"; }, 2.0))
      << s.GetStatus().state << ": " << s.GetStatus().reason;
  ASSERT_TRUE(s.NavigateTo(33.0, 29.0, 0.0).ok);
  f.s->RunFor(1.0);
  EXPECT_EQ(s.GetStatus().state, "navigating");
  EXPECT_TRUE(has(s.Calibrate("two-rotation"), "navigating"));
  EXPECT_FALSE(s.SetInitialPose(40.0, 45.0, 0.0).ok());
  // Stop acts within one robot period and the base comes to rest.
  EXPECT_TRUE(s.Stop().ok);
  f.s->RunFor(0.05);
  EXPECT_EQ(s.GetStatus().navigation.state, NavigationState::kIdle);
  EXPECT_EQ(s.GetStatus().navigation.last_result, "stopped");
  f.s->RunFor(2.0);
  const auto v = f.s->World().pepper.getRobotVelocity();
  EXPECT_LT(std::hypot(v[0], v[1]), 1e-6);
}

TEST(Service, NavigatesFromTheCorridorIntoARoomOnTheLocalizedPose) {
  Fixture f("navigate");
  f.Start();
  ASSERT_TRUE(f.service().Calibrate("two-rotation").ok);
  ASSERT_TRUE(f.s->RunUntil([&] { return !f.CalibrationRunning(); }, 180.0));
  f.Align();
  const Vector3d goal(25.0, 18.0, 1.0);  // the room at the corridor's end
  const Status started = f.service().NavigateTo(goal.x(), goal.y(), goal.z());
  ASSERT_TRUE(started.ok) << started.message;
  double max_error = 0.0;
  const bool done = f.s->RunUntil(
      [&] {
        const auto p = f.service().GetRobotPositionInMap();
        if (p.ok()) max_error = std::max(max_error, (p->head<2>() - f.TruePose().head<2>()).norm());
        return f.service().GetStatus().navigation.state == NavigationState::kIdle;
      },
      300.0);
  ASSERT_TRUE(done);
  const ServiceStatus status = f.service().GetStatus();
  EXPECT_EQ(status.navigation.last_result, "goal reached");
  const Vector3d truth = f.TruePose();
  EXPECT_LT((truth.head<2>() - goal.head<2>()).norm(), 0.10 + 0.05);  // tolerance + localization
  EXPECT_LT(std::abs(geometry::WrapAngle(truth.z() - goal.z())), 0.10 + 0.05);
  EXPECT_LT(max_error, 0.10);
  EXPECT_EQ(f.s->World().pepper.CollisionCount(), 0);
  const auto reached = f.EventsNamed("HoloNav/GoalReached");
  ASSERT_EQ(reached.size(), 1u);
  EXPECT_TRUE(nlohmann::json::parse(reached[0])["reached"].get<bool>());
}

TEST(Service, ADisconnectedDeviceStopsTheRobotWithin200msAndReconnectingResumes) {
  Fixture f("disconnect");
  f.Start();
  ASSERT_TRUE(f.service().Calibrate("two-rotation").ok);
  ASSERT_TRUE(f.s->RunUntil([&] { return !f.CalibrationRunning(); }, 180.0));
  f.Align();
  ASSERT_TRUE(f.service().NavigateTo(25.0, 18.0, 1.0).ok);
  f.s->RunFor(5.0);
  ASSERT_EQ(f.service().GetStatus().state, "navigating");
  // The app goes away: the last pose has arrived by now.
  f.s->SetDeviceSink({});
  const double dropped = f.s->World().pepper.Now();
  ASSERT_TRUE(f.s->RunUntil(
      [&] { return f.service().GetStatus().navigation.state == NavigationState::kPaused; }, 1.0));
  EXPECT_LE(f.s->World().pepper.Now() - dropped, 0.2);
  const ServiceStatus paused = f.service().GetStatus();
  EXPECT_EQ(paused.state, "lost");
  EXPECT_EQ(paused.localization.state, "lost") << paused.localization.reason;
  EXPECT_NE(paused.reason.find("paused"), std::string::npos) << paused.reason;
  f.s->RunFor(3.0);  // the base decelerates and stays still while lost
  const Vector3d held = f.TruePose();
  f.s->RunFor(1.0);
  EXPECT_LT((f.TruePose() - held).norm(), 1e-3);
  EXPECT_EQ(f.s->World().pepper.CollisionCount(), 0)
      << "stopping took " << (held - f.TruePose()).norm();
  // The app comes back: nothing restarts, the same goal is reached.
  f.s->SetDeviceSink(f.s->InProcessSink());
  ASSERT_TRUE(f.s->RunUntil(
      [&] { return f.service().GetStatus().navigation.state == NavigationState::kNavigating; },
      2.0));
  ASSERT_TRUE(f.s->RunUntil(
      [&] { return f.service().GetStatus().navigation.state == NavigationState::kIdle; }, 300.0));
  EXPECT_EQ(f.service().GetStatus().navigation.last_result, "goal reached");
  EXPECT_EQ(f.s->World().pepper.CollisionCount(), 0);
}

TEST(Service, AStalledLaserSlowsThenStopsTheRobotWithAReasonAndItResumes) {
  Fixture f("stalled-laser");
  f.Start();
  ASSERT_TRUE(f.service().Calibrate("two-rotation").ok);
  ASSERT_TRUE(f.s->RunUntil([&] { return !f.CalibrationRunning(); }, 180.0));
  f.Align();
  ASSERT_TRUE(f.service().NavigateTo(25.0, 18.0, 1.0).ok);
  f.s->RunFor(4.0);
  ASSERT_EQ(f.service().GetStatus().navigation.sensors, "ok");
  // The lasers' driver stops: their last values stay in ALMemory.
  f.s->Site().BaseSensors().SetStalled(true);
  ASSERT_TRUE(
      f.s->RunUntil([&] { return f.service().GetStatus().navigation.sensors == "slow"; }, 2.0));
  ASSERT_TRUE(
      f.s->RunUntil([&] { return f.service().GetStatus().navigation.sensors == "stalled"; }, 3.0));
  f.s->RunFor(2.0);  // the base decelerates
  const Vector3d held = f.TruePose();
  f.s->RunFor(1.0);
  EXPECT_LT((f.TruePose() - held).norm(), 1e-3) << "the robot kept moving without its lasers";
  const ServiceStatus stalled = f.service().GetStatus();
  EXPECT_EQ(stalled.navigation.state, NavigationState::kNavigating);
  EXPECT_NE(stalled.navigation.waiting.find("lasers have not updated"), std::string::npos)
      << stalled.navigation.waiting;
  EXPECT_NE(StatusToJson(stalled).dump().find("\"sensors\":\"stalled\""), std::string::npos);
  // The driver comes back: the same goal is reached.
  f.s->Site().BaseSensors().SetStalled(false);
  ASSERT_TRUE(f.s->RunUntil(
      [&] { return f.service().GetStatus().navigation.state == NavigationState::kIdle; }, 300.0));
  EXPECT_EQ(f.service().GetStatus().navigation.last_result, "goal reached");
  EXPECT_EQ(f.service().GetStatus().navigation.sensors, "ok");
  EXPECT_EQ(f.s->World().pepper.CollisionCount(), 0);
}

TEST(Service, ABrokenCalibrationFileIsReportedAndKeptUntilReplaced) {
  Fixture f("broken-file");
  ASSERT_TRUE(common::WriteFileAtomically(f.options.calibration_path, "{\"format\": 3").ok);
  f.Start();
  const CalibrationStatus c = f.service().GetCalibration();
  EXPECT_EQ(c.state, CalibrationState::kNone);
  EXPECT_NE(c.last_error.find("unusable"), std::string::npos) << c.last_error;
  EXPECT_EQ(f.EventsNamed("HoloNav/Error").size(), 1u);
  EXPECT_EQ(Slurp(f.options.calibration_path), "{\"format\": 3");
}

// A kill at a random moment during repeated saves leaves the old or the new file, whole.
TEST(Service, AKillDuringTheWriteLeavesTheOldOrTheNewFile) {
  const std::string dir = holonav::testing::FreshTestDir();
  const std::string path = dir + "/calibration.json";
  const std::string a = std::string(400000, 'a') + "\n";
  const std::string b = std::string(400000, 'b') + "\n";
  ASSERT_TRUE(common::WriteFileAtomically(path, a).ok);
  std::mt19937 random(7);
  for (int trial = 0; trial < 20; ++trial) {
    const pid_t child = fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      for (int i = 0;; ++i) (void)common::WriteFileAtomically(path, i % 2 ? a : b);
    }
    std::this_thread::sleep_for(std::chrono::microseconds(200 + random() % 5000));
    kill(child, SIGKILL);
    int status = 0;
    waitpid(child, &status, 0);
    const std::string now = Slurp(path);
    EXPECT_TRUE(now == a || now == b) << "trial " << trial << ": " << now.size() << " bytes";
  }
}

TEST(ServiceConfig, DefaultsUnknownKeysAndBadValues) {
  auto ok = ConfigFromJson(nlohmann::json{{"map", "maps/x.yaml"}}, "/robot/holonav");
  ASSERT_TRUE(ok.ok()) << ok.error();
  EXPECT_EQ(ok->service.map_yaml, "/robot/holonav/maps/x.yaml");
  EXPECT_EQ(ok->bridge.port, 9090);
  EXPECT_EQ(ok->http.port, 8080);
  EXPECT_EQ(ok->service.dwa.goal_tolerance_m, 0.05);
  EXPECT_DOUBLE_EQ(ok->service.costmap.inscribed_radius_m, 0.35);  // 0.25 m + 0.10 m padding
  auto obstacles = ConfigFromJson(
      nlohmann::json{{"map", "m.yaml"},
                     {"robot", {{"radius_m", 0.3}, {"footprint_padding_m", 0.05}}},
                     {"obstacles", {{"blocked_wait_s", 5}, {"sensor_stop_after_s", 2}}}},
      "");
  ASSERT_TRUE(obstacles.ok()) << obstacles.error();
  EXPECT_DOUBLE_EQ(obstacles->service.costmap.inscribed_radius_m, 0.35);
  EXPECT_EQ(obstacles->service.navigation.blocked_wait_s, 5.0);
  EXPECT_EQ(obstacles->service.sensor_stop_after_s, 2.0);
  auto error = [](const nlohmann::json& j) { return ConfigFromJson(j, "").error(); };
  EXPECT_NE(error({{"map", "m.yaml"}, {"obstacles", {{"sensor_stop_after_s", 0.2}}}})
                .find("sensor_stop_after_s must be >="),
            std::string::npos);
  EXPECT_NE(error({{"map", "m.yaml"}, {"obstacles", {{"decay", 1}}}}).find("unknown key"),
            std::string::npos);
  EXPECT_NE(error(nlohmann::json::object()).find("map: missing"), std::string::npos);
  EXPECT_NE(error({{"map", "m.yaml"}, {"brigde", {}}}).find("brigde: unknown key"),
            std::string::npos);
  EXPECT_NE(error({{"map", "m.yaml"}, {"bridge", {{"port", 70000}}}}).find("bridge.port"),
            std::string::npos);
  EXPECT_NE(error({{"map", "m.yaml"}, {"robot", {{"max_speed", "fast"}}}}).find("robot.max_speed"),
            std::string::npos);
  EXPECT_NE(error({{"map", "m.yaml"}, {"bridge", {{"tls_certificate", "c.pem"}}}}).find("together"),
            std::string::npos);
  EXPECT_NE(
      error({{"map", "m.yaml"}, {"bridge", {{"auth_timeout_s", 0}}}}).find("bridge.auth_timeout_s"),
      std::string::npos);
  EXPECT_NE(
      error({{"map", "m.yaml"}, {"http", {{"max_connections", 0}}}}).find("http.max_connections"),
      std::string::npos);
  auto limits =
      ConfigFromJson({{"map", "m.yaml"},
                      {"bridge", {{"auth_timeout_s", 30}, {"max_connections", 16}}},
                      {"http", {{"request_timeout_s", 5}, {"max_connections_per_address", 4}}}},
                     "");
  ASSERT_TRUE(limits.ok()) << limits.error();
  EXPECT_EQ(limits->bridge.auth_timeout_s, 30.0);
  EXPECT_EQ(limits->bridge.max_connections, 16);
  EXPECT_EQ(limits->bridge.max_connections_per_address, 8) << "the default";
  EXPECT_EQ(limits->http.request_timeout_s, 5.0);
  EXPECT_EQ(limits->http.max_connections_per_address, 4);
  EXPECT_NE(LoadConfig("/nonexistent/holonav.json").error().find("/nonexistent/holonav.json"),
            std::string::npos);
}

// The encoder lag's prior: the config's, and a calibration file's measured one over it.
TEST(ServiceConfig, TheLagPriorFromTheConfigAndFromACalibrationFile) {
  auto config =
      ConfigFromJson({{"map", "m.yaml"},
                      {"localization", {{"encoder_lag_s", 0.08}, {"encoder_lag_sigma_s", 0.01}}}},
                     "");
  ASSERT_TRUE(config.ok()) << config.error();
  EXPECT_EQ(config->service.localizer.lag.prior_s, 0.08);
  EXPECT_EQ(config->service.localizer.lag.prior_sigma_s, 0.01);
  auto error = [](const nlohmann::json& j) { return ConfigFromJson(j, "").error(); };
  EXPECT_NE(error({{"map", "m.yaml"}, {"localization", {{"encoder_lag_s", 2.0}}}})
                .find("localization.encoder_lag_s"),
            std::string::npos);
  EXPECT_NE(error({{"map", "m.yaml"}, {"localization", {{"lag", 0.1}}}}).find("unknown key"),
            std::string::npos);

  nlohmann::json doc = {
      {"format", "holonav.calibration.v1"},
      {"status", "ok"},
      {"head_T_device",
       {{"translation", {0.1, 0.0, 0.1}}, {"rotation_xyzw", {0.0, 0.0, 0.0, 1.0}}}}};
  auto none = io::EncoderLagFromCalibrationJson(doc);
  ASSERT_TRUE(none.ok());
  EXPECT_FALSE(none->has_value());
  doc["encoder_lag"] = {{"lag_s", 0.061}, {"sigma_s", 0.002}};
  auto lag = io::EncoderLagFromCalibrationJson(doc);
  ASSERT_TRUE(lag.ok() && lag->has_value());
  EXPECT_EQ((*lag)->lag_s, 0.061);
  EXPECT_EQ((*lag)->sigma_s, 0.002);
  doc["encoder_lag"] = {{"lag_s", -1.5}, {"sigma_s", 0.002}};
  EXPECT_NE(io::EncoderLagFromCalibrationJson(doc).error().find("lag_s"), std::string::npos);
  doc["encoder_lag"] = "fast";
  EXPECT_FALSE(io::EncoderLagFromCalibrationJson(doc).ok());
}

}  // namespace
}  // namespace holonav::service
