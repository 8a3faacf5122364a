#include "sim/traffic.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <mutex>
#include <tuple>

namespace v2v::sim {
namespace {

constexpr double kDt = 0.05;  // integration and recording tick (s)
constexpr double kIdmAccel = 1.5, kIdmDecel = 2.0, kIdmHeadway = 1.2, kIdmMinGap = 2.5;
constexpr double kMaxDecel = 9.0;
constexpr double kLateralAccel = 2.5;  // comfort limit on arcs (m/s^2)
constexpr double kLookahead = 150.0;
constexpr double kDivergeZone = 15.0;  // connectors from one lane overlap for their first metres
// Vehicles wait this far before the intersection box (a crosswalk's width), which keeps
// them clear of the rear of a long vehicle swinging out as it turns.
constexpr double kStopSetback = 4.5;
constexpr double kRoomGap = 4.0;  // free length an exit lane must offer per entering vehicle

// Worst-case footprints of the two size classes used for intersection conflicts.
constexpr double kSmallLength = 6.0, kSmallWidth = 2.3, kLargeLength = 13.0, kLargeWidth = 2.8;

// conflict[(a * 2 + size_a) * (n * 2) + (b * 2 + size_b)] for canonical connectors a, b.
struct ConflictTable {
  int n = 0;
  std::vector<uint8_t> bits;
  bool At(int a, bool large_a, int b, bool large_b) const {
    return bits[static_cast<size_t>((a * 2 + large_a) * (n * 2) + (b * 2 + large_b))] != 0;
  }
};

ConflictTable ComputeConflicts(const City& city) {
  ConflictTable t;
  t.n = city.NumCanonicalConnectors();
  t.bits.assign(static_cast<size_t>(4 * t.n * t.n), 0);
  const int lanes = city.options.lanes_per_direction;
  std::vector<LanePath> paths(static_cast<size_t>(t.n));
  for (int dir = 0; dir < 4; ++dir)
    for (int k = 0; k < lanes; ++k)
      for (Turn turn : {Turn::kStraight, Turn::kLeft, Turn::kRight})
        paths[static_cast<size_t>(city.CanonicalIndex(dir, k, turn))] =
            ConnectorPath(city, Eigen::Vector2d::Zero(), dir, k, turn);
  auto boxes = [&](const LanePath& p, bool large) {
    std::vector<RotatedBox> out;
    const int steps = std::max(2, static_cast<int>(std::ceil(p.length / 0.75)));
    for (int i = 0; i <= steps; ++i) {
      const Se2 pose = p.PoseAt(p.length * i / steps);
      out.push_back({pose.translation(), large ? kLargeLength : kSmallLength, large ? kLargeWidth : kSmallWidth,
                     pose.heading()});
    }
    return out;
  };
  std::vector<std::vector<RotatedBox>> swept[2];
  for (int large = 0; large < 2; ++large)
    for (const LanePath& p : paths) swept[large].push_back(boxes(p, large != 0));
  for (int a = 0; a < t.n; ++a) {
    for (int b = 0; b < t.n; ++b) {
      // Same approach lane: the two vehicles are in a queue and IDM keeps them apart.
      if (a / 3 == b / 3) continue;
      for (int la = 0; la < 2; ++la) {
        for (int lb = 0; lb < 2; ++lb) {
          bool hit = false;
          for (const RotatedBox& x : swept[la][static_cast<size_t>(a)]) {
            for (const RotatedBox& y : swept[lb][static_cast<size_t>(b)]) {
              if (BoxesOverlap(x, y)) { hit = true; break; }
            }
            if (hit) break;
          }
          t.bits[static_cast<size_t>((a * 2 + la) * (t.n * 2) + (b * 2 + lb))] = hit;
        }
      }
    }
  }
  return t;
}

// The table depends only on the intersection geometry; cities with the same options share it.
const ConflictTable& ConflictsFor(const City& city) {
  static std::mutex mu;
  static std::map<std::tuple<int, double, double, double>, ConflictTable> cache;
  const CityOptions& o = city.options;
  const auto key = std::make_tuple(o.lanes_per_direction, o.lane_width_m, o.shoulder_m, o.corner_radius_m);
  std::lock_guard<std::mutex> lock(mu);
  auto it = cache.find(key);
  if (it == cache.end()) it = cache.emplace(key, ComputeConflicts(city)).first;
  return it->second;
}

struct Vehicle {
  int actor = 0;
  double length = 0.0;
  bool large = false;
  int element = 0;  // lane id, or num_lanes + connector id
  double s = 0.0;   // arclength of the centre along the element
  double v = 0.0;
  double v0 = 0.0;  // desired speed
  int next_connector = -1;
  bool committed = false;  // allowed to cross the stop line at the end of this lane
  int holding = -1;        // connector whose conflict zone this vehicle occupies
};

class TrafficSim {
 public:
  TrafficSim(const City& city, const SimConfig& config, Rng& rng)
      : city_(city), config_(config), rng_(rng), conflicts_(ConflictsFor(city)),
        num_lanes_(static_cast<int>(city.lanes.size())) {
    occupancy_.resize(city.lanes.size() + city.connectors.size());
    hold_count_.assign(city.connectors.size() * 2, 0);
    pending_.assign(city.lanes.size(), 0.0);
    node_connectors_.resize(city.nodes.size());
    for (const Connector& c : city.connectors) node_connectors_[static_cast<size_t>(c.node)].push_back(c.id);
  }

