#include "dsavoid/io/point_cloud.h"

#include <string>

#include "dsavoid/io/pcd_reader.h"
#include "dsavoid/io/ply_reader.h"
#include "io/cloud_parse_util.h"

namespace dsavoid {

bool CloudReadOptions::IsValid(std::string* why) const {
  if (max_points < 0) {
    if (why != nullptr) {
      *why = "max_points must be >= 0, got " + std::to_string(max_points);
    }
    return false;
  }
  return true;
}

PointCloud ReadPointCloud(const std::string& path,
                          const CloudReadOptions& options) {
  const std::string ext = cloud_io::LowerExtension(path);
  if (ext == ".pcd") return ReadPcd(path, options);
  if (ext == ".ply") return ReadPly(path, options);
  throw CloudError(path, kWholeFile, "a .pcd or .ply point cloud file",
                   cloud_io::DescribeExtension(path, ext));
}

}  // namespace dsavoid
