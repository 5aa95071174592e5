// The holonav-sim command line: outputs parse, bad input is a clear error and a non-zero exit.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <sstream>

#include "common/atomic_file.h"
#include "io/calibration_log_json.h"
#include "io/json_fields.h"
#include "io/mesh_json.h"
#include "io/stream_json.h"

namespace holonav {
namespace {

struct CommandResult {
  int status;
  std::string output;  // stdout and stderr
};

CommandResult Sim(const std::string& args) {
  const std::string command =
      std::string(HOLONAV_BINARY_DIR) + "/module/holonav-sim " + args + " 2>&1";
  FILE* pipe = ::popen(command.c_str(), "r");
  std::string output;
  char buffer[4096];
  while (std::size_t n = std::fread(buffer, 1, sizeof buffer, pipe)) output.append(buffer, n);
  const int status = ::pclose(pipe);
  return {WEXITSTATUS(status), output};
}

std::string Tmp(const std::string& name) { return ::testing::TempDir() + "/" + name; }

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

}  // namespace
}  // namespace holonav
