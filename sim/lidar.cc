#include "sim/lidar.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <thread>

#include "core/angle.h"
#include "sim/random.h"

namespace v2v::sim {
namespace {

constexpr double kCellSize = 8.0;  // static grid cell (m)
constexpr float kReflectGround = 0.12f, kReflectVehicle = 0.55f;

struct StaticBox {
  Eigen::Vector2d center;
  double half_l, half_w, c, s;
  float z_min, z_max;
  int32_t hit;
  float reflect;
};

// A box crossed by the 2D ray of one column: the horizontal range interval inside it.
struct Candidate {
  float t_in, t_out;
  float z_min, z_max;
  float side_cos;  // |cos| between the ray and the face entered at t_in (horizontal)
  float reflect;
  int32_t hit;
};

// 2D slab test of the ray O + t d against an oriented rectangle.
bool SlabInterval(const Eigen::Vector2d& o, const Eigen::Vector2d& d, const Eigen::Vector2d& center, double c,
                  double s, double half_l, double half_w, double t_max, float* t_in, float* t_out, float* side_cos) {
  const Eigen::Vector2d rel = o - center;
  const double ox = c * rel.x() + s * rel.y(), oy = -s * rel.x() + c * rel.y();
  const double dx = c * d.x() + s * d.y(), dy = -s * d.x() + c * d.y();
  double lo = -std::numeric_limits<double>::infinity(), hi = std::numeric_limits<double>::infinity();
  double cos_face = 0.0;
  auto slab = [&](double oc, double dc, double half) -> bool {
    if (std::abs(dc) < 1e-12) return std::abs(oc) <= half;
    double a = (-half - oc) / dc, b = (half - oc) / dc;
    if (a > b) std::swap(a, b);
    if (a > lo) lo = a, cos_face = std::abs(dc);
    hi = std::min(hi, b);
    return true;
  };
  if (!slab(ox, dx, half_l) || !slab(oy, dy, half_w)) return false;
  if (lo > hi || hi < 0.0 || lo > t_max) return false;
  *t_in = static_cast<float>(lo);
  *t_out = static_cast<float>(hi);
  *side_cos = static_cast<float>(cos_face);
  return true;
}

}  // namespace

struct RayCaster::Impl {
  std::vector<StaticBox> boxes;
  Eigen::Vector2d grid_origin;
  int nx = 0, ny = 0;
  std::vector<int> cell_start;  // CSR: boxes of cell i are cell_items[cell_start[i] .. cell_start[i+1])
  std::vector<int> cell_items;
  std::vector<int> moving;       // ids of moving actors
  std::vector<double> bound_radius;  // per actor id

  void AddBox(const RotatedBox& fp, double z_min, double z_max, int32_t hit, float reflect) {
    boxes.push_back({fp.center, fp.length / 2, fp.width / 2, std::cos(fp.heading), std::sin(fp.heading),
                     static_cast<float>(z_min), static_cast<float>(z_max), hit, reflect});
  }

  void BuildGrid(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) {
    grid_origin = lo;
    nx = std::max(1, static_cast<int>(std::ceil((hi.x() - lo.x()) / kCellSize)));
    ny = std::max(1, static_cast<int>(std::ceil((hi.y() - lo.y()) / kCellSize)));
    std::vector<std::vector<int>> cells(static_cast<size_t>(nx * ny));
    for (int i = 0; i < static_cast<int>(boxes.size()); ++i) {
      const StaticBox& b = boxes[static_cast<size_t>(i)];
      const double ex = std::abs(b.c) * b.half_l + std::abs(b.s) * b.half_w;
      const double ey = std::abs(b.s) * b.half_l + std::abs(b.c) * b.half_w;
      const int x0 = std::clamp(static_cast<int>((b.center.x() - ex - lo.x()) / kCellSize), 0, nx - 1);
      const int x1 = std::clamp(static_cast<int>((b.center.x() + ex - lo.x()) / kCellSize), 0, nx - 1);
      const int y0 = std::clamp(static_cast<int>((b.center.y() - ey - lo.y()) / kCellSize), 0, ny - 1);
      const int y1 = std::clamp(static_cast<int>((b.center.y() + ey - lo.y()) / kCellSize), 0, ny - 1);
      for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x) cells[static_cast<size_t>(y * nx + x)].push_back(i);
    }
    cell_start.assign(cells.size() + 1, 0);
    for (size_t i = 0; i < cells.size(); ++i) cell_start[i + 1] = cell_start[i] + static_cast<int>(cells[i].size());
    cell_items.clear();
    for (const auto& c : cells) cell_items.insert(cell_items.end(), c.begin(), c.end());
  }
};