  std::vector<Actor> Run(SimTime record_start, SimTime record_end, TrafficStats* stats) {
    std::vector<Actor> actors;
    Spawn(actors);
    const int moving = static_cast<int>(actors.size());
    SpawnParked(actors);
    const int64_t dt_ns = static_cast<int64_t>(kDt * 1e9);
    for (int i = 0; i < moving; ++i) actors[static_cast<size_t>(i)].track = ActorTrack(record_start, SimDuration::Nanoseconds(dt_ns));
    const int64_t warm_ticks = static_cast<int64_t>(config_.traffic.warmup_s / kDt);
    const int64_t rec_ticks = (record_end.ns() - record_start.ns() + dt_ns - 1) / dt_ns + 1;
    for (int64_t k = -warm_ticks; k < rec_ticks; ++k) {
      const double t = record_start.seconds() + static_cast<double>(k) * kDt;
      if (k >= 0) {
        for (const Vehicle& veh : vehicles_) {
          actors[static_cast<size_t>(veh.actor)].track.Append(Path(veh.element).PoseAt(veh.s), veh.v);
        }
      }
      Step(t);
    }
    if (stats) {
      stats->moving = moving;
      stats->parked = static_cast<int>(actors.size()) - moving;
      stats->forced_stops = forced_stops_;
    }
    return actors;
  }

 private:
  const LanePath& Path(int element) const {
    return element < num_lanes_ ? city_.lanes[static_cast<size_t>(element)].path
                                : city_.connectors[static_cast<size_t>(element - num_lanes_)].path;
  }
  const Connector& Con(int id) const { return city_.connectors[static_cast<size_t>(id)]; }
  const Lane& LaneOf(int id) const { return city_.lanes[static_cast<size_t>(id)]; }

  VehicleClass DrawClass(bool outer_lane) {
    const double u = rng_.Uniform();
    if (u < config_.traffic.truck_share) {
      if (!outer_lane) return VehicleClass::kCar;
      return rng_.Bernoulli(0.5) ? VehicleClass::kTruck : VehicleClass::kBus;
    }
    if (u < config_.traffic.truck_share + config_.traffic.van_share) return VehicleClass::kVan;
    return VehicleClass::kCar;
  }

