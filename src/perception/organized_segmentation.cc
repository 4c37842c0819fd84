#include "dsavoid/perception/organized_segmentation.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <exception>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <thread>
#include <utility>

#include <Eigen/Eigenvalues>

#include "dsavoid/core/check.h"
#include "dsavoid/core/timer.h"
#include "dsavoid/geometry/disjoint_sets.h"
#include "dsavoid/perception/convex_hull.h"
#include "dsavoid/perception/envelope_fit.h"
#include "perception/decomposed_object.h"
#include "perception/envelope_fit_inputs.h"
#include "perception/plane_footprint.h"
#include "perception/small_clusters.h"

namespace dsavoid {
namespace {

using internal::OverFootprint;

constexpr double kPi = 3.14159265358979323846;
// Points more than this many distance thresholds off a plane are in front
// of / behind it (as the support test of plane_segmentation.cc).
constexpr double kSideFactor = 3.0;
// The camera-up test of a horizontal plane without plane.up.
constexpr double kCameraUpTiltDeg = 60.0;

// Running least-squares plane of a point set.
struct PlaneMoments {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Matrix3d outer = Eigen::Matrix3d::Zero();
  int count = 0;

  void Add(const Eigen::Vector3d& p) {
    sum += p;
    outer += p * p.transpose();
    ++count;
  }
  void Add(const PlaneMoments& other) {
    sum += other.sum;
    outer += other.outer;
    count += other.count;
  }
  Eigen::Vector3d Centroid() const { return sum / count; }
  // Unit normal (smallest eigenvector of the covariance) and the
  // eigenvalues, ascending.
  Eigen::Vector3d Normal(Eigen::Vector3d* eigenvalues = nullptr) const {
    const Eigen::Vector3d c = Centroid();
    const Eigen::Matrix3d covariance = outer / count - c * c.transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(covariance);
    if (eigenvalues != nullptr) *eigenvalues = solver.eigenvalues();
    return solver.eigenvectors().col(0);
  }
};

// The grid as the passes see it.
struct Grid {
  int rows = 0;
  int cols = 0;
  int block = 1;
  double focal = 0.0;
  double median_range = 0.0;
  std::vector<Eigen::Vector3d> p;  // cell points (NaN: empty)
  std::vector<std::uint8_t> valid;
  std::vector<float> range;  // |p - viewpoint|

  int size() const { return rows * cols; }
};

// f from u = f x / z + cx (and v = f y / z + cy), least squares over a
// sample of the pixels: the pixel map of a depth image is its projection.
double EstimateFocalLength(const PointCloud& cloud) {
  const Eigen::Index n = cloud.size();
  const Eigen::Index step = std::max<Eigen::Index>(1, n / 4096);
  // The columns alone (the rows share f; a joint fit would need two
  // intercepts).
  double sxx = 0, sx = 0, sxu = 0, su = 0, count = 0;
  for (Eigen::Index i = 0; i < n; i += step) {
    const Eigen::Vector3d q = cloud.viewpoint_orientation.conjugate() *
                              (cloud.points.col(i) - cloud.viewpoint_origin);
    if (!(q.z() > 1e-6)) continue;
    const double x = q.x() / q.z();
    const double u = cloud.pixels(1, i);
    sxx += x * x;
    sx += x;
    sxu += x * u;
    su += u;
    count += 1;
  }
  const double denominator = count * sxx - sx * sx;
  const double f =
      count >= 2 && denominator > 0 ? (count * sxu - sx * su) / denominator : 0;
  // A cloud that is not a pinhole projection (or a degenerate one): a
  // Kinect's focal length keeps the grid sizes sensible.
  return std::isfinite(f) && f > 1.0 ? f : 525.0;
}

double Tolerance(const Grid& grid, double range,
                 const ClusteringConfig& clustering) {
  return std::max(clustering.tolerance, 3.0 * grid.block * range / grid.focal);
}

double PlaneThreshold(const Grid& grid, double range,
                      const PerceptionConfig& config) {
  const double d = range - 0.4;
  const double sigma =
      config.organized.axial_noise[0] + config.organized.axial_noise[1] * d * d;
  return std::max(config.plane.distance_threshold, 3.0 * sigma / grid.block);
}

// Step 1.
Grid Decimate(const PointCloud& cloud, const PerceptionConfig& config,
              FilterCounts* counts) {
  const int width = static_cast<int>(cloud.width);
  const int height = static_cast<int>(cloud.height);
  const int n = static_cast<int>(cloud.size());
  const Eigen::Vector3d& o = cloud.viewpoint_origin;
  Grid grid;
  grid.focal = EstimateFocalLength(cloud);
  counts->input = n;

  // Pixel -> point index (after the crop box), and the ranges.
  std::vector<int> index(static_cast<std::size_t>(width) * height, -1);
  std::vector<float> ranges;
  ranges.reserve(static_cast<std::size_t>(n));
  const std::optional<CropBox>& crop = config.filter.crop_box;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d p = cloud.points.col(i);
    if (crop && ((p.array() < crop->min.array()).any() ||
                 (p.array() > crop->max.array()).any())) {
      continue;
    }
    index[static_cast<std::size_t>(cloud.pixels(0, i)) * width +
          cloud.pixels(1, i)] = i;
    ranges.push_back(static_cast<float>((p - o).norm()));
  }
  counts->after_crop = static_cast<int>(ranges.size());
  if (!ranges.empty()) {
    std::nth_element(ranges.begin(), ranges.begin() + ranges.size() / 2,
                     ranges.end());
    grid.median_range = ranges[ranges.size() / 2];
  }

