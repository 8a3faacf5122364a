#define PCL_NO_PRECOMPILE
#include "sim/pcd_export.h"

#include <pcl/io/pcd_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cstdlib>
#include <fstream>
#include <map>

#include "core/atomic_file.h"

namespace v2v::sim {
struct PcdPoint {
  PCL_ADD_POINT4D;
  float intensity;
  float t;
  int32_t hit;
  PCL_MAKE_ALIGNED_OPERATOR_NEW
} EIGEN_ALIGN16;
}  // namespace v2v::sim

POINT_CLOUD_REGISTER_POINT_STRUCT(v2v::sim::PcdPoint,
                                  (float, x, x)(float, y, y)(float, z, z)(float, intensity, intensity)(float, t, t)(
                                      int32_t, hit, hit))

namespace v2v::sim {

Status WriteSweepPcd(const LidarSweep& sweep, const std::string& path) {
  pcl::PointCloud<PcdPoint> cloud;
  cloud.reserve(sweep.points.size());
  for (const LidarPoint& p : sweep.points) {
    PcdPoint q;
    q.x = p.x, q.y = p.y, q.z = p.z, q.intensity = p.intensity, q.t = p.time_s, q.hit = p.hit;
    cloud.push_back(q);
  }
  cloud.width = static_cast<uint32_t>(cloud.size());
  cloud.height = 1;
  cloud.is_dense = true;
  // Sensor pose at sweep start, so the file carries its own frame.
  const Se3& pose = sweep.pose;
  cloud.sensor_origin_ = Eigen::Vector4f(static_cast<float>(pose.translation().x()),
                                         static_cast<float>(pose.translation().y()),
                                         static_cast<float>(pose.translation().z()), 0.0f);
  cloud.sensor_orientation_ = pose.rotation().cast<float>();
  return WriteViaTempFile(path, [&](const std::string& tmp) -> Status {
    // PCL reports some failures by exception, others by return code; both become Status.
    try {
      // PCL refuses to write empty clouds in binary; an empty ASCII file is still valid PCD.
      const int rc = cloud.empty() ? pcl::io::savePCDFileASCII(tmp, cloud) : pcl::io::savePCDFileBinary(tmp, cloud);
      if (rc != 0) return IoError("cannot write " + path);
    } catch (const std::exception& e) {
      return IoError("cannot write " + path + ": " + e.what());
    }
    return Status::Ok();
  });
}

namespace {

// PCL's reader trusts the header (a file without FIELDS or with fewer bytes than it claims
// crashes it), so the header is checked here first: exactly WriteSweepPcd's fields, counts that
// agree, and for binary data at least the bytes the points need.
Status CheckPcdHeader(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return DataLossError("cannot read PCD file " + path);
  std::map<std::string, std::string> h;
  std::string line;
  for (int n = 0; n < 32 && std::getline(in, line); ++n) {
    if (line.empty() || line[0] == '#') continue;
    const size_t sp = line.find(' ');
    const std::string key = line.substr(0, sp), value = sp == std::string::npos ? "" : line.substr(sp + 1);
    h[key] = value;
    if (key == "DATA") break;
  }
  auto bad = [&](const std::string& why) { return DataLossError("not a v2v sweep PCD file " + path + ": " + why); };
  if (!h.count("DATA")) return bad("no DATA line in the header");
  if (h["FIELDS"] != "x y z intensity t hit" || h["SIZE"] != "4 4 4 4 4 4" || h["TYPE"] != "F F F F F I" ||
      h["COUNT"] != "1 1 1 1 1 1")
    return bad("fields must be x y z intensity t hit (float32 x5, int32)");
  char* end = nullptr;
  const unsigned long long width = std::strtoull(h["WIDTH"].c_str(), &end, 10);
  const unsigned long long height = h.count("HEIGHT") ? std::strtoull(h["HEIGHT"].c_str(), nullptr, 10) : 1;
  const unsigned long long points = std::strtoull(h["POINTS"].c_str(), nullptr, 10);
  if (h["WIDTH"].empty() || width * height != points || points > 50'000'000ull) return bad("WIDTH x HEIGHT must equal POINTS (<= 50 M)");
  const std::string data = h["DATA"];
  if (data != "binary" && data != "ascii") return bad("DATA must be binary or ascii");
  if (data == "binary") {
    const std::streamoff at = in.tellg();
    in.seekg(0, std::ios::end);
    if (at < 0 || static_cast<unsigned long long>(in.tellg() - at) < points * 24) return bad("truncated: fewer bytes than its points");
  }
  return Status::Ok();
}

}  // namespace

StatusOr<LidarSweep> ReadSweepPcd(const std::string& path) {
  V2V_RETURN_IF_ERROR(CheckPcdHeader(path));
  pcl::PointCloud<PcdPoint> cloud;
  try {
    if (pcl::io::loadPCDFile(path, cloud) != 0) return DataLossError("cannot read PCD file " + path);
  } catch (const std::exception& e) {
    return DataLossError("cannot read PCD file " + path + ": " + e.what());
  }
  LidarSweep s;
  s.pose = Se3(cloud.sensor_orientation_.cast<double>(), cloud.sensor_origin_.head<3>().cast<double>());
  for (const PcdPoint& q : cloud) s.points.push_back({q.x, q.y, q.z, q.intensity, q.t, q.hit});
  return s;
}

}  // namespace v2v::sim
