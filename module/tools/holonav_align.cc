// holonav-align: aligns the HoloLens spatial mesh to a floor map (map_T_world).
//   holonav-align --map M.yaml --mesh mesh.json --floor plane.json --guess x,y,yaw
//                 [--device x,y] [--json]
// mesh.json: shape_msgs/Mesh, plane.json: shape_msgs/Plane, world frame, z up (docs/formats.md).
// --guess is map_T_world in SE(2) (metres, radians). The search turns about --device, the
// device's position in the world frame when it scanned (where a person's guess is right: they
// place the robot on the map), default the centroid of the mesh's walls; about the world origin,
// a guess 18° off at a device 20 m from it would be 6 m off there. Prints the result, score and
// time; with
// --json {"accepted", "reason", "map_T_world": Pose, "score": {...}, "time_ms"}.
// Exit status: 0 aligned or refused (see "accepted"), 1 a file could not be read, 2 bad usage.

#include <cmath>
#include <cstdio>
#include <iostream>

#include "alignment/alignment.h"
#include "common/atomic_file.h"
#include "io/json_fields.h"
#include "io/mesh_json.h"
#include "io/pose_json.h"
#include "map/map_io.h"
#include "tools/args.h"
#include "tools/tool_main.h"

namespace holonav {
namespace {

constexpr const char* kTool = "holonav-align";
constexpr const char* kUsage =
    "usage: holonav-align --map M.yaml --mesh mesh.json --floor plane.json --guess x,y,yaw "
    "[--device x,y] [--json]\n";

template <class T, class F>
Result<T> ReadJsonFile(const std::string& path, F parse) {
  auto j = io::ReadJsonFile(path);
  if (!j) return Error{j.error()};
  auto value = parse(*j);
  if (!value) return Error{path + ": " + value.error()};
  return *value;
}

int Main(int argc, char** argv) {
  auto args = tools::Args::Parse(argc, argv, 1, {"map", "mesh", "floor", "guess", "device"},
                                 {"json", "help"});
  if (!args) return tools::Usage(kTool, args.error(), kUsage);
  if (args->Has("help")) {
    std::cout << kUsage;
    return 0;
  }
  auto map_path = args->Required("map");
  auto mesh_path = args->Required("mesh");
  auto floor_path = args->Required("floor");
  for (const auto* r : {&map_path, &mesh_path, &floor_path}) {
    if (!*r) return tools::Usage(kTool, r->error(), kUsage);
  }
  auto guess = args->Numbers("guess", 3);
  if (!guess) return tools::Usage(kTool, guess.error(), kUsage);
  auto map = nav::LoadMapServerMap(*map_path);
  if (!map) return tools::Fail(kTool, map.error());
  auto mesh = ReadJsonFile<geometry::TriangleMesh>(*mesh_path, io::MeshFromJson);
  if (!mesh) return tools::Fail(kTool, mesh.error());
  auto floor = ReadJsonFile<Eigen::Vector4d>(*floor_path, io::PlaneFromJson);
  if (!floor) return tools::Fail(kTool, floor.error());
  nav::AlignmentOptions options;
  if (args->Has("device")) {
    auto device = args->Numbers("device", 2);
    if (!device) return tools::Usage(kTool, device.error(), kUsage);
    options.pivot_in_world = Eigen::Vector2d((*device)[0], (*device)[1]);
  }
  const nav::ChamferField field(*map);
  if (!options.pivot_in_world) {  // the centroid of the walls the mesh has
    const auto walls = nav::RenderWallPoints(*mesh, *floor, map->resolution, options);
    if (!walls.empty()) {
      Eigen::Vector2d sum = Eigen::Vector2d::Zero();
      for (const auto& p : walls) sum += p;
      options.pivot_in_world = sum / static_cast<double>(walls.size());
    }
  }
  const nav::AlignmentResult r = nav::Align(
      *mesh, *floor, field, Eigen::Vector3d((*guess)[0], (*guess)[1], (*guess)[2]), options);
  if (args->Has("json")) {
    nlohmann::json stddev = nlohmann::json::array();
    for (int i = 0; i < 3; ++i)
      stddev.push_back(std::isfinite(r.stddev[i]) ? nlohmann::json(r.stddev[i])
                                                  : nlohmann::json(nullptr));
    std::cout << nlohmann::json{{"accepted", r.accepted},
                                {"reason", r.reason},
                                {"map_T_world", io::PoseToJson(r.map_T_world)},
                                {"score",
                                 {{"inlier_ratio", r.inlier_ratio},
                                  {"residual_rms_m", r.residual_rms_m},
                                  {"stddev_x_y_yaw", stddev},
                                  {"points", r.points}}},
                                {"time_ms", r.time_ms},
                                {"pivot_in_world", options.pivot_in_world
                                                       ? nlohmann::json{options.pivot_in_world->x(),
                                                                        options.pivot_in_world->y()}
                                                       : nlohmann::json()}}
                     .dump()
              << "\n";
  } else {
    std::printf(
        "%s: map_T_world x %.3f m, y %.3f m, yaw %.2f deg (std %.1f mm, %.1f mm, %.3f deg)\n",
        r.accepted ? "aligned" : "refused", r.x, r.y, r.yaw * 180 / M_PI, 1000 * r.stddev[0],
        1000 * r.stddev[1], r.stddev[2] * 180 / M_PI);
    std::printf("  %.0f %% of %zu wall points match (%.1f cm RMS), %.0f ms%s%s\n",
                100 * r.inlier_ratio, r.points, 100 * r.residual_rms_m, r.time_ms,
                r.accepted ? "" : "\n  reason: ", r.reason.c_str());
  }
  return 0;
}

}  // namespace
}  // namespace holonav

int main(int argc, char** argv) {
  return holonav::tools::RunTool(holonav::kTool, [&] { return holonav::Main(argc, argv); });
}
