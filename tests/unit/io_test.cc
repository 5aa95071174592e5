// File formats (docs/formats.md): validation with named fields and exact round trips.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

#include "common/atomic_file.h"
#include "geometry/rigid_transform.h"
#include "io/calibration_json.h"
#include "io/calibration_log_json.h"
#include "io/json_fields.h"
#include "io/mesh_json.h"
#include "io/pose_json.h"
#include "io/stream_json.h"
#include "test_dir.h"

namespace holonav::io {
namespace {

using Eigen::Isometry3d;
using Eigen::Vector3d;

json GoodPose() {
  return json::parse(R"({"position":{"x":1,"y":2.5,"z":-3},
                         "orientation":{"x":0,"y":0,"z":0.6,"w":0.8}})");
}

TEST(PoseJson, ParsesIntegersAndAnyKeyOrder) {
  auto pose = PoseFromJson(json::parse(R"({"orientation":{"w":1,"z":0,"y":0,"x":0},
      "extra": true, "position":{"z":3,"x":1,"y":2}})"),
                           "p");
  ASSERT_TRUE(pose.ok()) << pose.error();
  EXPECT_EQ(pose->translation(), Vector3d(1, 2, 3));
}

TEST(PoseJson, RoundTripsExactly) {
  auto pose = PoseFromJson(GoodPose(), "p");
  ASSERT_TRUE(pose.ok());
  auto again = PoseFromJson(json::parse(PoseToJson(*pose).dump()), "p");
  ASSERT_TRUE(again.ok());
  EXPECT_LT((pose->matrix() - again->matrix()).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_NEAR(*geometry::YawOnFloor(*pose), 2.0 * std::atan2(0.6, 0.8), 1e-12);
}

TEST(PoseJson, RejectsMissingFieldsNamingThem) {
  json j = GoodPose();
  j["orientation"].erase("w");
  auto pose = PoseFromJson(j, "stations[3].world_T_device");
  ASSERT_FALSE(pose.ok());
  EXPECT_EQ(pose.error(), "stations[3].world_T_device.orientation.w: missing");
  j = GoodPose();
  j.erase("position");
  EXPECT_EQ(PoseFromJson(j, "p").error(), "p.position: missing");
  j = GoodPose();
  j["position"]["y"] = "2";
  EXPECT_EQ(PoseFromJson(j, "p").error(), "p.position.y: not a number");
}

TEST(PoseJson, RejectsNonFiniteNumbers) {
  json j = GoodPose();
  j["position"]["x"] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(PoseFromJson(j, "p").error().find("p.position.x: not a finite number"),
            std::string::npos);
  j = GoodPose();
  j["orientation"]["z"] = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(PoseFromJson(j, "p").ok());
}

TEST(PoseJson, QuaternionNormToleranceIs1e3) {
  json j = GoodPose();
  j["orientation"]["w"] = 0.8 + 0.0009 / 0.8;  // norm off by ~0.0009: normalised
  auto pose = PoseFromJson(j, "p");
  ASSERT_TRUE(pose.ok()) << pose.error();
  EXPECT_NEAR(Eigen::Quaterniond(pose->rotation()).norm(), 1.0, 1e-12);
  EXPECT_NEAR(pose->rotation().determinant(), 1.0, 1e-12);
  j["orientation"]["w"] = 0.8 + 0.0015 / 0.8;  // off by ~0.0015: error
  EXPECT_NE(PoseFromJson(j, "p").error().find("quaternion norm"), std::string::npos);
  j["orientation"] = {{"x", 0}, {"y", 0}, {"z", 0}, {"w", 0}};
  EXPECT_FALSE(PoseFromJson(j, "p").ok());
}

calibration::CalibrationLog SampleLog() {
  calibration::CalibrationLog log;
  for (int i = 0; i < 3; ++i) {
    calibration::Station s;
    s.stamp = 1.5 * i;
    s.odom_T_head = geometry::RotationZ(0.3 * i) * geometry::Translation(0.1, 0.2, 1.0);
    s.world_T_device = geometry::RotationY(0.1 * i) * geometry::Translation(-1, 0.5, 0.2);
    s.head_T_foot = geometry::Translation(0.0, 0.0, -0.99);
    if (i != 1) s.floor = calibration::FloorSample{1.25 + i, Vector3d(0.1, 0.0, 1.0).normalized()};
    log.stations.push_back(s);
  }
  log.transitions = {{0, 1, calibration::TransitionKind::kRotation},
                     {1, 2, calibration::TransitionKind::kTranslation}};
  return log;
}

TEST(CalibrationLogJson, RoundTrips) {
  const calibration::CalibrationLog log = SampleLog();
  auto back = CalibrationLogFromJson(json::parse(CalibrationLogToJson(log).dump()));
  ASSERT_TRUE(back.ok()) << back.error();
  ASSERT_EQ(back->stations.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    const auto& a = log.stations[i];
    const auto& b = back->stations[i];
    EXPECT_EQ(a.stamp, b.stamp);
    EXPECT_LT((a.world_T_device.matrix() - b.world_T_device.matrix()).norm(), 1e-14);
    EXPECT_LT((a.odom_T_head.matrix() - b.odom_T_head.matrix()).norm(), 1e-14);
    ASSERT_EQ(a.floor.has_value(), b.floor.has_value());
    if (a.floor) {
      EXPECT_EQ(a.floor->height_m, b.floor->height_m);
    }
  }
  ASSERT_EQ(back->transitions.size(), 2u);
  EXPECT_EQ(back->transitions[1].kind, calibration::TransitionKind::kTranslation);
}

TEST(CalibrationLogJson, DefaultTransitionsAreConsecutive) {
  json j = CalibrationLogToJson(SampleLog());
  j.erase("transitions");
  auto log = CalibrationLogFromJson(j);
  ASSERT_TRUE(log.ok());
  ASSERT_EQ(log->transitions.size(), 2u);
  EXPECT_EQ(log->transitions[1].from, 1u);
  EXPECT_EQ(log->transitions[1].to, 2u);
  EXPECT_EQ(log->transitions[1].kind, calibration::TransitionKind::kAny);
}

TEST(CalibrationLogJson, BadInputNamesTheField) {
  json j = CalibrationLogToJson(SampleLog());
  j["format"] = "holonav.calibration-log.v0";
  EXPECT_NE(CalibrationLogFromJson(j).error().find("unknown format"), std::string::npos);
  j = CalibrationLogToJson(SampleLog());
  j["stations"][2]["head_T_foot"]["position"].erase("z");
  EXPECT_EQ(CalibrationLogFromJson(j).error(), "stations[2].head_T_foot.position.z: missing");
  j = CalibrationLogToJson(SampleLog());
  j["transitions"][0]["to"] = 7;
  EXPECT_NE(CalibrationLogFromJson(j).error().find("transitions[0]: station index out of range"),
            std::string::npos);
  j = CalibrationLogToJson(SampleLog());
  j["transitions"][1]["kind"] = "wiggle";
  EXPECT_NE(CalibrationLogFromJson(j).error().find("transitions[1].kind: unknown kind"),
            std::string::npos);
  j = CalibrationLogToJson(SampleLog());
  j["stations"][0]["floor"]["height"] = -1.0;
  EXPECT_EQ(CalibrationLogFromJson(j).error(), "stations[0].floor.height: negative");
  EXPECT_FALSE(CalibrationLogFromJson(json::array()).ok());
}

TEST(StreamJson, RoundTripsBothRecordTypes) {
  localization::DeviceSample d;
  d.stamp = 1000.016;
  d.received = 0.046;
  d.world_T_device = geometry::RotationX(0.2) * geometry::Translation(1, 2, 3);
  d.tracking_ok = false;
  auto parsed = ParseStreamLine(StreamLine(d));
  ASSERT_TRUE(parsed.ok()) << parsed.error();
  const auto& d2 = std::get<localization::DeviceSample>(*parsed);
  EXPECT_EQ(d2.stamp, d.stamp);
  EXPECT_EQ(d2.received, d.received);
  EXPECT_FALSE(d2.tracking_ok);
  EXPECT_LT((d2.world_T_device.matrix() - d.world_T_device.matrix()).norm(), 1e-14);

  localization::RobotSample r;
  r.stamp = 0.01;
  r.head_T_foot = geometry::Translation(0.038, 0, -0.99);
  r.odom_T_foot = geometry::FromPlanar(1, 2, 0.5);
  parsed = ParseStreamLine(StreamLine(r));
  ASSERT_TRUE(parsed.ok());
  EXPECT_EQ(std::get<localization::RobotSample>(*parsed).stamp, 0.01);
}

TEST(StreamJson, BadLinesAreErrorsNotCrashes) {
  EXPECT_NE(ParseStreamLine("{not json").error().find("invalid JSON"), std::string::npos);
  EXPECT_EQ(ParseStreamLine(R"({"type":"lidar"})").error(),
            "type: unknown record type \"lidar\" (device or robot)");
  EXPECT_EQ(ParseStreamLine(R"({"type":"device","stamp":1,"received":2})").error(),
            "device.world_T_device: missing");
  EXPECT_FALSE(ParseStreamLine("").ok());
  EXPECT_FALSE(ParseStreamLine("[]").ok());
}

TEST(MeshJson, RoundTripsAndChecksIndices) {
  geometry::TriangleMesh mesh;
  mesh.vertices = {Vector3d(0, 0, 0), Vector3d(1, 0, 0), Vector3d(0, 1, 2.5)};
  mesh.triangles = {{0, 1, 2}};
  auto back = MeshFromJson(json::parse(MeshToJson(mesh).dump()));
  ASSERT_TRUE(back.ok()) << back.error();
  EXPECT_EQ(back->vertices[2], mesh.vertices[2]);
  EXPECT_EQ(back->triangles[0], mesh.triangles[0]);
  json j = MeshToJson(mesh);
  j["triangles"][0]["vertex_indices"][2] = 3;
  EXPECT_NE(MeshFromJson(j).error().find("triangles[0].vertex_indices[2]"), std::string::npos);
  auto plane = PlaneFromJson(json::parse(R"({"coef":[0,0,2,2.4]})"));
  ASSERT_TRUE(plane.ok());
  EXPECT_EQ(*plane, Eigen::Vector4d(0, 0, 1, 1.2));
  EXPECT_FALSE(PlaneFromJson(json::parse(R"({"coef":[0,0,0,1]})")).ok());
}

TEST(AtomicFile, ReplacesWholeAndKeepsModeAndOldFileOnFailure) {
  const std::string dir = holonav::testing::FreshTestDir();
  const std::string path = dir + "/atomic_test.json";
  ASSERT_TRUE(common::WriteFileAtomically(path, "old", 0600).ok);
  ASSERT_TRUE(common::WriteFileAtomically(path, "new contents", 0600).ok);
  EXPECT_EQ(*common::ReadFile(path), "new contents");
  struct stat st;
  ASSERT_EQ(::stat(path.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  // A write into a folder that does not exist fails and names the file.
  const Status failed = common::WriteFileAtomically(dir + "/no/such/dir/x.json", "x");
  EXPECT_FALSE(failed.ok);
  EXPECT_NE(failed.message.find("no/such/dir"), std::string::npos);
  EXPECT_FALSE(common::ReadFile(dir + "/missing.json").ok());
}

}  // namespace
}  // namespace holonav::io

namespace holonav::io {
namespace {

/// The ```json blocks of docs/formats.md, in order.
std::vector<std::string> JsonBlocks() {
  const std::string doc = *common::ReadFile(std::string(HOLONAV_SOURCE_DIR) + "/docs/formats.md");
  std::vector<std::string> blocks;
  std::size_t pos = 0;
  while ((pos = doc.find("```json\n", pos)) != std::string::npos) {
    const std::size_t end = doc.find("```", pos + 8);
    blocks.push_back(doc.substr(pos + 8, end - pos - 8));
    pos = end + 3;
  }
  return blocks;
}

TEST(FormatsDoc, EveryExampleParsesWithTheRealReaders) {
  const std::vector<std::string> blocks = JsonBlocks();
  ASSERT_GE(blocks.size(), 6u);
  int logs = 0, poses = 0, stream_lines = 0, meshes = 0, calibrations = 0, rosbridge = 0;
  for (const std::string& block : blocks) {
    if (block.find("\"type\": \"robot\"") != std::string::npos ||
        block.find("\"type\": \"device\"") != std::string::npos) {
      std::istringstream lines(block);
      std::string line;
      while (std::getline(lines, line)) {
        auto record = ParseStreamLine(line);
        EXPECT_TRUE(record.ok()) << record.error();
        ++stream_lines;
      }
      continue;
    }
    auto j = ParseJson(block, "docs/formats.md");
    ASSERT_TRUE(j.ok()) << j.error();
    if (j->value("format", "") == "holonav.calibration.v1") {
      EXPECT_TRUE(HeadTDeviceFromCalibrationJson(*j).ok());
      ++calibrations;
    } else if (j->value("format", "") == kCalibrationLogFormat) {
      auto log = CalibrationLogFromJson(*j);
      EXPECT_TRUE(log.ok()) << log.error();
      ++logs;
    } else if (j->contains("position")) {
      EXPECT_TRUE(PoseFromJson(*j, "pose").ok());
      ++poses;
    } else if (j->contains("op")) {
      ++rosbridge;  // the rosbridge examples: the session tests cover their handling
    } else if (j->contains("accepted")) {
      EXPECT_TRUE(PoseFromJson((*j)["map_T_world"], "map_T_world").ok());
    } else if (j->contains("vertices")) {
      EXPECT_TRUE(MeshFromJson(*j).ok());
      ++meshes;
    }
  }
  EXPECT_EQ(logs, 1);
  EXPECT_EQ(poses, 1);
  EXPECT_EQ(stream_lines, 2);
  EXPECT_EQ(meshes, 1);
  EXPECT_EQ(calibrations, 1);
  EXPECT_EQ(rosbridge, 3);
}

}  // namespace
}  // namespace holonav::io