RayCaster::RayCaster(const Scene& scene) : scene_(scene), impl_(std::make_unique<Impl>()) {
  Rng rng(HashSeed(scene.seed, {0xB01D}));
  for (const OrientedBox3& b : scene.city.buildings) {
    impl_->AddBox(b.footprint, b.z_min, b.z_max, kHitBuilding, static_cast<float>(rng.Uniform(0.25, 0.5)));
  }
  impl_->bound_radius.resize(scene.actors.size());
  for (const Actor& a : scene.actors) {
    impl_->bound_radius[static_cast<size_t>(a.id)] = 0.5 * std::hypot(a.shape.length, a.shape.width);
    if (!a.parked) {
      impl_->moving.push_back(a.id);
      continue;
    }
    const Se2 pose = a.track.PoseAt(SimTime());
    for (const VehiclePart& p : a.shape.parts) {
      const RotatedBox fp{pose * Eigen::Vector2d(p.x_center, 0.0), p.length, p.width, pose.heading()};
      impl_->AddBox(fp, p.z_min, p.z_max, a.id, kReflectVehicle);
    }
  }
  const Eigen::Vector2d margin(20.0, 20.0);
  impl_->BuildGrid(scene.city.min_corner - margin, scene.city.max_corner + margin);
}

RayCaster::~RayCaster() = default;

