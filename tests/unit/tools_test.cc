// The holonav-sim command line: outputs parse, bad input is a clear error and a non-zero exit.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "common/atomic_file.h"
#include "io/calibration_json.h"
#include "io/calibration_log_json.h"
#include "io/json_fields.h"
#include "io/mesh_json.h"
#include "io/pose_json.h"
#include "io/stream_json.h"
#include "test_dir.h"

namespace holonav {
namespace {

struct CommandResult {
  int status;
  std::string output;  // stdout and stderr
};

/// Runs build/module/<tool> with `args`; stdout and stderr together.
CommandResult Tool(const std::string& tool, const std::string& args) {
  const std::string command =
      std::string(HOLONAV_BINARY_DIR) + "/module/" + tool + " " + args + " 2>&1";
  FILE* pipe = ::popen(command.c_str(), "r");
  std::string output;
  char buffer[4096];
  while (std::size_t n = std::fread(buffer, 1, sizeof buffer, pipe)) output.append(buffer, n);
  const int status = ::pclose(pipe);
  return {WEXITSTATUS(status), output};
}

CommandResult Sim(const std::string& args) { return Tool("holonav-sim", args); }
CommandResult Calib(const std::string& args) { return Tool("holonav-calib", args); }
CommandResult Localize(const std::string& args) { return Tool("holonav-localize", args); }
CommandResult AlignTool(const std::string& args) { return Tool("holonav-align", args); }
CommandResult PlanTool(const std::string& args) { return Tool("holonav-plan", args); }

// A file in the running test's own directory.
std::string Tmp(const std::string& name) { return holonav::testing::TestDir() + "/" + name; }

TEST(HolonavSim, CalibLogWritesALogAndTheTruth) {
  const CommandResult run = Sim("calib-log --method two-rotation --seed 3 --out " +
                                Tmp("log.json") + " --truth " + Tmp("truth.json"));
  ASSERT_EQ(run.status, 0) << run.output;
  auto log = io::CalibrationLogFromJson(*io::ParseJson(*common::ReadFile(Tmp("log.json")), "log"));
  ASSERT_TRUE(log.ok()) << log.error();
  EXPECT_EQ(log->stations.size(), 6u);
  auto truth = io::ParseJson(*common::ReadFile(Tmp("truth.json")), "truth");
  ASSERT_TRUE(truth.ok());
  EXPECT_TRUE(truth->contains("head_T_device"));
}

TEST(HolonavSim, StreamWritesParsableJsonLinesAndTruth) {
  const CommandResult run = Sim("stream --scenario shake --seconds 2 --seed 4 --out " +
                                Tmp("s.jsonl") + " --truth " + Tmp("s.csv"));
  ASSERT_EQ(run.status, 0) << run.output;
  std::istringstream lines(*common::ReadFile(Tmp("s.jsonl")));
  std::string line;
  int device = 0, robot = 0;
  while (std::getline(lines, line)) {
    auto record = io::ParseStreamLine(line);
    ASSERT_TRUE(record.ok()) << record.error();
    (record->index() == 0 ? device : robot)++;
  }
  EXPECT_NEAR(device, 118, 3);  // 60 Hz minus the latency at the end
  EXPECT_NEAR(robot, 200, 1);   // 100 Hz
  std::istringstream truth(*common::ReadFile(Tmp("s.csv")));
  std::getline(truth, line);
  EXPECT_EQ(line, "robot_time,device_stamp,x,y,yaw");
}

TEST(HolonavSim, DriveStreamMovesTheRobot) {
  const CommandResult run = Sim("stream --scenario drive --seconds 8 --seed 4 --out " +
                                Tmp("d.jsonl") + " --truth " + Tmp("d.csv"));
  ASSERT_EQ(run.status, 0) << run.output;
  std::istringstream truth(*common::ReadFile(Tmp("d.csv")));
  std::string line, last;
  while (std::getline(truth, line)) last = line;
  double t, stamp, x;
  ASSERT_EQ(std::sscanf(last.c_str(), "%lf,%lf,%lf", &t, &stamp, &x), 3);
  EXPECT_GT(x, 1.5);
}

TEST(HolonavSim, MeshWritesShapeMsgs) {
  const CommandResult run = Sim("mesh --map " + std::string(HOLONAV_SHARED_DATA) +
                                "/maps/tb3_sandbox.yaml --seed 2 --out " + Tmp("m.json") +
                                " --floor " + Tmp("f.json") + " --truth " + Tmp("mt.json"));
  ASSERT_EQ(run.status, 0) << run.output;
  auto mesh = io::MeshFromJson(*io::ParseJson(*common::ReadFile(Tmp("m.json")), "mesh"));
  ASSERT_TRUE(mesh.ok()) << mesh.error();
  EXPECT_GT(mesh->triangles.size(), 100u);
  EXPECT_TRUE(io::PlaneFromJson(*io::ParseJson(*common::ReadFile(Tmp("f.json")), "f")).ok());
}

// Issue 16: a person's guess is right where they put the robot, and off in heading. The search
// turns about --device: a guess exact at the device (40, 45) but 18° off aligns; turned about
// the walls' centroid (the default, ~16 m away) or the world origin, the same guess is metres off
// there and is refused, not accepted wrong.
TEST(HolonavAlign, TheSearchTurnsAboutTheDevice) {
  const std::string map = std::string(HOLONAV_SHARED_DATA) + "/maps/willow-2010-02-18-0.10.yaml";
  ASSERT_EQ(Sim("mesh --map " + map + " --seed 3 --out " + Tmp("a-mesh.json") + " --floor " +
                Tmp("a-floor.json") + " --truth " + Tmp("a-truth.json"))
                .status,
            0);
  // map_T_world is the identity in the simulated mesh: the guess rotates it 18° about (40, 45).
  const double yaw = 18.0 * M_PI / 180.0, dx = 40.0, dy = 45.0;
  char guess[128];
  std::snprintf(guess, sizeof guess, "--guess=%.6f,%.6f,%.6f",
                dx - (std::cos(yaw) * dx - std::sin(yaw) * dy),
                dy - (std::sin(yaw) * dx + std::cos(yaw) * dy), yaw);
  const std::string common = "--map " + map + " --mesh " + Tmp("a-mesh.json") + " --floor " +
                             Tmp("a-floor.json") + " " + guess + " --json";
  auto result = [](const CommandResult& run) {
    EXPECT_EQ(run.status, 0) << run.output;
    return nlohmann::json::parse(run.output.substr(run.output.find('{')));
  };
  const auto at_device = result(AlignTool(common + " --device 40,45"));
  ASSERT_TRUE(at_device["accepted"].get<bool>()) << at_device.dump();
  EXPECT_LT(std::hypot(at_device["map_T_world"]["position"]["x"].get<double>(),
                       at_device["map_T_world"]["position"]["y"].get<double>()),
            0.05);
  EXPECT_EQ(at_device["pivot_in_world"], nlohmann::json({40.0, 45.0}));
  const auto at_centroid = result(AlignTool(common));
  EXPECT_FALSE(at_centroid["accepted"].get<bool>()) << at_centroid.dump();
  EXPECT_GT(std::hypot(at_centroid["pivot_in_world"][0].get<double>() - dx,
                       at_centroid["pivot_in_world"][1].get<double>() - dy),
            5.0);
  EXPECT_FALSE(result(AlignTool(common + " --device 0,0"))["accepted"].get<bool>());
  EXPECT_EQ(AlignTool(common + " --device 40").status, 2);
}

TEST(HolonavSim, BadArgumentsExitTwoWithAMessage) {
  CommandResult run = Sim("calib-log --method wiggle --out x --truth y");
  EXPECT_EQ(run.status, 2);
  EXPECT_NE(run.output.find("--method must be two-rotation or horizontal"), std::string::npos);
  run = Sim("calib-log --method horizontal --truth y");
  EXPECT_EQ(run.status, 2);
  EXPECT_NE(run.output.find("--out is required"), std::string::npos);
  run = Sim("stream --scenario shake --seconds abc --out x --truth y");
  EXPECT_EQ(run.status, 2);
  EXPECT_NE(run.output.find("not a finite number"), std::string::npos);
  run = Sim("stream --frobnicate");
  EXPECT_EQ(run.status, 2);
  EXPECT_NE(run.output.find("unknown option --frobnicate"), std::string::npos);
  run = Sim("teleport");
  EXPECT_EQ(run.status, 2);
  EXPECT_EQ(Sim("").status, 2);
}

TEST(HolonavSim, BadFilesExitOneNamingTheProblem) {
  std::ofstream(Tmp("bad-scenario.json")) << R"({"pepper": {"encoder_lag_s": -1}})";
  CommandResult run = Sim("calib-log --method two-rotation --scenario " + Tmp("bad-scenario.json") +
                          " --out " + Tmp("x.json") + " --truth " + Tmp("y.json"));
  EXPECT_EQ(run.status, 1);
  EXPECT_NE(run.output.find("encoder_lag_s must be"), std::string::npos) << run.output;
  std::ofstream(Tmp("broken.json")) << "{\"pepper\": ";
  run = Sim("calib-log --method two-rotation --scenario " + Tmp("broken.json") + " --out " +
            Tmp("x.json") + " --truth " + Tmp("y.json"));
  EXPECT_EQ(run.status, 1);
  EXPECT_NE(run.output.find("invalid JSON"), std::string::npos);
  run = Sim("mesh --map /nonexistent.yaml --out a --floor b --truth c");
  EXPECT_EQ(run.status, 1);
  EXPECT_NE(run.output.find("cannot open /nonexistent.yaml"), std::string::npos);
  run = Sim("calib-log --method two-rotation --out /nonexistent/dir/log.json --truth " +
            Tmp("t.json"));
  EXPECT_EQ(run.status, 1);
  EXPECT_NE(run.output.find("cannot write"), std::string::npos);
}

TEST(HolonavCalib, SolvesASimulatedLogAndWritesCalibrationJson) {
  ASSERT_EQ(Sim("calib-log --method two-rotation --seed 5 --out " + Tmp("c-log.json") +
                " --truth " + Tmp("c-truth.json"))
                .status,
            0);
  const CommandResult run =
      Calib("--method auto --input " + Tmp("c-log.json") + " --output " + Tmp("calibration.json"));
  ASSERT_EQ(run.status, 0) << run.output;
  EXPECT_NE(run.output.find("HoloNav calibration (two-rotation)"), std::string::npos);
  EXPECT_NE(run.output.find(" mm "), std::string::npos);
  auto j = io::ParseJson(*common::ReadFile(Tmp("calibration.json")), "calibration");
  ASSERT_TRUE(j.ok());
  EXPECT_EQ((*j)["format"], "holonav.calibration.v1");
  EXPECT_EQ((*j)["status"], "ok");
  EXPECT_EQ((*j)["stddev"]["translation_m"].size(), 3u);
  auto X = io::HeadTDeviceFromCalibrationJson(*j);
  ASSERT_TRUE(X.ok()) << X.error();
  auto truth = io::ParseJson(*common::ReadFile(Tmp("c-truth.json")), "truth");
  auto X_true = io::PoseFromJson((*truth)["head_T_device"], "truth");
  EXPECT_LT((X->translation() - X_true->translation()).norm(), 0.002);
}

TEST(HolonavCalib, DegenerateDataExitsTwoAndKeepsTheOldFile) {
  ASSERT_EQ(Sim("calib-log --method two-rotation --seed 6 --out " + Tmp("d-log.json") +
                " --truth " + Tmp("d-truth.json"))
                .status,
            0);
  // Keep only the yaw transitions: every rotation axis is vertical, and no floor samples.
  auto log =
      io::CalibrationLogFromJson(*io::ParseJson(*common::ReadFile(Tmp("d-log.json")), "log"));
  ASSERT_TRUE(log.ok());
  log->transitions.resize(2);
  for (auto& s : log->stations) s.floor.reset();
  ASSERT_TRUE(
      common::WriteFileAtomically(Tmp("yaw-only.json"), io::CalibrationLogToJson(*log).dump()).ok);
  ASSERT_TRUE(common::WriteFileAtomically(Tmp("keep.json"), "previous calibration\n").ok);
  const CommandResult run =
      Calib("--method auto --input " + Tmp("yaw-only.json") + " --output " + Tmp("keep.json"));
  EXPECT_EQ(run.status, 2) << run.output;
  EXPECT_NE(run.output.find("z translation unobservable: all rotation axes are parallel"),
            std::string::npos)
      << run.output;
  EXPECT_EQ(*common::ReadFile(Tmp("keep.json")), "previous calibration\n");
}

TEST(HolonavCalib, BadInputExitsOneNamingTheField) {
  std::ofstream(Tmp("bad-log.json")) << R"({"format": "holonav.calibration-log.v1", "stations": [
      {"stamp": 0, "odom_T_head": {"position": {"x": 0, "y": 0, "z": 1}}}]})";
  CommandResult run = Calib("--input " + Tmp("bad-log.json") + " --output " + Tmp("out.json"));
  EXPECT_EQ(run.status, 1);
  EXPECT_NE(run.output.find("stations[0].odom_T_head.orientation: missing"), std::string::npos)
      << run.output;
  std::ofstream(Tmp("nan-log.json"))
      << R"({"format": "holonav.calibration-log.v1", "stations": [{"stamp": NaN}]})";
  run = Calib("--input " + Tmp("nan-log.json") + " --output " + Tmp("out.json"));
  EXPECT_EQ(run.status, 1);
  EXPECT_NE(run.output.find("invalid JSON"), std::string::npos);
  std::ofstream(Tmp("old-format.json")) << R"({"format": "something.v0", "stations": []})";
  run = Calib("--input " + Tmp("old-format.json") + " --output " + Tmp("out.json"));
  EXPECT_EQ(run.status, 1);
  EXPECT_NE(run.output.find("unknown format"), std::string::npos);
  std::ofstream(Tmp("few.json")) << R"({"format": "holonav.calibration-log.v1", "stations": []})";
  run = Calib("--input " + Tmp("few.json") + " --output " + Tmp("out.json"));
  EXPECT_EQ(run.status, 1);
  EXPECT_NE(run.output.find("stations: 0 station(s)"), std::string::npos) << run.output;
  run = Calib("--method sideways --input " + Tmp("few.json") + " --output " + Tmp("out.json"));
  EXPECT_EQ(run.status, 1);
  EXPECT_NE(run.output.find("--method must be"), std::string::npos);
  run = Calib("--input " + Tmp("few.json"));
  EXPECT_EQ(run.status, 1);
  EXPECT_NE(run.output.find("--output is required"), std::string::npos);
  run = Calib("--hand /nonexistent.csv --eye /nonexistent2.csv --output " + Tmp("out.json"));
  EXPECT_EQ(run.status, 1);
  EXPECT_NE(run.output.find("cannot open /nonexistent.csv"), std::string::npos);
}