  // Picks this lane's exit: inner lanes straight/left, outer lanes straight/right; when the
  // lane's own turns do not exist here, whatever exits do (all lanes then turn the same way).
  int ChooseExit(const Lane& lane) {
    const int outer = city_.options.lanes_per_direction - 1;
    std::vector<int> options;
    std::vector<double> weights;
    for (int c : lane.exits) {
      const Turn turn = Con(c).turn;
      const bool allowed = turn == Turn::kStraight || (turn == Turn::kLeft && lane.lane_index == 0) ||
                           (turn == Turn::kRight && lane.lane_index == outer);
      if (allowed) {
        options.push_back(c);
        weights.push_back(turn == Turn::kStraight ? 0.5 : 0.35);
      }
    }
    if (options.empty()) {
      options = lane.exits;
      weights.assign(options.size(), 1.0);
    }
    double total = 0;
    for (double w : weights) total += w;
    double u = rng_.Uniform() * total;
    for (size_t i = 0; i < options.size(); ++i) {
      if ((u -= weights[i]) <= 0) return options[i];
    }
    return options.back();
  }

  void Spawn(std::vector<Actor>& actors) {
    const double mean_gap = 1000.0 / std::max(1e-6, config_.traffic.vehicles_per_km_lane);
    for (const Lane& lane : city_.lanes) {
      if (config_.traffic.vehicles_per_km_lane <= 0) break;
      const bool outer = lane.lane_index == city_.options.lanes_per_direction - 1;
      double s = rng_.Uniform(0.0, mean_gap);
      double prev_front = -1e9;
      while (true) {
        Actor a;
        a.id = static_cast<int>(actors.size());
        a.shape = MakeVehicleShape(DrawClass(outer), rng_);
        const double half = a.shape.length / 2;
        s = std::max({s, half + 2.0, prev_front + half + 8.0});
        if (s + half + 4.0 > lane.path.length) break;
        Vehicle v;
        v.actor = a.id;
        v.length = a.shape.length;
        v.large = a.shape.length > kSmallLength - 0.2;
        v.element = lane.id;
        v.s = s;
        v.v0 = rng_.Uniform(config_.traffic.speed_min_mps, config_.traffic.speed_max_mps);
        if (v.large) v.v0 = std::min(v.v0, 14.0);
        v.v = 0.5 * v.v0;
        v.next_connector = ChooseExit(lane);
        vehicles_.push_back(v);
        actors.push_back(std::move(a));
        prev_front = s + half;
        s += -std::log(1.0 - rng_.Uniform()) * mean_gap;
      }
    }
  }

  void SpawnParked(std::vector<Actor>& actors) {
    for (const ParkingSlot& slot : city_.parking_slots) {
      if (!rng_.Bernoulli(config_.city.parked_probability)) continue;
      Actor a;
      a.id = static_cast<int>(actors.size());
      a.parked = true;
      a.shape = MakeVehicleShape(rng_.Bernoulli(0.8) ? VehicleClass::kCar : VehicleClass::kVan, rng_);
      const Eigen::Vector2d lateral(-std::sin(slot.heading), std::cos(slot.heading));
      const Eigen::Vector2d pos = slot.position + lateral * rng_.Uniform(-0.15, 0.15);
      a.track = ActorTrack(Se2(pos, slot.heading + rng_.Uniform(-0.04, 0.04)));
      actors.push_back(std::move(a));
    }
  }

  bool Green(int node, int dir, double t) const {
    const Node& n = city_.nodes[static_cast<size_t>(node)];
    const double g = config_.traffic.green_s;
    // Floor division and a non-negative modulo: t is negative during the warm-up.
    const int64_t phase = static_cast<int64_t>(std::floor((t + n.phase_offset_s) / g));
    const int64_t count = static_cast<int64_t>(n.approaches.size());
    const size_t idx = static_cast<size_t>(((phase % count) + count) % count);
    return n.approaches[idx] == dir;
  }

  // Position of vehicle `i` in its element's occupancy list (sorted by s).
  size_t Rank(int i) const {
    const auto& occ = occupancy_[static_cast<size_t>(vehicles_[static_cast<size_t>(i)].element)];
    return static_cast<size_t>(std::find(occ.begin(), occ.end(), i) - occ.begin());
  }

  const Vehicle* FirstOn(int element) const {
    const auto& occ = occupancy_[static_cast<size_t>(element)];
    return occ.empty() ? nullptr : &vehicles_[static_cast<size_t>(occ.front())];
  }

