// map_server semantics on small hand-made maps, and the real maps of shared/data.
#include "map/map_io.h"

#include <gtest/gtest.h>

#include <fstream>

#include "test_dir.h"

namespace holonav::nav {
namespace {

// The running test's own directory.
std::string Dir() { return holonav::testing::TestDir(); }

/// Writes a 3x2 P5 image (rows top to bottom) and a YAML with `extra` keys.
std::string WriteMap(const std::string& name, const std::vector<unsigned char>& pixels, int w,
                     int h, const std::string& extra) {
  std::ofstream pgm(Dir() + "/" + name + ".pgm", std::ios::binary);
  pgm << "P5\n# a comment\n" << w << " " << h << "\n255\n";
  pgm.write(reinterpret_cast<const char*>(pixels.data()),
            static_cast<std::streamsize>(pixels.size()));
  pgm.close();
  const std::string yaml = Dir() + "/" + name + ".yaml";
  std::ofstream y(yaml);
  y << "image: " << name << ".pgm\nresolution: 0.5\n" << extra;
  return yaml;
}

TEST(MapServer, TrinaryThresholdsAndRowOrder) {
  // Top row: black (occupied), grey 205 (unknown), white (free); bottom row: 50, 180, 254.
  const std::string yaml = WriteMap("trinary", {0, 205, 255, 50, 180, 254}, 3, 2,
                                    "origin: [1.0, -2.0, 0.0]\nnegate: 0\n"
                                    "occupied_thresh: 0.65\nfree_thresh: 0.196\n");
  auto grid = LoadMapServerMap(yaml);
  ASSERT_TRUE(grid.ok()) << grid.error();
  EXPECT_EQ(grid->width, 3);
  EXPECT_EQ(grid->height, 2);
  // PGM row 0 is the top: it becomes grid row 1.
  EXPECT_EQ(grid->At({0, 1}), kOccupied);
  EXPECT_EQ(grid->At({1, 1}), kUnknown);  // p = 50/255 = 0.19608, not below free_thresh
  EXPECT_EQ(grid->At({2, 1}), kFree);
  EXPECT_EQ(grid->At({0, 0}), kOccupied);  // p = 205/255 = 0.80
  EXPECT_EQ(grid->At({1, 0}), kUnknown);   // p = 75/255 = 0.29
  EXPECT_EQ(grid->At({2, 0}), kFree);      // p = 1/255
  EXPECT_EQ(grid->origin, Eigen::Vector3d(1.0, -2.0, 0.0));
}

TEST(MapServer, ThresholdArithmeticMatchesMapServer) {
  // p = (255 - v) / 255: v = 89 -> 0.651 (> 0.65 occupied), v = 90 -> 0.647 (unknown),
  // v = 205 -> 0.196 (not < 0.196: unknown), v = 206 -> 0.192 (free).
  const std::string yaml = WriteMap("thresholds", {89, 90, 205, 206}, 4, 1,
                                    "origin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\n"
                                    "free_thresh: 0.196\n");
  auto grid = LoadMapServerMap(yaml);
  ASSERT_TRUE(grid.ok()) << grid.error();
  EXPECT_EQ(grid->At({0, 0}), kOccupied);
  EXPECT_EQ(grid->At({1, 0}), kUnknown);
  EXPECT_EQ(grid->At({2, 0}), kUnknown);
  EXPECT_EQ(grid->At({3, 0}), kFree);
}

TEST(MapServer, NegateScaleAndRaw) {
  const std::vector<unsigned char> pixels = {0, 128, 255};
  auto negated = LoadMapServerMap(WriteMap("negate", pixels, 3, 1,
                                           "origin: [0, 0, 0]\nnegate: 1\noccupied_thresh: 0.65\n"
                                           "free_thresh: 0.2\n"));
  ASSERT_TRUE(negated.ok()) << negated.error();
  EXPECT_EQ(negated->At({0, 0}), kFree);      // black is free when negated
  EXPECT_EQ(negated->At({2, 0}), kOccupied);  // white is occupied
  auto scaled = LoadMapServerMap(WriteMap("scale", pixels, 3, 1,
                                          "mode: scale\norigin: [0, 0, 0]\nnegate: 0\n"
                                          "occupied_thresh: 0.65\nfree_thresh: 0.2\n"));
  ASSERT_TRUE(scaled.ok()) << scaled.error();
  // v = 128: p = 127/255 = 0.498; 99 (0.498 - 0.2) / 0.45 = 65.6 -> 65.
  EXPECT_EQ(scaled->At({1, 0}), 65);
  EXPECT_EQ(scaled->At({0, 0}), kOccupied);
  EXPECT_EQ(scaled->At({2, 0}), kFree);
  auto raw = LoadMapServerMap(WriteMap("raw", {0, 55, 100, 101}, 4, 1,
                                       "mode: raw\norigin: [0, 0, 0]\nnegate: 0\n"
                                       "occupied_thresh: 0.65\nfree_thresh: 0.2\n"));
  ASSERT_TRUE(raw.ok()) << raw.error();
  EXPECT_EQ(raw->At({1, 0}), 55);
  EXPECT_EQ(raw->At({2, 0}), 100);
  EXPECT_EQ(raw->At({3, 0}), kUnknown);
}

TEST(MapServer, OriginWithYawPlacesCells) {
  auto grid = LoadMapServerMap(WriteMap("yawed", {255, 255, 0, 255}, 2, 2,
                                        "origin: [2.0, 1.0, 1.5707963267948966]\nnegate: 0\n"
                                        "occupied_thresh: 0.65\nfree_thresh: 0.196\n"));
  ASSERT_TRUE(grid.ok()) << grid.error();
  // Cell (0,0) (bottom-left, pixel 0 of row 1) has its centre at origin + R(90°)(0.25, 0.25).
  const Eigen::Vector2d c = grid->CellCenter({0, 0});
  EXPECT_NEAR(c.x(), 2.0 - 0.25, 1e-12);
  EXPECT_NEAR(c.y(), 1.0 + 0.25, 1e-12);
  EXPECT_TRUE(grid->IsOccupiedAt(c.x(), c.y()));
  // The grid's rows run along map -x at this yaw: 0.75 m towards -x is row 1.
  const auto cell = grid->CellAt(2.0 - 0.75, 1.0 + 0.25);
  ASSERT_TRUE(cell.has_value());
  EXPECT_EQ(cell->x, 0);
  EXPECT_EQ(cell->y, 1);
  EXPECT_FALSE(grid->CellAt(100.0, 100.0).has_value());
}

TEST(MapServer, BadFilesGiveClearErrors) {
  auto missing_key = LoadMapServerMap(WriteMap("nokey", {0}, 1, 1, "negate: 0\n"));
  EXPECT_NE(missing_key.error().find("missing key \"origin\""), std::string::npos);
  auto bad_origin = LoadMapServerMap(WriteMap("badorigin", {0}, 1, 1, "origin: [1, 2]\n"));
  EXPECT_NE(bad_origin.error().find("origin: expected exactly 3 numbers"), std::string::npos);
  auto bad_mode =
      LoadMapServerMap(WriteMap("badmode", {0}, 1, 1, "origin: [0,0,0]\nmode: fancy\n"));
  EXPECT_NE(bad_mode.error().find("unknown mode \"fancy\""), std::string::npos);
  // Truncated image: header says 3x2, only 4 bytes follow.
  const std::string truncated = WriteMap("truncated", {0, 0, 0, 0}, 3, 2, "origin: [0,0,0]\n");
  auto t = LoadMapServerMap(truncated);
  EXPECT_NE(t.error().find("truncated.pgm: truncated PGM"), std::string::npos) << t.error();
  EXPECT_NE(LoadMapServerMap(Dir() + "/does-not-exist.yaml").error().find("cannot open"),
            std::string::npos);
  std::ofstream(Dir() + "/notpgm.pgm") << "GIF89a";
  std::ofstream(Dir() + "/notpgm.yaml") << "image: notpgm.pgm\nresolution: 1\norigin: [0,0,0]\n";
  EXPECT_NE(LoadMapServerMap(Dir() + "/notpgm.yaml").error().find("not a PGM image"),
            std::string::npos);
}

TEST(MapServer, WriteThenLoadRoundTrips) {
  OccupancyGrid grid;
  grid.width = 4;
  grid.height = 3;
  grid.resolution = 0.05;
  grid.origin = Eigen::Vector3d(-1.5, 2.25, 0.1);
  grid.data = {0, 100, -1, 0, 100, 100, 0, -1, 0, 0, 0, 100};
  const std::string yaml = Dir() + "/written.yaml";
  ASSERT_TRUE(WriteMapServerMap(grid, yaml).ok);
  auto back = LoadMapServerMap(yaml);
  ASSERT_TRUE(back.ok()) << back.error();
  EXPECT_EQ(back->data, grid.data);
  EXPECT_EQ(back->resolution, grid.resolution);
  EXPECT_EQ(back->origin, grid.origin);
}

TEST(MapServer, LoadsTheRealWillowMap) {
  auto grid =
      LoadMapServerMap(std::string(HOLONAV_SHARED_DATA) + "/maps/willow-2010-02-18-0.10.yaml");
  ASSERT_TRUE(grid.ok()) << grid.error();
  EXPECT_EQ(grid->width, 566);
  EXPECT_EQ(grid->height, 608);
  EXPECT_DOUBLE_EQ(grid->resolution, 0.1);
  std::size_t occupied = 0, free = 0;
  for (auto v : grid->data) {
    occupied += v == kOccupied;
    free += v == kFree;
  }
  // Willow's walls are grey: only pixels <= 89 pass occupied_thresh 0.65 (544 of them).
  EXPECT_EQ(occupied, 544u);
  EXPECT_EQ(free, 109207u);  // pixels >= 206 (p < 0.196)
}

}  // namespace
}  // namespace holonav::nav
