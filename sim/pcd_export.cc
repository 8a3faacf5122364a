#define PCL_NO_PRECOMPILE
#include "sim/pcd_export.h"

#include <pcl/io/pcd_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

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

StatusOr<LidarSweep> ReadSweepPcd(const std::string& path) {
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