TEST(HolonavCalib, SolvesTheRealRobotArmDataset) {
  const std::string dir =
      std::string(HOLONAV_BINARY_DIR) +
      "/data/handeye/robot_arm_w_color_camera_real/robot_arm/robot_arm_complete_bag_color_and_ir_";
  const CommandResult run = Calib("--hand " + dir + "base_link_sr300_hinge.csv --eye " + dir +
                                  "target_ir.csv --output " + Tmp("arm.json"));
  ASSERT_EQ(run.status, 0) << run.output;
  EXPECT_NE(run.output.find("time offset"), std::string::npos);
  auto j = io::ParseJson(*common::ReadFile(Tmp("arm.json")), "arm");
  ASSERT_TRUE(j.ok());
  EXPECT_GT((*j)["input"]["pairs_used"].get<int>(), 100);
  // A camera on a hinge a few cm from the flange; the residual is real-data noise (~10 mrad).
  EXPECT_LT((*j)["residual_rms"]["rotation_rad"].get<double>(), 0.02);
  // The solver's noise comes from the data: several mrad, not its 1 mrad prior.
  EXPECT_GT((*j)["noise_sigma"]["rotation_rad"].get<double>(), 0.003);
  EXPECT_NE(run.output.find("noise"), std::string::npos);
  // ~190 transitions determine it well (Cramér-Rao: 1/sqrt(2 x redundancy), some 4 %).
  const double bound = (*j)["noise_sigma_bound"]["rotation_rad"].get<double>();
  EXPECT_GT(bound, 0.01);
  EXPECT_LT(bound, 0.1);
  EXPECT_NE(run.output.find("noise bound  rotation_rad +-"), std::string::npos) << run.output;
}

