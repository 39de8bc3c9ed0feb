#include <gtest/gtest.h>
#include <stdlib.h>

#include <algorithm>
#include <filesystem>

#include "sparse_nav/core/common/input_error.hpp"
#include "sparse_nav/io/atomic_file.hpp"
#include "sparse_nav/io/map_file.hpp"
#include "sparse_nav/io/map_server_map.hpp"
#include "sparse_nav/io/places.hpp"
#include "sparse_nav/io/planner_map.hpp"

namespace sparse_nav::io {
namespace {

/// Rows given top to bottom as in a picture: '#' occupied, '.' free, '?' unknown.
MapServerMap gridFromPicture(const std::vector<std::string>& rows, double res = 0.5) {
  MapServerMap m;
  m.height = static_cast<int>(rows.size());
  m.width = static_cast<int>(rows[0].size());
  m.resolution = res;
  m.origin_x = 1.0;
  m.origin_y = -2.0;
  m.occupancy.resize(static_cast<std::size_t>(m.width) * m.height);
  for (int y = 0; y < m.height; ++y)
    for (int x = 0; x < m.width; ++x) {
      const char c = rows[m.height - 1 - y][x];
      m.occupancy[static_cast<std::size_t>(y) * m.width + x] = c == '#' ? 100 : c == '.' ? 0 : -1;
    }
  return m;
}

bool hasSite(const PlannerMap& map, double x, double y) {
  return std::any_of(map.sites.begin(), map.sites.end(), [&](const Eigen::Vector2d& p) {
    return std::abs(p.x() - x) < 1e-9 && std::abs(p.y() - y) < 1e-9;
  });
}

TEST(PlannerMap, MapServerSitesAreWallCellsTouchingFreeSpace) {
  const MapServerMap grid = gridFromPicture({
      "#######",  // row y = 4
      "#.....#",
      "#.###.#",  // the middle '#' is surrounded by wall or free: all three touch free
      "#.....#",
      "#######",  // row y = 0
  });
  const PlannerMap map = plannerMapFromMapServer(grid);
  // Cell (x, y) centre: (1 + (x + 0.5) * 0.5, -2 + (y + 0.5) * 0.5).
  const auto cx = [](int x) { return 1.0 + (x + 0.5) * 0.5; };
  const auto cy = [](int y) { return -2.0 + (y + 0.5) * 0.5; };
  EXPECT_TRUE(hasSite(map, cx(0), cy(1)));  // left wall next to free (1, 1)
  EXPECT_TRUE(hasSite(map, cx(0), cy(0)));  // corner: touches free (1, 1) diagonally (8-nbr)
  EXPECT_TRUE(hasSite(map, cx(3), cy(2)));  // the island
  // The corner cells touch free space only diagonally; with 8 neighbours every wall cell of
  // this ring is a site: 7 + 7 + 3 + 3 ring cells + 3 island cells, plus the frontier ring
  // outside the image touches nothing free.
  EXPECT_EQ(map.sites.size(), 23u);
  EXPECT_EQ(map.frontier_sites, 0u);
  EXPECT_TRUE(map.free.isFree({cx(1), cy(1)}));
  EXPECT_FALSE(map.free.isFree({cx(0), cy(1)}));
  EXPECT_EQ(map.source, "map_server");
}

TEST(PlannerMap, InteriorWallCellsAndUnknownFrontier) {
  const MapServerMap grid = gridFromPicture({
      "####?",
      "####.",
      "##...",
  });
  const PlannerMap map = plannerMapFromMapServer(grid);
  const auto cx = [](int x) { return 1.0 + (x + 0.5) * 0.5; };
  const auto cy = [](int y) { return -2.0 + (y + 0.5) * 0.5; };
  EXPECT_FALSE(hasSite(map, cx(0), cy(2)));  // deep inside the wall: no free neighbour
  EXPECT_FALSE(hasSite(map, cx(1), cy(2)));
  EXPECT_FALSE(hasSite(map, cx(0), cy(1)));
  EXPECT_TRUE(hasSite(map, cx(1), cy(0)));   // touches free (2, 0)
  EXPECT_TRUE(hasSite(map, cx(4), cy(2)));   // unknown cell next to free: a frontier site
  EXPECT_TRUE(hasSite(map, cx(5), cy(0)));   // outside the image, next to free (4, 0)
  EXPECT_TRUE(hasSite(map, cx(3), cy(-1)));  // below the image
  EXPECT_GT(map.frontier_sites, 0u);
  EXPECT_FALSE(map.free.isFree({cx(4), cy(2)}));  // unknown is not free
}

class PlannerFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    char t[] = "/tmp/sparse_nav_planner_io_XXXXXX";
    ASSERT_NE(mkdtemp(t), nullptr);
    dir_ = t;
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string dir_;
};

TEST_F(PlannerFiles, LoadsMapServerYamlAndSparseMapFiles) {
  const MapServerMap grid = gridFromPicture({"###", "#.#", "###"}, 0.1);
  writeMapServerMap(dir_ + "/m.pgm", dir_ + "/m.yaml", grid.occupancy, 3, 3, 0.1, 1.0, -2.0);
  const PlannerMap a = loadPlannerMap(dir_ + "/m.yaml");
  EXPECT_EQ(a.source, "map_server");
  EXPECT_EQ(a.sites.size(), 8u);

  core::MapSnapshot s;
  s.keyframes.push_back({0, 0.0, core::Pose2()});
  for (int i = 0; i < 5; ++i) {
    core::MapSnapshot::Point p;
    p.x = i;
    p.y = 2.0 * i;
    s.points.push_back(p);
  }
  s.free_width = 2;
  s.free_height = 1;
  s.free_cells = {0, 3};
  saveMap(dir_ + "/map", s);
  const PlannerMap b = loadPlannerMap(dir_ + "/map");
  EXPECT_EQ(b.source, "sparse_map");
  ASSERT_EQ(b.sites.size(), 5u);
  EXPECT_EQ(b.sites[3], Eigen::Vector2d(3.0, 6.0));
  EXPECT_FALSE(b.free.isFree({0.05, 0.05}));
  EXPECT_TRUE(b.free.isFree({0.15, 0.05}));

  EXPECT_THROW(loadPlannerMap(dir_ + "/missing"), core::InputError);
  writeFileAtomically(dir_ + "/junk", "SNAVMAP");  // too short for the magic: read as YAML
  EXPECT_THROW(loadPlannerMap(dir_ + "/junk"), core::InputError);
}

TEST(Places, ParsesTheDocumentedFormat) {
  const Places p = parsePlaces(
      "# Named places in the map frame (m, rad)\n"
      "places:\n"
      "  FrontDoor: [1.0, 0.5, 0.0]\n"
      "\n"
      "  Fridge: [6.2, 3.1, 1.57]   # by the window\r\n"
      "  kitchen_2: [-1, +2e0, -3.1]\n",
      "places.yaml");
  ASSERT_EQ(p.size(), 3u);
  EXPECT_DOUBLE_EQ(p.at("Fridge").x, 6.2);
  EXPECT_DOUBLE_EQ(p.at("Fridge").yaw, 1.57);
  EXPECT_DOUBLE_EQ(p.at("kitchen_2").y, 2.0);
  EXPECT_TRUE(parsePlaces("places:\n", "f").empty());
}

TEST(Places, WrittenFileReadsBackExactly) {
  const Places places = {{"Fridge", core::Pose2(6.25, 3.6, 1.57)},
                         {"Sofa", core::Pose2(-0.1, 1.0 / 3.0, -3.14159)}};
  const Places back = parsePlaces(formatPlaces(places), "f");
  ASSERT_EQ(back.size(), 2u);
  for (const auto& [name, pose] : places) {
    EXPECT_EQ(back.at(name).x, pose.x);  // bit for bit
    EXPECT_EQ(back.at(name).y, pose.y);
    EXPECT_EQ(back.at(name).yaw, pose.yaw);
  }
  EXPECT_TRUE(parsePlaces(formatPlaces({}), "f").empty());
  EXPECT_THROW(writePlaces("/nonexistent/dir/places.yaml", places), core::InputError);
  EXPECT_TRUE(isValidPlaceName("Kitchen_2"));
  EXPECT_FALSE(isValidPlaceName("2nd"));
  EXPECT_FALSE(isValidPlaceName("my place"));
  EXPECT_FALSE(isValidPlaceName(""));
}

TEST(Places, ErrorsNameFileAndLine) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"", "f:1:"},                                           // no places: key
      {"# only a comment\n", "f:1:"},                         //
      {"place:\n  A: [1, 2, 3]\n", "f:1:"},                   // misspelt key
      {"  A: [1, 2, 3]\n", "f:1:"},                           // entry before the key
      {"places:\n  A: [1, 2]\n", "f:2:"},                     // two numbers
      {"places:\n  A: [1, 2, 3, 4]\n", "f:2:"},               // four
      {"places:\n  A: [1, x, 3]\n", "f:2:"},                  // not a number
      {"places:\n  A: [1, nan, 3]\n", "f:2:"},                // not finite
      {"places:\n  A: 1, 2, 3\n", "f:2:"},                    // no brackets
      {"places:\n  A: [1, 2, 3]\n  A: [4, 5, 6]\n", "f:3:"},  // twice
      {"places:\n  2nd: [1, 2, 3]\n", "f:2:"},                // bad name
      {"places:\n  my place: [1, 2, 3]\n", "f:2:"},           // bad name
      {"places:\n\tA: [1, 2, 3]\n", "f:2:"},                  // tab
      {"places:\n  A [1, 2, 3]\n", "f:2:"},                   // no colon
      {"places:\nplaces:\n", "f:2:"},                         // second key
  };
  for (const auto& [text, where] : cases) {
    try {
      parsePlaces(text, "f");
      ADD_FAILURE() << "accepted: " << text;
    } catch (const core::InputError& e) {
      EXPECT_EQ(std::string(e.what()).rfind(where, 0), 0u) << e.what() << " for: " << text;
    }
  }
  EXPECT_THROW(readPlaces("/nonexistent/places.yaml"), core::InputError);
}

}  // namespace
}  // namespace sparse_nav::io