  const OrganizedConfig& oc = config.organized;
  int block = oc.block_size;
  if (block == 0) {
    // Cells no finer than the voxel grid's (lateral), and the axial noise
    // averaged over the b^2 pixels of a block, sigma / b, within the voxel
    // size too (noise), both at the median range.
    const double pixel = grid.median_range / grid.focal;  // m per pixel
    const double voxel = config.filter.voxel_size;
    const double d = grid.median_range - 0.4;
    const double sigma = oc.axial_noise[0] + oc.axial_noise[1] * d * d;
    const double lateral = pixel > 0 ? std::ceil(voxel / pixel) : 1.0;
    const double noise = voxel > 0 ? std::ceil(sigma / voxel) : 1.0;
    block = static_cast<int>(std::clamp(
        std::max(lateral, noise), 1.0, static_cast<double>(oc.max_block_size)));
  }
  grid.block = block;
  grid.rows = height / block;
  grid.cols = width / block;
  const int cells = grid.size();
  grid.p.assign(static_cast<std::size_t>(cells),
                Eigen::Vector3d::Constant(std::nan("")));
  grid.valid.assign(static_cast<std::size_t>(cells), 0);
  grid.range.assign(static_cast<std::size_t>(cells), 0.0f);
  const int min_pixels = std::max(1, block * block / 4);

  {
    std::vector<int> members;
    members.reserve(static_cast<std::size_t>(block) * block);
    for (int r = 0; r < grid.rows; ++r) {
      for (int c = 0; c < grid.cols; ++c) {
        members.clear();
        double nearest = HUGE_VAL;
        for (int dr = 0; dr < block; ++dr) {
          const int* row =
              &index[static_cast<std::size_t>(r * block + dr) * width +
                     static_cast<std::size_t>(c) * block];
          for (int dc = 0; dc < block; ++dc) {
            const int i = row[dc];
            if (i < 0) continue;
            members.push_back(i);
            nearest = std::min(nearest, (cloud.points.col(i) - o).norm());
          }
        }
        if (static_cast<int>(members.size()) < min_pixels) continue;
        // The front-most surface only: a block across a depth edge would
        // otherwise average into a point between the two surfaces.
        const double reach =
            nearest + Tolerance(grid, nearest, config.clustering);
        Eigen::Vector3d sum = Eigen::Vector3d::Zero();
        int count = 0;
        for (int i : members) {
          const Eigen::Vector3d p = cloud.points.col(i);
          if ((p - o).norm() <= reach) {
            sum += p;
            ++count;
          }
        }
        if (count < min_pixels) continue;
        const int k = r * grid.cols + c;
        grid.p[k] = sum / count;
        grid.valid[k] = 1;
        grid.range[k] = static_cast<float>((grid.p[k] - o).norm());
      }
    }
  }
  counts->after_voxel = static_cast<int>(
      std::count(grid.valid.begin(), grid.valid.end(), std::uint8_t{1}));