TEST(HolonavLocalize, ReplaysAStreamAndCountsBadLines) {
  ASSERT_EQ(Sim("calib-log --method two-rotation --seed 8 --out " + Tmp("l-log.json") +
                " --truth " + Tmp("l-truth.json"))
                .status,
            0);
  ASSERT_EQ(Calib("--input " + Tmp("l-log.json") + " --output " + Tmp("l-cal.json")).status, 0);
  ASSERT_EQ(Sim("stream --scenario shake --seconds 8 --seed 8 --out " + Tmp("l.jsonl") +
                " --truth " + Tmp("l.csv"))
                .status,
            0);
  // Bad lines in the middle: not fatal, counted.
  std::string stream = *common::ReadFile(Tmp("l.jsonl"));
  stream.insert(stream.find('\n', stream.size() / 2) + 1, "{not json\n{\"type\": \"radar\"}\n");
  ASSERT_TRUE(common::WriteFileAtomically(Tmp("l-bad.jsonl"), stream).ok);
  const CommandResult run = Localize("--calibration " + Tmp("l-cal.json") + " --input " +
                                     Tmp("l-bad.jsonl") + " --output " + Tmp("poses.csv"));
  ASSERT_EQ(run.status, 0) << run.output;
  EXPECT_NE(run.output.find("2 bad (first: line"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("encoder lag"), std::string::npos);
  // Every pose labelled ok is within 2 cm of the truth (the foot is at the origin); the shake
  // is Pepper's fastest, so poses wait ("initializing") until the lag is measured well enough.
  std::istringstream poses(*common::ReadFile(Tmp("poses.csv")));
  std::string line;
  std::getline(poses, line);
  EXPECT_EQ(line, "stamp,x,y,yaw,state");
  int rows = 0, checked = 0;
  while (std::getline(poses, line)) {
    double t, x, y, yaw;
    char state[32];
    ASSERT_EQ(std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf,%31s", &t, &x, &y, &yaw, state), 5)
        << line;
    ++rows;
    if (std::string(state) == "ok") {
      EXPECT_LT(std::hypot(x, y), 0.02) << line;
      ++checked;
    }
  }
  EXPECT_GT(rows, 400);
  EXPECT_GT(checked, 60);
  // Told the lag to 0.5 ms (59.6 ms against the clock mapping, what the run above measured):
  // ok from the start but for the clock offset's first half second.
  const CommandResult told =
      Localize("--calibration " + Tmp("l-cal.json") + " --input " + Tmp("l.jsonl") + " --output " +
               Tmp("poses-told.csv") + " --lag-prior 0.0596,0.0005");
  ASSERT_EQ(told.status, 0) << told.output;
  std::istringstream told_poses(*common::ReadFile(Tmp("poses-told.csv")));
  int told_ok = 0;
  while (std::getline(told_poses, line)) told_ok += line.find(",ok") != std::string::npos ? 1 : 0;
  EXPECT_GT(told_ok, 400);
  EXPECT_GT(told_ok, checked + 100);
  const CommandResult bad =
      Localize("--calibration " + Tmp("l-cal.json") + " --input " + Tmp("l.jsonl") + " --output " +
               Tmp("poses-bad.csv") + " --lag-prior 0.5,0.01");
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.output.find("--lag-prior"), std::string::npos) << bad.output;
}

TEST(HolonavLocalize, BadArgumentsAndFiles) {
  CommandResult run = Localize("--input x --output y");
  EXPECT_EQ(run.status, 2);
  EXPECT_NE(run.output.find("--calibration is required"), std::string::npos);
  run = Localize("--calibration c --input x --output y --map-T-world 1,2");
  EXPECT_EQ(run.status, 2);
  EXPECT_NE(run.output.find("expected 4 comma-separated numbers"), std::string::npos);
  run = Localize("--calibration c --input x --output y --pivot knee");
  EXPECT_EQ(run.status, 2);
  std::ofstream(Tmp("not-ok.json"))
      << R"({"format": "holonav.calibration.v1", "status": "failed"})";
  run = Localize("--calibration " + Tmp("not-ok.json") + " --input x --output y");
  EXPECT_EQ(run.status, 1);
  EXPECT_NE(run.output.find("status: \"failed\", not \"ok\""), std::string::npos) << run.output;
}

TEST(Holonav, SimRunsTheBridgeWithTheSimulatedCompanionApp) {
  const CommandResult run =
      Tool("holonav", "--sim --fast --seconds 10 --port 0 --http-port 0 --state-dir " + Tmp(""));
  ASSERT_EQ(run.status, 0) << run.output;
  EXPECT_NE(run.output.find("the bridge listens on port"), std::string::npos);
  // A line a simulated second (1 s of wall time at --fast): the device streams over the
  // websocket and is localized, and the service says what is missing (a calibration). Not a
  // given line: on a loaded machine the app's connection may take more than one of them.
  EXPECT_NE(run.output.find("t=  10.0 s  needs_calibration"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("localization ok"), std::string::npos) << run.output;
  const CommandResult bad_config = Tool("holonav", "--sim --config /nonexistent/holonav.json");
  EXPECT_EQ(bad_config.status, 2);
  EXPECT_NE(bad_config.output.find("/nonexistent/holonav.json"), std::string::npos);
  EXPECT_EQ(Tool("holonav", "").status, 2);
  EXPECT_NE(Tool("holonav", "--sim --frames smoke").output.find("--frames must be"),
            std::string::npos);
}

TEST(HolonavPlan, PrintsJsonOnMapServerAndMovingAiMaps) {
  const std::string data = HOLONAV_SHARED_DATA;
  CommandResult run = PlanTool(
      "--map " + data + "/maps/willow-2010-02-18-0.10.yaml --start 33,29 --goal 25,18 --json");
  ASSERT_EQ(run.status, 0) << run.output;
  auto j = io::ParseJson(run.output, "plan");
  ASSERT_TRUE(j.ok()) << run.output;
  EXPECT_TRUE((*j)["found"].get<bool>());
  EXPECT_GT((*j)["length"].get<double>(), 13.0);  // at least the straight line
  EXPECT_EQ((*j)["path"][0], nlohmann::json({33.0, 29.0}));
  // The shortest path (jump point search) is shorter than the one that keeps clear of walls.
  run = PlanTool("--map " + data +
                 "/maps/willow-2010-02-18-0.10.yaml --start 33,29 --goal 25,18 --cost-weight 0 "
                 "--json");
  ASSERT_EQ(run.status, 0) << run.output;
  auto shortest = io::ParseJson(run.output, "plan");
  ASSERT_TRUE(shortest.ok()) << run.output;
  EXPECT_TRUE((*shortest)["found"].get<bool>());
  EXPECT_LT((*shortest)["length"].get<double>(), (*j)["length"].get<double>());
  EXPECT_GT((*shortest)["length"].get<double>(), 13.0);
  // MovingAI: cells, y from the top; the scenario's optimum is 2.82843 (the smoothed path is
  // never longer).
  run = PlanTool("--map " + data + "/movingai/den520d.map --start 100,163 --goal 98,165 --json");
  ASSERT_EQ(run.status, 0) << run.output;
  j = io::ParseJson(run.output, "plan");
  EXPECT_NEAR((*j)["length"].get<double>(), 2.828427, 1e-5);
  EXPECT_EQ((*j)["path"].back(), nlohmann::json({98.0, 165.0}));
  run = PlanTool("--map " + data +
                 "/maps/willow-2010-02-18-0.10.yaml --start 0,0 --goal 25,18 --json");
  ASSERT_EQ(run.status, 0);
  j = io::ParseJson(run.output, "plan");
  EXPECT_FALSE((*j)["found"].get<bool>());
  EXPECT_NE((*j)["reason"].get<std::string>().find("start"), std::string::npos);
  run = PlanTool(
      "--map " + data +
      "/maps/tb3_sandbox.yaml --start -1.5,-0.5 --goal 1.5,0.5 --planner ompl-rrtconnect --json");
  ASSERT_EQ(run.status, 0) << run.output;
  EXPECT_TRUE((*io::ParseJson(run.output, "plan"))["found"].get<bool>()) << run.output;
}

TEST(HolonavPlan, BadArgumentsAndFiles) {
  CommandResult run = PlanTool("--map x.yaml --start 1 --goal 2,3");
  EXPECT_EQ(run.status, 2);
  EXPECT_NE(run.output.find("--start: expected 2 comma-separated numbers"), std::string::npos);
  run = PlanTool("--map x.yaml --start 1,2 --goal 2,3 --planner ompl-astar");
  EXPECT_EQ(run.status, 2);
  EXPECT_NE(run.output.find("unknown --planner"), std::string::npos);
  run = PlanTool("--map x.yaml --start 1,2 --goal 2,3 --cost-weight -1");
  EXPECT_EQ(run.status, 2);
  EXPECT_NE(run.output.find("--cost-weight must be a number from 0 to 100"), std::string::npos);
  run = PlanTool("--map /nonexistent.yaml --start 1,2 --goal 2,3");
  EXPECT_EQ(run.status, 1);
  EXPECT_NE(run.output.find("cannot open /nonexistent.yaml"), std::string::npos);
}

}  // namespace
}  // namespace holonav
