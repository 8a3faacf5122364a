// City: the procedural urban layout of V2V-Sim — a grid of multi-lane two-way roads,
// signalised intersections, blocks of buildings (the occluders), and curb-side parking.
//
// Geometry, right-hand traffic: road centrelines at x = i * block_size and
// y = j * block_size. Each direction has `lanes_per_direction` lanes (index 0 next to
// the centreline) and a shoulder where vehicles park. An intersection is a square box of
// half-size road_half_width + corner_radius; lanes end at its edge (the stop line) and
// connectors (straight, left and right quarter arcs, lane k to lane k) cross it. An outer
// ring of roads closes the grid, so every approach has an exit and traffic never ends.
#pragma once

#include <Eigen/Core>
#include <array>
#include <vector>

#include "core/rotated_box.h"
#include "sim/lane_path.h"
#include "sim/random.h"
#include "sim/sim_config.h"

namespace v2v::sim {

// Compass directions of travel; frozen order (east, north, west, south).
enum Direction : int { kEast = 0, kNorth = 1, kWest = 2, kSouth = 3 };
Eigen::Vector2d DirectionVector(int dir);

enum class Turn : int { kStraight = 0, kLeft = 1, kRight = 2 };

struct Lane {
  int id = 0;
  int from_node = 0;
  int to_node = 0;
  int dir = 0;         // Direction of travel
  int lane_index = 0;  // 0 = inner (next to the centreline)
  LanePath path;
  std::vector<int> exits;  // connector ids leaving from this lane's end
};

struct Connector {
  int id = 0;
  int node = 0;
  int from_lane = 0;
  int to_lane = 0;
  int approach_dir = 0;  // travel direction when entering
  int lane_index = 0;
  Turn turn = Turn::kStraight;
  int canonical = 0;  // (approach_dir, lane_index, turn) index into the conflict table
  LanePath path;
};

struct Node {
  Eigen::Vector2d position = Eigen::Vector2d::Zero();
  std::array<int, 4> neighbor{-1, -1, -1, -1};  // node reached travelling in each Direction
  std::vector<int> approaches;                  // travel directions that enter this node
  double phase_offset_s = 0.0;                  // signal cycle offset
};

struct ParkingSlot {
  Eigen::Vector2d position = Eigen::Vector2d::Zero();
  double heading = 0.0;
};

struct City {
  CityOptions options;
  double road_half_width = 0.0;  // centreline to curb
  double box_half = 0.0;         // intersection box half-size
  Eigen::Vector2d min_corner = Eigen::Vector2d::Zero();  // extent incl. outer buildings
  Eigen::Vector2d max_corner = Eigen::Vector2d::Zero();
  std::vector<Node> nodes;
  std::vector<Lane> lanes;
  std::vector<Connector> connectors;
  std::vector<OrientedBox3> buildings;
  std::vector<ParkingSlot> parking_slots;

  int NumCanonicalConnectors() const { return 4 * options.lanes_per_direction * 3; }
  int CanonicalIndex(int dir, int lane_index, Turn turn) const {
    return (dir * options.lanes_per_direction + lane_index) * 3 + static_cast<int>(turn);
  }
  // Lateral offset of lane k's centre from the road centreline.
  double LaneOffset(int lane_index) const { return (lane_index + 0.5) * options.lane_width_m; }
  // True if p lies on a road surface (lanes, shoulders or intersection boxes).
  bool OnRoad(const Eigen::Vector2d& p) const;
};

// Path of the connector for (approach dir, lane index, turn) through an intersection centred at c.
LanePath ConnectorPath(const City& city, const Eigen::Vector2d& c, int dir, int lane_index, Turn turn);

// Builds the city; building heights, lots and parking slots are drawn from `rng`.
City BuildCity(const CityOptions& options, Rng& rng);

}  // namespace v2v::sim