  bool TryCommit(Vehicle& me, double t) {
    if (me.holding >= 0) return false;  // still clearing the previous intersection
    const Lane& lane = LaneOf(me.element);
    const Connector& con = Con(me.next_connector);
    if (!Green(lane.to_node, lane.dir, t)) return false;
    for (int c : node_connectors_[static_cast<size_t>(lane.to_node)]) {
      for (int large = 0; large < 2; ++large) {
        if (hold_count_[static_cast<size_t>(c * 2 + large)] == 0) continue;
        if (conflicts_.At(con.canonical, me.large, Con(c).canonical, large != 0)) return false;
      }
    }
    // Do not block the box: the exit lane must have room for us and for every vehicle
    // already committed to it that has not reached it yet.
    const double needed = pending_[static_cast<size_t>(con.to_lane)] + me.length + kRoomGap;
    if (const Vehicle* last = FirstOn(con.to_lane)) {
      if (last->s - last->length / 2 < needed) return false;
    }
    me.committed = true;
    me.holding = con.id;
    ++hold_count_[static_cast<size_t>(con.id * 2 + me.large)];
    pending_[static_cast<size_t>(con.to_lane)] += me.length + kRoomGap;
    return true;
  }

  double Acceleration(int i) const {
    const Vehicle& me = vehicles_[static_cast<size_t>(i)];
    double gap = std::numeric_limits<double>::infinity(), lead_v = 0.0;
    auto consider = [&](double g, double v) {
      if (g < gap) gap = g, lead_v = v;
    };
    auto gap_to = [&](double dist_to_centre, const Vehicle& o) {
      consider(dist_to_centre - (me.length + o.length) / 2.0, o.v);
    };
    const auto& occ = occupancy_[static_cast<size_t>(me.element)];
    const size_t r = Rank(i);
    const double dist = Path(me.element).length - me.s;
    double v0 = me.v0;
    if (r + 1 < occ.size()) {
      const Vehicle& o = vehicles_[static_cast<size_t>(occ[r + 1])];
      gap_to(o.s - me.s, o);
    }
    if (me.element < num_lanes_) {
      const Lane& lane = LaneOf(me.element);
      const Connector& con = Con(me.next_connector);
      if (r + 1 >= occ.size()) {
        if (!me.committed) {
          consider(dist - me.length / 2.0 - kStopSetback, 0.0);  // stop line
        } else {
          for (int c : lane.exits) {
            for (int j : occupancy_[static_cast<size_t>(num_lanes_ + c)]) {
              const Vehicle& o = vehicles_[static_cast<size_t>(j)];
              if (c == con.id || o.s < kDivergeZone) gap_to(dist + o.s, o);
              break;  // the nearest on each connector
            }
          }
          if (occupancy_[static_cast<size_t>(num_lanes_ + con.id)].empty()) {
            if (const Vehicle* o = FirstOn(con.to_lane)) gap_to(dist + con.path.length + o->s, *o);
          }
        }
      }
      if (con.path.kind == LanePath::Kind::kArc) {
        const double vt = std::sqrt(kLateralAccel * con.path.radius);
        v0 = std::min(v0, std::sqrt(vt * vt + 2.0 * 1.5 * std::max(0.0, dist - me.length / 2.0)));
      }
    } else {
      const Connector& con = Con(me.element - num_lanes_);
      if (con.path.kind == LanePath::Kind::kArc) v0 = std::min(v0, std::sqrt(kLateralAccel * con.path.radius));
      for (int c : LaneOf(con.from_lane).exits) {
        if (c == con.id) continue;
        for (int j : occupancy_[static_cast<size_t>(num_lanes_ + c)]) {
          const Vehicle& o = vehicles_[static_cast<size_t>(j)];
          if (o.s > me.s && o.s < kDivergeZone) { gap_to(o.s - me.s, o); break; }
        }
      }
      if (r + 1 >= occ.size()) {
        if (const Vehicle* o = FirstOn(con.to_lane)) gap_to(dist + o->s, *o);
      }
    }
    v0 = std::max(v0, 0.5);
    double acc = kIdmAccel * (1.0 - std::pow(me.v / v0, 4));
    if (gap < kLookahead) {
      const double g = std::max(gap, 0.05);
      const double s_star =
          kIdmMinGap + std::max(0.0, me.v * kIdmHeadway + me.v * (me.v - lead_v) / (2.0 * std::sqrt(kIdmAccel * kIdmDecel)));
      acc -= kIdmAccel * (s_star / g) * (s_star / g);
    }
    return std::clamp(acc, -kMaxDecel, kIdmAccel);
  }