  // Outliers: cells with no 4-neighbour within the depth tolerance.
  std::vector<std::uint8_t> keep(grid.valid);
  for (int r = 0; r < grid.rows; ++r) {
    for (int c = 0; c < grid.cols; ++c) {
      const int k = r * grid.cols + c;
      if (!grid.valid[k]) continue;
      const double tolerance =
          Tolerance(grid, grid.range[k], config.clustering);
      bool connected = false;
      const int neighbours[4][2] = {{0, 1}, {0, -1}, {1, 0}, {-1, 0}};
      for (const auto& d : neighbours) {
        const int rr = r + d[0];
        const int cc = c + d[1];
        if (rr < 0 || cc < 0 || rr >= grid.rows || cc >= grid.cols) continue;
        const int j = rr * grid.cols + cc;
        if (grid.valid[j] && (grid.p[j] - grid.p[k]).norm() < tolerance) {
          connected = true;
          break;
        }
      }
      if (!connected) keep[k] = 0;
    }
  }
  grid.valid = std::move(keep);
  counts->after_outliers = static_cast<int>(
      std::count(grid.valid.begin(), grid.valid.end(), std::uint8_t{1}));
  return grid;
}

// Step 2: window-mean gradients from integral images.
std::vector<Eigen::Vector3d> GridNormals(const Grid& grid,
                                         const PerceptionConfig& config,
                                         const Eigen::Vector3d& viewpoint_C) {
  const int rows = grid.rows;
  const int cols = grid.cols;
  const int stride = cols + 1;
  // sums[(r) * stride + c] = sum over cells [0, r) x [0, c): x, y, z, count.
  std::vector<Eigen::Vector4d> sums(static_cast<std::size_t>(rows + 1) * stride,
                                    Eigen::Vector4d::Zero());
  for (int r = 0; r < rows; ++r) {
    Eigen::Vector4d row_sum = Eigen::Vector4d::Zero();
    for (int c = 0; c < cols; ++c) {
      const int k = r * cols + c;
      if (grid.valid[k])
        row_sum +=
            Eigen::Vector4d(grid.p[k].x(), grid.p[k].y(), grid.p[k].z(), 1.0);
      sums[(r + 1) * stride + c + 1] = sums[r * stride + c + 1] + row_sum;
    }
  }
  const double cell = grid.block * grid.median_range / grid.focal;
  const int h =
      std::max(1, static_cast<int>(std::lround(config.organized.normal_window /
                                               std::max(cell, 1e-9))));
  // Mean of the valid cells in the window of half size h at (r, c); false
  // if the window is off the grid or has fewer than a quarter valid.
  const auto mean = [&](int r, int c, Eigen::Vector3d* m) {
    if (r - h < 0 || c - h < 0 || r + h >= rows || c + h >= cols) return false;
    const int r0 = r - h, r1 = r + h + 1, c0 = c - h, c1 = c + h + 1;
    const Eigen::Vector4d s = sums[r1 * stride + c1] - sums[r0 * stride + c1] -
                              sums[r1 * stride + c0] + sums[r0 * stride + c0];
    const double side = 2 * h + 1;
    if (s[3] < 0.25 * side * side) return false;
    *m = s.head<3>() / s[3];
    return true;
  };
  std::vector<Eigen::Vector3d> normals(static_cast<std::size_t>(grid.size()),
                                       Eigen::Vector3d::Zero());
  {
    for (int r = 0; r < rows; ++r) {
      for (int c = 0; c < cols; ++c) {
        const int k = r * cols + c;
        if (!grid.valid[k]) continue;
        Eigen::Vector3d right, left, down, up;
        if (!mean(r, c + h, &right) || !mean(r, c - h, &left) ||
            !mean(r + h, c, &down) || !mean(r - h, c, &up)) {
          continue;
        }
        Eigen::Vector3d n = (right - left).cross(down - up);
        const double norm = n.norm();
        if (!(norm > 0)) continue;
        n /= norm;
        if (n.dot(viewpoint_C - grid.p[k]) < 0) n = -n;
        normals[k] = n;
      }
    }
  }
  return normals;
}

// The footprint and frame of a plane through `cells` with normal `normal`
// (unit, towards the sensor) through `centroid`.
SupportingPlane MakePlane(const Grid& grid, const std::vector<int>& cells,
                          const Eigen::Vector3d& normal,
                          const Eigen::Vector3d& centroid) {
  SupportingPlane plane;
  plane.normal_C = normal;
  plane.offset = -normal.dot(centroid);
  static_assert(sizeof(Eigen::Vector3d) == 3 * sizeof(double),
                "grid points are packed columns");
  const Eigen::Map<const Eigen::Matrix3Xd> points(grid.p.data()->data(), 3,
                                                  grid.size());
  internal::SetPlaneFootprint(points, cells, centroid, &plane);
  return plane;
}

// A plane region under construction.
struct Region {
  std::vector<int> cells;
  PlaneMoments moments;
};

Eigen::Vector3d TowardsSensor(Eigen::Vector3d normal,
                              const Eigen::Vector3d& centroid,
                              const Eigen::Vector3d& viewpoint_C) {
  if (normal.dot(viewpoint_C - centroid) < 0) normal = -normal;
  return normal;
}

// Step 3. `label` gets the plane index of each cell (-1: none).
std::vector<OrganizedPlane> GrowPlanes(
    const Grid& grid, const std::vector<Eigen::Vector3d>& normals,
    const PerceptionConfig& config, const Eigen::Vector3d& viewpoint_C,
    const Eigen::Vector3d& up_C, double cos_up, std::vector<int>* label) {
  const int rows = grid.rows;
  const int cols = grid.cols;
  const int cells = grid.size();
  const double cos_angle =
      std::cos(config.organized.normal_angle_deg * kPi / 180.0);
  const auto has_normal = [&](int k) {
    return grid.valid[k] && normals[k].squaredNorm() > 0;
  };
  const auto neighbour = [&](int k, int d) {
    const int r = k / cols;
    const int c = k % cols;
    switch (d) {
      case 0:
        return c + 1 < cols ? k + 1 : -1;
      case 1:
        return c > 0 ? k - 1 : -1;
      case 2:
        return r + 1 < rows ? k + cols : -1;
      default:
        return r > 0 ? k - cols : -1;
    }
  };

  std::vector<int> region_of(static_cast<std::size_t>(cells), -1);
  std::vector<std::uint8_t> visited(static_cast<std::size_t>(cells), 0);
  std::vector<Region> regions;
  std::vector<int> queue;
  const double pixels_per_cell = static_cast<double>(grid.block) * grid.block;
  for (int seed = 0; seed < cells; ++seed) {
    if (visited[seed] || !has_normal(seed)) continue;
    // A seed on a flat patch: its 4 neighbours agree with its normal.
    bool flat = true;
    for (int d = 0; d < 4 && flat; ++d) {
      const int j = neighbour(seed, d);
      flat = j >= 0 && has_normal(j) && !visited[j] &&
             normals[j].dot(normals[seed]) > cos_angle;
    }
    if (!flat) continue;
    Region region;
    Eigen::Vector3d normal = normals[seed];
    double offset = -normal.dot(grid.p[seed]);
    int next_refit = 16;
    queue.assign(1, seed);
    visited[seed] = 1;
    for (std::size_t head = 0; head < queue.size(); ++head) {
      const int k = queue[head];
      region.cells.push_back(k);
      region.moments.Add(grid.p[k]);
      if (region.moments.count >= next_refit) {
        const Eigen::Vector3d centroid = region.moments.Centroid();
        normal = TowardsSensor(region.moments.Normal(), centroid, viewpoint_C);
        offset = -normal.dot(centroid);
        next_refit *= 2;
      }
      for (int d = 0; d < 4; ++d) {
        const int j = neighbour(k, d);
        if (j < 0 || visited[j] || !has_normal(j)) continue;
        if (normals[j].dot(normal) <= cos_angle) continue;
        const double h = normal.dot(grid.p[j]) + offset;
        if (std::abs(h) > PlaneThreshold(grid, grid.range[j], config)) continue;
        visited[j] = 1;
        queue.push_back(j);
      }
    }
    if (region.cells.size() * pixels_per_cell <
        static_cast<double>(config.plane.min_inliers)) {
      // Too small to be a plane: its cells stay object cells (letting them
      // seed again would regrow the same region from each of them).
      continue;
    }
    regions.push_back(std::move(region));
  }

  // Large regions become planes; coplanar ones merge.
  struct Candidate {
    PlaneMoments moments;
    std::vector<int> cells;
    Eigen::Vector3d normal;
    double offset;
    double threshold;
  };
  std::vector<Candidate> planes;
  std::sort(regions.begin(), regions.end(),
            [](const Region& a, const Region& b) {
              return a.cells.size() > b.cells.size();
            });
  for (Region& region : regions) {
    const Eigen::Vector3d centroid = region.moments.Centroid();
    const Eigen::Vector3d normal =
        TowardsSensor(region.moments.Normal(), centroid, viewpoint_C);
    const double offset = -normal.dot(centroid);
    const double threshold =
        PlaneThreshold(grid, (centroid - viewpoint_C).norm(), config);
    bool merged = false;
    for (Candidate& plane : planes) {
      if (plane.normal.dot(normal) > cos_angle &&
          std::abs(plane.normal.dot(centroid) + plane.offset) <
              2.0 * std::max(threshold, plane.threshold)) {
        plane.moments.Add(region.moments);
        plane.cells.insert(plane.cells.end(), region.cells.begin(),
                           region.cells.end());
        merged = true;
        break;
      }
    }
    if (merged) continue;
    const SupportingPlane footprint =
        MakePlane(grid, region.cells, normal, centroid);
    if (2.0 * footprint.half_extents.minCoeff() <
        config.organized.min_plane_extent) {
      continue;
    }
    planes.push_back(
        {region.moments, std::move(region.cells), normal, offset, threshold});
  }

  // Refit, then grow by distance alone into adjacent cells.
  label->assign(static_cast<std::size_t>(cells), -1);
  for (std::size_t q = 0; q < planes.size(); ++q) {
    Candidate& plane = planes[q];
    const Eigen::Vector3d centroid = plane.moments.Centroid();
    plane.normal = TowardsSensor(plane.moments.Normal(), centroid, viewpoint_C);
    plane.offset = -plane.normal.dot(centroid);
    for (int k : plane.cells) (*label)[k] = static_cast<int>(q);
  }
  for (std::size_t q = 0; q < planes.size(); ++q) {
    Candidate& plane = planes[q];
    queue = plane.cells;
    for (std::size_t head = 0; head < queue.size(); ++head) {
      const int k = queue[head];
      for (int d = 0; d < 4; ++d) {
        const int j = neighbour(k, d);
        if (j < 0 || !grid.valid[j] || (*label)[j] >= 0) continue;
        const double h = plane.normal.dot(grid.p[j]) + plane.offset;
        if (std::abs(h) > PlaneThreshold(grid, grid.range[j], config)) continue;
        if ((grid.p[j] - grid.p[k]).norm() >
            Tolerance(grid, grid.range[j], config.clustering)) {
          continue;
        }
        (*label)[j] = static_cast<int>(q);
        queue.push_back(j);
      }
    }
    plane.cells = queue;
  }

  std::vector<OrganizedPlane> result;
  result.reserve(planes.size());
  for (Candidate& plane : planes) {
    std::sort(plane.cells.begin(), plane.cells.end());
    OrganizedPlane out;
    PlaneMoments moments;
    for (int k : plane.cells) moments.Add(grid.p[k]);
    const Eigen::Vector3d centroid = moments.Centroid();
    const Eigen::Vector3d normal =
        TowardsSensor(moments.Normal(), centroid, viewpoint_C);
    out.plane = MakePlane(grid, plane.cells, normal, centroid);
    out.inliers = std::move(plane.cells);
    out.horizontal = std::abs(normal.dot(up_C)) >= cos_up;
    result.push_back(std::move(out));
  }
  return result;
}

// The camera's up direction in C, and the cosine of the largest tilt of a
// horizontal plane from it.
Eigen::Vector3d UpDirection(const PointCloud& cloud, const PlaneConfig& plane,
                            double* cos_up) {
  if (plane.up) {
    *cos_up = std::cos(plane.max_tilt_deg * kPi / 180.0);
    return plane.up->normalized();
  }
  *cos_up = std::cos(kCameraUpTiltDeg * kPi / 180.0);
  return cloud.viewpoint_orientation * Eigen::Vector3d(0, -1, 0);
}

void CheckOrganized(const PointCloud& cloud) {
  DSAVOID_THROW_UNLESS(
      cloud.organized && cloud.width >= 1 && cloud.height >= 2 &&
          cloud.width * cloud.height <= (std::int64_t{1} << 31) - 1,
      cloud.width, cloud.height);
  DSAVOID_THROW_UNLESS(cloud.pixels.cols() == cloud.size(), cloud.pixels.cols(),
                       cloud.size());
  for (Eigen::Index i = 0; i < cloud.size(); ++i) {
    const int row = cloud.pixels(0, i);
    const int col = cloud.pixels(1, i);
    if (row < 0 || col < 0 || row >= cloud.height || col >= cloud.width) {
      throw std::invalid_argument(
          "SegmentOrganized: pixel (" + std::to_string(row) + ", " +
          std::to_string(col) + ") of point " + std::to_string(i) +
          " is outside the " + std::to_string(cloud.width) + " x " +
          std::to_string(cloud.height) + " grid");
    }
  }
  if (!cloud.points.allFinite() || !cloud.viewpoint_origin.allFinite()) {
    throw std::invalid_argument(
        "SegmentOrganized: a point or the viewpoint is not finite");
  }
}

// Steps 1-4 with the grid kept (the pipeline needs its cells).
struct Segmented {
  OrganizedSegmentation result;
  std::vector<int> cell_index;  // grid cell -> index into points_C, or -1
  Grid grid;
};

Segmented Segment(const PointCloud& cloud, const PerceptionConfig& config) {
  const Timer timer;
  std::string why;
  if (!config.IsValid(&why)) {
    throw std::invalid_argument("SegmentOrganized: invalid config: " + why);
  }
  CheckOrganized(cloud);
  Segmented out;
  OrganizedSegmentation& result = out.result;
  const Eigen::Vector3d viewpoint_C = cloud.viewpoint_origin;

  Timer stage;
  out.grid = Decimate(cloud, config, &result.counts);
  const Grid& grid = out.grid;
  result.block_size = grid.block;
  result.grid_width = grid.cols;
  result.grid_height = grid.rows;
  result.focal_length = grid.focal;
  result.median_range = grid.median_range;
  out.cell_index.assign(static_cast<std::size_t>(grid.size()), -1);
  result.points_C.resize(3, result.counts.after_outliers);
  int m = 0;
  for (int k = 0; k < grid.size(); ++k) {
    if (!grid.valid[k]) continue;
    out.cell_index[k] = m;
    result.points_C.col(m++) = grid.p[k];
  }
  result.timing.decimate_ms = stage.ElapsedMs();

  stage = Timer();
  std::vector<int> plane_label(static_cast<std::size_t>(grid.size()), -1);
  if (config.plane.enabled) {
    const std::vector<Eigen::Vector3d> normals =
        GridNormals(grid, config, viewpoint_C);
    result.timing.normals_ms = stage.ElapsedMs();
    stage = Timer();
    double cos_up = 0.0;
    const Eigen::Vector3d up_C = UpDirection(cloud, config.plane, &cos_up);
    result.planes = GrowPlanes(grid, normals, config, viewpoint_C, up_C, cos_up,
                               &plane_label);
    // Grid cells -> indices into points_C (both in row-major order).
    for (OrganizedPlane& plane : result.planes) {
      for (int& k : plane.inliers) k = out.cell_index[k];
    }
  }
  result.timing.planes_ms = stage.ElapsedMs();

  // Step 4: components of the other cells.
  stage = Timer();
  const int rows = grid.rows;
  const int cols = grid.cols;
  DisjointSets sets(grid.size());
  const auto free_cell = [&](int k) {
    return grid.valid[k] && plane_label[k] < 0;
  };
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const int k = r * cols + c;
      if (!free_cell(k)) continue;
      const double tolerance =
          Tolerance(grid, grid.range[k], config.clustering);
      if (c + 1 < cols && free_cell(k + 1) &&
          (grid.p[k + 1] - grid.p[k]).norm() < tolerance) {
        sets.JoinUnderSmallerRoot(k, k + 1);
      }
      if (r + 1 < rows && free_cell(k + cols) &&
          (grid.p[k + cols] - grid.p[k]).norm() < tolerance) {
        sets.JoinUnderSmallerRoot(k, k + cols);
      }
    }
  }
  std::vector<std::vector<int>> components;
  {
    std::vector<int> component_of(static_cast<std::size_t>(grid.size()), -1);
    for (int k = 0; k < grid.size(); ++k) {
      if (!free_cell(k)) continue;
      const int root = sets.Find(k);
      if (component_of[root] < 0) {
        component_of[root] = static_cast<int>(components.size());
        components.emplace_back();
      }
      components[component_of[root]].push_back(out.cell_index[k]);
    }
  }
  ClusteringResult& objects = result.objects;
  objects.num_components = static_cast<int>(components.size());
  const ClusteringConfig& cc = config.clustering;
  const PlaneConfig& pc = config.plane;
  std::vector<std::vector<int>> kept;
  for (std::vector<int>& component : components) {
    const int size = static_cast<int>(component.size());
    if (size < cc.min_points) {
      ++objects.small_clusters;
      objects.small_points += size;
      objects.small_components.push_back(component);
      continue;
    }
    if (size > cc.max_points) {
      ++objects.large_clusters;
      objects.large_points += size;
      continue;
    }
    // A strip within a plane's slab (a table top's visible edge) joins it.
    bool absorbed = false;
    for (OrganizedPlane& plane : result.planes) {
      bool inside = true;
      for (int i : component) {
        const Eigen::Vector3d p = result.points_C.col(i);
        const double h = plane.plane.Height(p);
        if (h < -pc.envelope.thickness ||
            h > kSideFactor * pc.distance_threshold ||
            !OverFootprint(plane.plane, p, pc.footprint_margin)) {
          inside = false;
          break;
        }
      }
      if (inside) {
        plane.inliers.insert(plane.inliers.end(), component.begin(),
                             component.end());
        std::sort(plane.inliers.begin(), plane.inliers.end());
        plane.plane.num_inliers = static_cast<int>(plane.inliers.size());
        absorbed = true;
        break;
      }
    }
    if (absorbed) continue;
    // plane.objects, on the centroid: never behind a plane over its
    // footprint; with above_footprint also over the footprint of a
    // horizontal plane (if there is one) and in front of it.
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (int i : component) centroid += result.points_C.col(i);
    centroid /= size;
    const double side = kSideFactor * pc.distance_threshold;
    bool keep = true;
    bool any_horizontal = false;
    bool over_horizontal = false;
    for (const OrganizedPlane& plane : result.planes) {
      const double h = plane.plane.Height(centroid);
      const bool over =
          OverFootprint(plane.plane, centroid, pc.footprint_margin);
      if (plane.horizontal) {
        any_horizontal = true;
        over_horizontal = over_horizontal || (over && h > 0);
      }
      if (h < -side &&
          (pc.objects == ObjectRegion::kAbove ||
           (pc.objects == ObjectRegion::kAboveFootprint && over))) {
        keep = false;
      }
    }
    if (pc.objects == ObjectRegion::kAboveFootprint && any_horizontal &&
        !over_horizontal) {
      keep = false;
    }
    if (!keep) {
      result.outside_points += size;
      continue;
    }
    kept.push_back(std::move(component));
  }
  std::stable_sort(kept.begin(), kept.end(),
                   [](const std::vector<int>& a, const std::vector<int>& b) {
                     return a.size() > b.size();
                   });
  for (std::size_t k = 0; k < kept.size(); ++k) {
    if (static_cast<int>(k) >= cc.max_clusters) {
      ++objects.extra_clusters;
      objects.extra_points += static_cast<int>(kept[k].size());
    } else {
      objects.clusters.push_back(std::move(kept[k]));
    }
  }
  std::stable_sort(result.planes.begin(), result.planes.end(),
                   [](const OrganizedPlane& a, const OrganizedPlane& b) {
                     return a.inliers.size() > b.inliers.size();
                   });
  result.timing.objects_ms = stage.ElapsedMs();
  objects.time_ms = result.timing.objects_ms;
  result.timing.total_ms = timer.ElapsedMs();
  return out;
}