LidarSweep RayCaster::Cast(int sdv, SimTime start, int threads) const {
  const LidarOptions& lo = scene_.config.lidar;
  const Impl& im = *impl_;
  const Actor& self = scene_.actors.at(static_cast<size_t>(sdv));
  const int beams = lo.beams, columns = lo.columns;
  const double period = 1.0 / lo.rotation_hz;
  const double z0 = scene_.SensorHeight(sdv);
  const double max_range = lo.max_range_m, min_range = lo.min_range_m;
  const Se2 start_pose = self.track.PoseAt(start);
  const Se2 start_inv = start_pose.inverse();
  const uint64_t sweep_seed =
      HashSeed(scene_.seed, {0x11DAull, static_cast<uint64_t>(sdv), static_cast<uint64_t>(start.ns())});

  std::vector<double> tan_phi(static_cast<size_t>(beams)), cos_phi(static_cast<size_t>(beams)),
      abs_sin_phi(static_cast<size_t>(beams));
  for (int b = 0; b < beams; ++b) {
    const double phi = DegToRad(beams == 1 ? lo.fov_down_deg
                                           : lo.fov_down_deg + (lo.fov_up_deg - lo.fov_down_deg) * b / (beams - 1));
    tan_phi[static_cast<size_t>(b)] = std::tan(phi);
    cos_phi[static_cast<size_t>(b)] = std::cos(phi);
    abs_sin_phi[static_cast<size_t>(b)] = std::abs(std::sin(phi));
  }
  const double tan_max = *std::max_element(tan_phi.begin(), tan_phi.end());

  // Moving actors that can come into range during this sweep (20 m/s * 0.1 s margin).
  std::vector<int> nearby;
  std::vector<Eigen::Vector2d> nearby_start;  // their centres at sweep start, for culling
  for (int id : im.moving) {
    if (id == sdv) continue;
    const Eigen::Vector2d p = scene_.actors[static_cast<size_t>(id)].track.PoseAt(start).translation();
    if ((p - start_pose.translation()).norm() < max_range + im.bound_radius[static_cast<size_t>(id)] + 5.0) {
      nearby.push_back(id);
      nearby_start.push_back(p);
    }
  }

  LidarSweep sweep;
  sweep.sdv = sdv;
  sweep.start = start;
  sweep.pose = Se3::FromSe2(start_pose);
  sweep.rays = static_cast<int64_t>(beams) * columns;
  // Column c writes its returns, in beam order, from slot c * beams on and records how
  // many; one in-place compaction afterwards keeps (column, beam) order, so the result does
  // not depend on the thread count and no second buffer is touched.
  sweep.points.resize(static_cast<size_t>(beams) * static_cast<size_t>(columns));
  std::vector<int> returns(static_cast<size_t>(columns), 0);
  auto cast_columns = [&](int c_begin, int c_end) {
    std::vector<int> stamp(im.boxes.size(), -1);
    std::vector<Candidate> cands;
    cands.reserve(64);
    for (int c = c_begin; c < c_end; ++c) {
      const double dt = lo.rolling_shutter ? period * c / columns : 0.0;
      const SimTime tau = start + SimDuration::Seconds(dt);
      const Se2 pose = lo.rolling_shutter ? self.track.PoseAt(tau) : start_pose;
      const Eigen::Vector2d o = pose.translation();
      const double az = pose.heading() + 2.0 * kPi * c / columns;
      const Eigen::Vector2d d(std::cos(az), std::sin(az));
      cands.clear();
      double block = max_range;  // every beam has ended by here
      auto add = [&](const Eigen::Vector2d& center, double cs, double sn, double hl, double hw, float zmin, float zmax,
                     int32_t hit, float reflect) {
        if (hit == sdv) return;  // a LiDAR never sees its own vehicle
        Candidate k;
        if (!SlabInterval(o, d, center, cs, sn, hl, hw, max_range, &k.t_in, &k.t_out, &k.side_cos)) return;
        k.z_min = zmin, k.z_max = zmax, k.hit = hit, k.reflect = reflect;
        cands.push_back(k);
        // A box from the ground up taller than the highest beam where we enter ends every beam.
        if (zmin <= 0.01f && zmax >= z0 + std::max(0.0f, k.t_in) * tan_max) block = std::min<double>(block, std::max(0.0f, k.t_in));
      };
      // Static boxes: Amanatides-Woo walk through the grid along the column's azimuth.
      {
        const Eigen::Vector2d g = (o - im.grid_origin) / kCellSize;
        int cx = static_cast<int>(std::floor(g.x())), cy = static_cast<int>(std::floor(g.y()));
        const int step_x = d.x() >= 0 ? 1 : -1, step_y = d.y() >= 0 ? 1 : -1;
        const double inv_x = std::abs(d.x()) > 1e-12 ? 1.0 / std::abs(d.x()) : 1e30;
        const double inv_y = std::abs(d.y()) > 1e-12 ? 1.0 / std::abs(d.y()) : 1e30;
        double t_x = ((step_x > 0 ? (cx + 1 - g.x()) : (g.x() - cx))) * kCellSize * inv_x;
        double t_y = ((step_y > 0 ? (cy + 1 - g.y()) : (g.y() - cy))) * kCellSize * inv_y;
        double t_cell = 0.0;
        while (t_cell <= block && cx >= 0 && cy >= 0 && cx < im.nx && cy < im.ny) {
          const int cell = cy * im.nx + cx;
          for (int k = im.cell_start[static_cast<size_t>(cell)]; k < im.cell_start[static_cast<size_t>(cell) + 1]; ++k) {
            const int bi = im.cell_items[static_cast<size_t>(k)];
            if (stamp[static_cast<size_t>(bi)] == c) continue;
            stamp[static_cast<size_t>(bi)] = c;
            const StaticBox& b = im.boxes[static_cast<size_t>(bi)];
            add(b.center, b.c, b.s, b.half_l, b.half_w, b.z_min, b.z_max, b.hit, b.reflect);
          }
          if (t_x < t_y) t_cell = t_x, t_x += kCellSize * inv_x, cx += step_x;
          else t_cell = t_y, t_y += kCellSize * inv_y, cy += step_y;
        }
      }
      // Moving actors: cull by a bounding circle at sweep start, then place exactly at tau.
      for (size_t ni = 0; ni < nearby.size(); ++ni) {
        const int id = nearby[ni];
        const Actor& a = scene_.actors[static_cast<size_t>(id)];
        const double r = im.bound_radius[static_cast<size_t>(id)] + 2.5;
        const Eigen::Vector2d rel = nearby_start[ni] - o;
        const double along = rel.dot(d);
        if (along < -r || along > block + r) continue;
        if (std::abs(rel.x() * d.y() - rel.y() * d.x()) > r) continue;
        const Se2 ap = a.track.PoseAt(tau);
        const double cs = std::cos(ap.heading()), sn = std::sin(ap.heading());
        for (const VehiclePart& p : a.shape.parts) {
          const Eigen::Vector2d center = ap.translation() + p.x_center * Eigen::Vector2d(cs, sn);
          add(center, cs, sn, p.length / 2, p.width / 2, static_cast<float>(p.z_min), static_cast<float>(p.z_max),
              id, kReflectVehicle);
        }
      }
      std::sort(cands.begin(), cands.end(), [](const Candidate& x, const Candidate& y) { return x.t_in < y.t_in; });

      for (int b = 0; b < beams; ++b) {
        const double tp = tan_phi[static_cast<size_t>(b)], cp = cos_phi[static_cast<size_t>(b)];
        double best = max_range * cp;
        int32_t hit = INT32_MIN;
        float reflect = 0, cos_inc = 0;
        if (tp < 0) {
          const double s_ground = -z0 / tp;
          if (s_ground < best) best = s_ground, hit = kHitGround, reflect = kReflectGround,
                                    cos_inc = static_cast<float>(abs_sin_phi[static_cast<size_t>(b)]);
        }
        for (const Candidate& k : cands) {
          if (k.t_in >= best) break;
          double lo_s, hi_s;
          if (std::abs(tp) < 1e-12) {
            if (z0 < k.z_min || z0 > k.z_max) continue;
            lo_s = -1e30, hi_s = 1e30;
          } else {
            lo_s = (k.z_min - z0) / tp, hi_s = (k.z_max - z0) / tp;
            if (lo_s > hi_s) std::swap(lo_s, hi_s);
          }
          const double a_s = std::max({static_cast<double>(k.t_in), lo_s, 0.0});
          const double b_s = std::min(static_cast<double>(k.t_out), hi_s);
          if (a_s <= b_s && a_s < best) {
            best = a_s;
            hit = k.hit;
            reflect = k.reflect;
            cos_inc = a_s == static_cast<double>(k.t_in) ? static_cast<float>(k.side_cos * cp)
                                                         : static_cast<float>(std::abs(tp) * cp);
          }
        }
        if (hit == INT32_MIN) continue;  // no return within range
        const uint64_t h1 = SplitMix64(sweep_seed ^ (static_cast<uint64_t>(c) << 20 | static_cast<uint64_t>(b)));
        if (ToUnit(h1) < lo.dropout) continue;
        const uint64_t h2 = SplitMix64(h1);
        // Irwin-Hall approximation of a unit Gaussian from four 16-bit uniforms (cheap, deterministic).
        const double gauss = (static_cast<double>((h2 & 0xFFFF) + ((h2 >> 16) & 0xFFFF) + ((h2 >> 32) & 0xFFFF) +
                                                  (h2 >> 48)) / 65536.0 - 2.0) * 1.7320508075688772;
        const double range = best / cp + lo.range_noise_m * gauss;
        if (range < min_range || range > max_range) continue;
        const double s_h = range * cp;
        const Eigen::Vector2d pw = o + s_h * d;
        const Eigen::Vector2d pv = start_inv * pw;
        LidarPoint& pt = sweep.points[static_cast<size_t>(c) * beams + returns[static_cast<size_t>(c)]++];
        pt.x = static_cast<float>(pv.x());
        pt.y = static_cast<float>(pv.y());
        pt.z = static_cast<float>(z0 + s_h * tp);
        const double noise = (ToUnit(SplitMix64(h2)) - 0.5) * 0.06;
        pt.intensity = static_cast<float>(std::clamp(reflect * (0.35 + 0.65 * cos_inc) + noise, 0.0, 1.0));
        pt.time_s = static_cast<float>(dt);
        pt.hit = hit;
      }
    }
  };

  threads = std::clamp(threads, 1, columns);
  if (threads == 1) {
    cast_columns(0, columns);
  } else {
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t) pool.emplace_back(cast_columns, columns * t / threads, columns * (t + 1) / threads);
    for (auto& th : pool) th.join();
  }
  size_t n = 0;
  for (int c = 0; c < columns; ++c) {
    const size_t from = static_cast<size_t>(c) * beams;
    for (int k = 0; k < returns[static_cast<size_t>(c)]; ++k) sweep.points[n++] = sweep.points[from + static_cast<size_t>(k)];
  }
  sweep.points.resize(n);
  return sweep;
}

std::vector<int> PointsPerActor(const LidarSweep& sweep, size_t num_actors) {
  std::vector<int> counts(num_actors, 0);
  for (const LidarPoint& p : sweep.points)
    if (p.hit >= 0 && static_cast<size_t>(p.hit) < num_actors) ++counts[static_cast<size_t>(p.hit)];
  return counts;
}

}  // namespace v2v::sim