  void Step(double t) {
    for (auto& occ : occupancy_) occ.clear();
    for (int i = 0; i < static_cast<int>(vehicles_.size()); ++i)
      occupancy_[static_cast<size_t>(vehicles_[static_cast<size_t>(i)].element)].push_back(i);
    for (auto& occ : occupancy_) {
      std::sort(occ.begin(), occ.end(), [&](int a, int b) {
        return vehicles_[static_cast<size_t>(a)].s < vehicles_[static_cast<size_t>(b)].s;
      });
    }
    // Commit decisions: only the front vehicle of a lane may commit, so a committed vehicle
    // never waits in a queue while it holds conflicting connectors against other approaches.
    for (int lane = 0; lane < num_lanes_; ++lane) {
      const auto& occ = occupancy_[static_cast<size_t>(lane)];
      if (occ.empty()) continue;
      Vehicle& me = vehicles_[static_cast<size_t>(occ.back())];
      if (me.committed) continue;
      const double dist_line = Path(lane).length - me.s - me.length / 2.0;
      if (dist_line < std::max(20.0, me.v * me.v / (2.0 * kIdmDecel) + 12.0)) TryCommit(me, t);
    }
    std::vector<double> acc(vehicles_.size());
    for (int i = 0; i < static_cast<int>(vehicles_.size()); ++i) acc[static_cast<size_t>(i)] = Acceleration(i);
    for (size_t i = 0; i < vehicles_.size(); ++i) {
      Vehicle& me = vehicles_[i];
      const double v_new = std::max(0.0, me.v + acc[i] * kDt);
      const double ds = (v_new == 0.0 && acc[i] < 0) ? me.v * me.v / (-2.0 * acc[i]) : 0.5 * (me.v + v_new) * kDt;
      me.s += ds;
      me.v = v_new;
      Advance(me);
      if (me.holding >= 0 && me.element == Con(me.holding).to_lane && me.s - me.length / 2.0 > 1.0) {
        --hold_count_[static_cast<size_t>(me.holding * 2 + me.large)];
        me.holding = -1;
      }
    }
  }

  void Advance(Vehicle& me) {
    while (me.s > Path(me.element).length) {
      if (me.element < num_lanes_) {
        if (!me.committed) {  // IDM should have stopped it; clamp and count
          me.s = Path(me.element).length;
          me.v = 0.0;
          ++forced_stops_;
          return;
        }
        me.s -= Path(me.element).length;
        me.element = num_lanes_ + me.next_connector;
        me.committed = false;
      } else {
        const Connector& con = Con(me.element - num_lanes_);
        me.s -= con.path.length;
        me.element = con.to_lane;
        pending_[static_cast<size_t>(con.to_lane)] -= me.length + kRoomGap;
        me.next_connector = ChooseExit(LaneOf(con.to_lane));
      }
    }
  }

  const City& city_;
  const SimConfig& config_;
  Rng& rng_;
  const ConflictTable& conflicts_;
  const int num_lanes_;
  std::vector<Vehicle> vehicles_;
  std::vector<std::vector<int>> occupancy_;
  std::vector<int> hold_count_;  // [connector * 2 + large]
  std::vector<double> pending_;  // per lane: length committed to enter it but not yet in
  std::vector<std::vector<int>> node_connectors_;
  int forced_stops_ = 0;
};

}  // namespace

std::vector<Actor> SimulateTraffic(const City& city, const SimConfig& config, SimTime record_start,
                                   SimTime record_end, Rng& rng, TrafficStats* stats) {
  TrafficSim sim(city, config, rng);
  return sim.Run(record_start, record_end, stats);
}

}  // namespace v2v::sim