Eigen::Matrix3Xd Gather(const Eigen::Matrix3Xd& points,
                        const std::vector<int>& indices) {
  return points(Eigen::all, indices);
}

}  // namespace

Eigen::Matrix3Xd EnvelopeFitPoints(const Eigen::Matrix3Xd& cluster_C) {
  const Eigen::Index n = cluster_C.cols();
  if (n <= kEnvelopeFitPoints) return cluster_C;
  const ConvexHull hull = ComputeConvexHull(cluster_C);
  if (!hull.ok()) return cluster_C;
  const Eigen::Index vertices = hull.vertices_C.cols();
  const Eigen::Index wanted = std::max<Eigen::Index>(
      kEnvelopeFitPoints - vertices, kEnvelopeFitPoints / 2);
  const Eigen::Index stride = std::max<Eigen::Index>(1, n / wanted);
  Eigen::Matrix3Xd out(3, vertices + (n + stride - 1) / stride);
  out.leftCols(vertices) = hull.vertices_C;
  Eigen::Index m = vertices;
  for (Eigen::Index i = 0; i < n; i += stride) out.col(m++) = cluster_C.col(i);
  return out;
}

OrganizedSegmentation SegmentOrganized(const PointCloud& cloud,
                                       const PerceptionConfig& config) {
  return Segment(cloud, config).result;
}

