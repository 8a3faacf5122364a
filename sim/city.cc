#include "sim/city.h"

#include <algorithm>
#include <cmath>

namespace v2v::sim {
namespace {

Eigen::Vector2d RightNormal(int dir) {
  const Eigen::Vector2d d = DirectionVector(dir);
  return Eigen::Vector2d(d.y(), -d.x());
}

void AddBlockBuildings(City& city, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, Rng& rng) {
  const CityOptions& o = city.options;
  const Eigen::Vector2d size = hi - lo;
  if (size.x() < 8 || size.y() < 8) return;
  const int nx = std::clamp(static_cast<int>(size.x() / 22.0) + rng.UniformInt(-1, 0), 1, 4);
  const int ny = std::clamp(static_cast<int>(size.y() / 22.0) + rng.UniformInt(-1, 0), 1, 4);
  for (int i = 0; i < nx; ++i) {
    for (int j = 0; j < ny; ++j) {
      if (rng.Bernoulli(o.empty_lot_probability)) continue;
      const double x0 = lo.x() + size.x() * i / nx, x1 = lo.x() + size.x() * (i + 1) / nx;
      const double y0 = lo.y() + size.y() * j / ny, y1 = lo.y() + size.y() * (j + 1) / ny;
      // Setback from the lot edges varies, so facades do not line up like a wall.
      const double ix0 = x0 + rng.Uniform(0.5, 3.0), ix1 = x1 - rng.Uniform(0.5, 3.0);
      const double iy0 = y0 + rng.Uniform(0.5, 3.0), iy1 = y1 - rng.Uniform(0.5, 3.0);
      if (ix1 - ix0 < 4 || iy1 - iy0 < 4) continue;
      // Skewed towards low buildings, as in most cities.
      const double u = rng.Uniform();
      const double h = o.building_min_height_m + (o.building_max_height_m - o.building_min_height_m) * u * u;
      OrientedBox3 b;
      b.footprint.center = Eigen::Vector2d((ix0 + ix1) / 2, (iy0 + iy1) / 2);
      b.footprint.length = ix1 - ix0;
      b.footprint.width = iy1 - iy0;
      b.footprint.heading = 0.0;
      b.z_min = 0.0;
      b.z_max = h;
      city.buildings.push_back(b);
    }
  }
}

}  // namespace

Eigen::Vector2d DirectionVector(int dir) {
  static const Eigen::Vector2d kDirs[4] = {{1, 0}, {0, 1}, {-1, 0}, {0, -1}};
  return kDirs[dir & 3];
}

bool City::OnRoad(const Eigen::Vector2d& p) const {
  const double s = options.block_size_m;
  const double dx = std::abs(p.x() - s * std::round(p.x() / s));
  const double dy = std::abs(p.y() - s * std::round(p.y() / s));
  const bool in_x = p.x() >= -road_half_width && p.x() <= s * options.blocks_x + road_half_width;
  const bool in_y = p.y() >= -road_half_width && p.y() <= s * options.blocks_y + road_half_width;
  return in_x && in_y && (dx <= road_half_width || dy <= road_half_width);
}

LanePath ConnectorPath(const City& city, const Eigen::Vector2d& c, int dir, int lane_index, Turn turn) {
  const Eigen::Vector2d d = DirectionVector(dir), n = RightNormal(dir);
  const double W = city.box_half, off = city.LaneOffset(lane_index);
  const Eigen::Vector2d a = c - d * W + n * off;
  switch (turn) {
    case Turn::kStraight: return LanePath::Line(a, c + d * W + n * off);
    case Turn::kLeft: return LanePath::Arc(c - n * W - d * W, a, +1.0);  // about the near-left corner
    case Turn::kRight: break;
  }
  return LanePath::Arc(c + n * W - d * W, a, -1.0);  // about the near-right corner
}

City BuildCity(const CityOptions& o, Rng& rng) {
  City city;
  city.options = o;
  city.road_half_width = o.lanes_per_direction * o.lane_width_m + o.shoulder_m;
  city.box_half = city.road_half_width + o.corner_radius_m;
  const int nx = o.blocks_x + 1, ny = o.blocks_y + 1;
  const double s = o.block_size_m;

  // Nodes.
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      Node n;
      n.position = Eigen::Vector2d(i * s, j * s);
      n.neighbor[kEast] = i + 1 < nx ? j * nx + i + 1 : -1;
      n.neighbor[kWest] = i > 0 ? j * nx + i - 1 : -1;
      n.neighbor[kNorth] = j + 1 < ny ? (j + 1) * nx + i : -1;
      n.neighbor[kSouth] = j > 0 ? (j - 1) * nx + i : -1;
      n.phase_offset_s = rng.Uniform(0.0, 4.0 * 8.0);
      city.nodes.push_back(n);
    }
  }
  // Lanes: for every node and direction with a neighbour, one lane per lane index.
  std::vector<std::array<std::vector<int>, 4>> outgoing(city.nodes.size());  // [node][dir] -> lanes by index
  for (int a = 0; a < static_cast<int>(city.nodes.size()); ++a) {
    for (int dir = 0; dir < 4; ++dir) {
      const int b = city.nodes[a].neighbor[dir];
      if (b < 0) continue;
      const Eigen::Vector2d d = DirectionVector(dir), n = RightNormal(dir);
      for (int k = 0; k < o.lanes_per_direction; ++k) {
        Lane lane;
        lane.id = static_cast<int>(city.lanes.size());
        lane.from_node = a;
        lane.to_node = b;
        lane.dir = dir;
        lane.lane_index = k;
        const Eigen::Vector2d off = n * city.LaneOffset(k);
        lane.path = LanePath::Line(city.nodes[a].position + d * city.box_half + off,
                                   city.nodes[b].position - d * city.box_half + off);
        outgoing[a][dir].push_back(lane.id);
        city.lanes.push_back(lane);
      }
      city.nodes[b].approaches.push_back(dir);
    }
  }
  // Connectors at each lane's end: straight, left, right where an exit exists.
  for (Lane& lane : city.lanes) {
    const int node = lane.to_node;
    const Eigen::Vector2d c = city.nodes[node].position;
    for (Turn turn : {Turn::kStraight, Turn::kLeft, Turn::kRight}) {
      const int out_dir = turn == Turn::kStraight ? lane.dir : (turn == Turn::kLeft ? (lane.dir + 1) % 4 : (lane.dir + 3) % 4);
      if (city.nodes[node].neighbor[out_dir] < 0) continue;
      Connector con;
      con.id = static_cast<int>(city.connectors.size());
      con.node = node;
      con.from_lane = lane.id;
      con.to_lane = outgoing[node][out_dir][lane.lane_index];
      con.approach_dir = lane.dir;
      con.lane_index = lane.lane_index;
      con.turn = turn;
      con.canonical = city.CanonicalIndex(lane.dir, lane.lane_index, turn);
      con.path = ConnectorPath(city, c, lane.dir, lane.lane_index, turn);
      lane.exits.push_back(con.id);
      city.connectors.push_back(con);
    }
  }
  // Buildings: inside every block, and one ring of blocks outside the outer roads.
  const double inset = city.road_half_width + o.sidewalk_m;
  const double outer_depth = 45.0;
  for (int i = -1; i <= o.blocks_x; ++i) {
    for (int j = -1; j <= o.blocks_y; ++j) {
      const double x0 = i < 0 ? -inset - outer_depth : i * s + inset;
      const double x1 = i >= o.blocks_x ? o.blocks_x * s + inset + outer_depth : (i + 1) * s - inset;
      const double y0 = j < 0 ? -inset - outer_depth : j * s + inset;
      const double y1 = j >= o.blocks_y ? o.blocks_y * s + inset + outer_depth : (j + 1) * s - inset;
      AddBlockBuildings(city, Eigen::Vector2d(x0, y0), Eigen::Vector2d(x1, y1), rng);
    }
  }
  city.min_corner = Eigen::Vector2d(-inset - outer_depth, -inset - outer_depth);
  city.max_corner = Eigen::Vector2d(o.blocks_x * s + inset + outer_depth, o.blocks_y * s + inset + outer_depth);
  // Curb-side parking slots on the shoulder of every lane segment's outer side, away from
  // intersections so turning vehicles keep clear of them.
  if (o.shoulder_m >= 2.0) {
    for (const Lane& lane : city.lanes) {
      if (lane.lane_index != o.lanes_per_direction - 1) continue;
      const Eigen::Vector2d d = DirectionVector(lane.dir), n = RightNormal(lane.dir);
      const double curb_offset = o.lanes_per_direction * o.lane_width_m + o.shoulder_m / 2.0;
      const Eigen::Vector2d base = city.nodes[lane.from_node].position + n * curb_offset;
      for (double u = city.box_half + 10.0; u + 10.0 <= s - city.box_half; u += 7.0) {
        city.parking_slots.push_back({base + d * u, static_cast<double>(std::atan2(d.y(), d.x()))});
      }
    }
  }
  return city;
}

}  // namespace v2v::sim
