// holonav-map: floor maps from the HoloLens.
//   holonav-map capture --mesh mesh.json --floor plane.json --resolution 0.05 --out site.yaml
// Builds a map_server map (YAML + PGM, written atomically) from the spatial mesh: walls between
// floor + 0.1 m and + 2.0 m occupied, the floor free, the rest unknown (map frame = the HoloLens
// world frame). Exit status: 0 written, 1 a file could not be read or written, 2 bad usage.

#include <cstdio>
#include <iostream>

#include "alignment/map_capture.h"
#include "common/atomic_file.h"
#include "io/json_fields.h"
#include "io/mesh_json.h"
#include "map/map_io.h"
#include "tools/args.h"
#include "tools/tool_main.h"

namespace holonav {
namespace {

constexpr const char* kTool = "holonav-map";
constexpr const char* kUsage =
    "usage: holonav-map capture --mesh mesh.json --floor plane.json [--resolution 0.05] --out "
    "site.yaml\n";

int Main(int argc, char** argv) {
  if (argc < 2 || std::string(argv[1]) != "capture")
    return tools::Usage(kTool, argc < 2 ? "a command is needed" : "unknown command", kUsage);
  auto args = tools::Args::Parse(argc, argv, 2, {"mesh", "floor", "resolution", "out"}, {});
  if (!args) return tools::Usage(kTool, args.error(), kUsage);
  auto mesh_path = args->Required("mesh");
  auto floor_path = args->Required("floor");
  auto out = args->Required("out");
  for (const auto* r : {&mesh_path, &floor_path, &out}) {
    if (!*r) return tools::Usage(kTool, r->error(), kUsage);
  }
  nav::MapCaptureOptions options;
  auto resolution = args->Number("resolution", options.resolution_m);
  if (!resolution) return tools::Usage(kTool, resolution.error(), kUsage);
  options.resolution_m = *resolution;
  if (Status s = options.Validate(); !s.ok) return tools::Usage(kTool, s.message, kUsage);
  auto mesh_text = common::ReadFile(*mesh_path);
  if (!mesh_text) return tools::Fail(kTool, mesh_text.error());
  auto mesh_json = io::ParseJson(*mesh_text, *mesh_path);
  if (!mesh_json) return tools::Fail(kTool, mesh_json.error());
  auto mesh = io::MeshFromJson(*mesh_json);
  if (!mesh) return tools::Fail(kTool, *mesh_path + ": " + mesh.error());
  auto floor_text = common::ReadFile(*floor_path);
  if (!floor_text) return tools::Fail(kTool, floor_text.error());
  auto floor_json = io::ParseJson(*floor_text, *floor_path);
  if (!floor_json) return tools::Fail(kTool, floor_json.error());
  auto floor = io::PlaneFromJson(*floor_json);
  if (!floor) return tools::Fail(kTool, *floor_path + ": " + floor.error());
  auto grid = nav::CaptureMap(*mesh, *floor, options);
  if (!grid) return tools::Fail(kTool, grid.error());
  if (Status s = nav::WriteMapServerMap(*grid, *out); !s.ok) return tools::Fail(kTool, s.message);
  std::size_t occupied = 0, free = 0;
  for (auto v : grid->data) {
    occupied += v == nav::kOccupied;
    free += v == nav::kFree;
  }
  std::printf("wrote %s: %d x %d cells at %.3f m, %zu occupied, %zu free\n", out->c_str(),
              grid->width, grid->height, grid->resolution, occupied, free);
  return 0;
}

}  // namespace
}  // namespace holonav

int main(int argc, char** argv) {
  return holonav::tools::RunTool(holonav::kTool, [&] { return holonav::Main(argc, argv); });
}