PerceptionResult RunOrganizedPerception(const PointCloud& cloud,
                                        const PerceptionConfig& config) {
  return internal::RunOrganizedPerception(cloud, config, nullptr);
}

namespace internal {

PerceptionResult RunOrganizedPerception(const PointCloud& cloud,
                                        const PerceptionConfig& config,
                                        std::vector<EnvelopeFitInput>* inputs) {
  const Timer timer;
  Segmented segmented = Segment(cloud, config);
  OrganizedSegmentation& seg = segmented.result;
  PerceptionResult result;
  result.path = SegmentationPath::kOrganized;
  result.block_size = seg.block_size;
  result.counts.input = static_cast<int>(cloud.size());
  result.counts.filter = seg.counts;
  result.timing.filter_ms = seg.timing.decimate_ms;
  result.filtered_points_C = std::move(seg.points_C);
  const Eigen::Matrix3Xd& points = result.filtered_points_C;
  result.labels.assign(static_cast<std::size_t>(points.cols()),
                       kLabelUnassigned);

  // Planes: the largest horizontal one is the support ("table"), the rest
  // are slabs as thin as their inliers' spread.
  const Timer plane_timer;
  int support = -1;
  for (std::size_t q = 0; q < seg.planes.size() && support < 0; ++q) {
    if (seg.planes[q].horizontal) support = static_cast<int>(q);
  }
  PlaneConfig slab = config.plane;
  slab.envelope.thickness = std::numeric_limits<double>::min();
  std::vector<int> support_planes;  // indices into seg.planes
  for (std::size_t q = 0; q < seg.planes.size(); ++q) {
    const OrganizedPlane& plane = seg.planes[q];
    const bool is_support = static_cast<int>(q) == support;
    PerceivedPlane perceived{
        plane.plane,
        MakePlaneEnvelope(plane.plane, Gather(points, plane.inliers),
                          is_support ? config.plane : slab)};
    if (is_support) {
      result.plane = std::move(perceived);
    } else {
      result.other_planes.push_back(std::move(perceived));
    }
    if (plane.horizontal) support_planes.push_back(static_cast<int>(q));
    for (int i : plane.inliers) result.labels[i] = kLabelPlane;
    result.counts.plane_inliers += static_cast<int>(plane.inliers.size());
  }
  if (!config.plane.enabled) {
    result.plane_status = PlaneStatus::kDisabled;
    result.plane_message = "disabled";
  } else if (result.plane) {
    result.plane_status = PlaneStatus::kFound;
  } else if (!seg.planes.empty()) {
    result.plane_status = PlaneStatus::kTilted;
    result.plane_message = std::to_string(seg.planes.size()) +
                           " planes on the grid, none horizontal";
  } else {
    result.plane_status = PlaneStatus::kTooFewInliers;
    result.plane_message =
        "no plane region of at least plane.min_inliers "
        "pixels and organized.min_plane_extent";
  }
  result.timing.plane_ms =
      seg.timing.normals_ms + seg.timing.planes_ms + plane_timer.ElapsedMs();
  result.counts.object_points = result.counts.filter.after_outliers -
                                result.counts.plane_inliers -
                                seg.outside_points;
  result.timing.cluster_ms = seg.timing.objects_ms;

  // Envelopes, on organized.threads threads.
  const Timer fit_timer;
  const std::vector<std::vector<int>>& clusters = seg.objects.clusters;
  const int count = static_cast<int>(clusters.size());
  result.objects.resize(static_cast<std::size_t>(count));
  std::vector<EnvelopeOptions> options(static_cast<std::size_t>(count),
                                       config.fit.envelope);
  for (int k = 0; k < count; ++k) {
    PerceivedObject& object = result.objects[k];
    object.id = k;
    object.points_C = Gather(points, clusters[k]);
    for (int i : clusters[k]) result.labels[i] = k;
    result.counts.clustered_points += static_cast<int>(clusters[k].size());
    // Support: the highest horizontal plane under the object.
    const Eigen::Vector3d centroid = object.points_C.rowwise().mean();
    PartialViewOptions& view = options[k].partial_view;
    view.viewpoint_C = cloud.viewpoint_origin;
    double best = HUGE_VAL;
    view.extend_to_support_plane = false;
    if (config.fit.envelope.partial_view.extend_to_support_plane) {
      for (int q : support_planes) {
        const SupportingPlane& plane = seg.planes[q].plane;
        const double h = plane.Height(centroid);
        if (h > 0 && h < best &&
            OverFootprint(plane, centroid, config.plane.footprint_margin)) {
          best = h;
          view.support_plane_C << plane.normal_C, plane.offset;
          view.extend_to_support_plane = true;
        }
      }
    }
  }
  if (inputs != nullptr) {
    for (int k = 0; k < count; ++k) {
      inputs->push_back(
          {EnvelopeFitPoints(result.objects[k].points_C), options[k]});
    }
  }
  std::atomic<int> next{0};
  std::vector<std::exception_ptr> errors(static_cast<std::size_t>(count));
  const auto work = [&]() {
    if (!config.fit.envelopes) return;  // the caller fits (FitConfig)
    for (int k = next++; k < count; k = next++) {
      try {
        PerceivedObject& object = result.objects[k];
        if (config.fit.decomposition.max_parts > 1) {
          // The parts need all the points (each part's envelope contains
          // its own points only).
          AttachDecomposition(config.fit.decomposition, options[k], &object);
        } else {
          object.envelope =
              FitEnvelope(EnvelopeFitPoints(object.points_C), options[k]);
        }
        Obstacle<Eigen::Dynamic> obstacle =
            ConvertObstacle<Eigen::Dynamic>(object.envelope.MakeObstacle());
        obstacle.set_name("object" + std::to_string(k));
        object.obstacle = std::move(obstacle);
        NamePartObstacles(&object);
      } catch (...) {
        errors[k] = std::current_exception();
      }
    }
  };
  {
    std::vector<std::thread> pool;
    const int threads =
        config.fit.envelopes ? std::min(config.organized.threads, count) : 1;
    for (int t = 1; t < threads; ++t) pool.emplace_back(work);
    work();
    for (std::thread& thread : pool) thread.join();
  }
  for (const std::exception_ptr& error : errors) {
    if (error) std::rethrow_exception(error);
  }
  // Small components: reported, and enclosed unless noise (as on the
  // unorganized path).
  AppendSmallClusters(points, seg.objects.small_components, config,
                      cloud.viewpoint_origin, &result);
  result.timing.fit_ms = fit_timer.ElapsedMs();
  seg.objects.clusters.clear();
  seg.objects.small_components.clear();
  result.clustering = std::move(seg.objects);
  result.timing.segment_ms = result.timing.plane_ms + result.timing.cluster_ms;
  result.timing.total_ms = timer.ElapsedMs();
  return result;
}

}  // namespace internal
}  // namespace dsavoid
