#include "dsavoid/io/ply_writer.h"

#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

#include "dsavoid/io/atomic_file.h"

namespace dsavoid {
namespace {

constexpr double kPi = 3.14159265358979323846;

void AppendFloat(float value, std::string* out) {
  char buffer[32];
  const std::to_chars_result r =
      std::to_chars(buffer, buffer + sizeof(buffer), value);
  out->append(buffer, r.ptr);
}

template <typename T>
void AppendLittleEndian(T value, std::string* out) {
  static_assert(std::is_trivially_copyable<T>::value, "raw bytes");
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__
  for (std::size_t i = 0; i < sizeof(T) / 2; ++i) {
    std::swap(bytes[i], bytes[sizeof(T) - 1 - i]);
  }
#endif
  out->append(bytes, sizeof(T));
}

void AppendVertex(const Eigen::Vector3d& p, const std::uint8_t* rgb,
                  PlyFormat format, std::string* out) {
  if (!p.allFinite() ||
      p.cwiseAbs().maxCoeff() > std::numeric_limits<float>::max()) {
    throw std::invalid_argument(
        "FormatPly: a vertex or point is not finite as a float");
  }
  if (format == PlyFormat::kAscii) {
    for (int i = 0; i < 3; ++i) {
      AppendFloat(static_cast<float>(p[i]), out);
      out->push_back(' ');
    }
    *out += std::to_string(rgb[0]) + ' ' + std::to_string(rgb[1]) + ' ' +
            std::to_string(rgb[2]) + '\n';
  } else {
    for (int i = 0; i < 3; ++i) {
      AppendLittleEndian(static_cast<float>(p[i]), out);
    }
    out->append(reinterpret_cast<const char*>(rgb), 3);
  }
}

}  // namespace

Mesh SurfaceMesh(const Obstacle<Eigen::Dynamic>& obstacle, int rings,
                 int segments) {
  if (obstacle.dimension() != 3) {
    throw std::invalid_argument("SurfaceMesh: needs a 3-D obstacle, got " +
                                std::to_string(obstacle.dimension()) + "-D");
  }
  if (rings < 2 || segments < 3) {
    throw std::invalid_argument(
        "SurfaceMesh: needs rings >= 2 and segments >= 3, got rings = " +
        std::to_string(rings) + ", segments = " + std::to_string(segments));
  }
  const Eigen::Vector3d c = obstacle.center();
  const Eigen::Matrix3d R = obstacle.rotation();
  const Shape& shape = obstacle.shape();
  const int inner = rings - 1;  // latitude circles
  Mesh mesh;
  mesh.vertices.resize(3, inner * segments + 2);
  const auto vertex = [&](const Eigen::Vector3d& u) -> Eigen::Vector3d {
    const Eigen::Vector3d p_O = shape.SurfacePoint(u);
    return c + R * p_O;
  };
  // Vertex 0: north pole (+z), 1 .. inner * segments: rings from north to
  // south, last: south pole.
  mesh.vertices.col(0) = vertex(Eigen::Vector3d::UnitZ());
  for (int k = 0; k < inner; ++k) {
    const double theta = kPi * (k + 1) / rings;
    for (int j = 0; j < segments; ++j) {
      const double phi = 2.0 * kPi * j / segments;
      const Eigen::Vector3d u(std::sin(theta) * std::cos(phi),
                              std::sin(theta) * std::sin(phi), std::cos(theta));
      mesh.vertices.col(1 + k * segments + j) = vertex(u);
    }
  }
  const int south = inner * segments + 1;
  mesh.vertices.col(south) = vertex(-Eigen::Vector3d::UnitZ());

  mesh.triangles.resize(3, 2 * inner * segments);
  int t = 0;
  const auto at = [&](int k, int j) { return 1 + k * segments + j % segments; };
  // Seen from outside, phi grows counter-clockwise around +z; going south
  // along a meridian and then east is counter-clockwise on the surface.
  for (int j = 0; j < segments; ++j) {
    mesh.triangles.col(t++) = Eigen::Vector3i(0, at(0, j), at(0, j + 1));
  }
  for (int k = 0; k + 1 < inner; ++k) {
    for (int j = 0; j < segments; ++j) {
      mesh.triangles.col(t++) =
          Eigen::Vector3i(at(k, j), at(k + 1, j), at(k + 1, j + 1));
      mesh.triangles.col(t++) =
          Eigen::Vector3i(at(k, j), at(k + 1, j + 1), at(k, j + 1));
    }
  }
  for (int j = 0; j < segments; ++j) {
    mesh.triangles.col(t++) =
        Eigen::Vector3i(south, at(inner - 1, j + 1), at(inner - 1, j));
  }
  return mesh;
}

std::string FormatPly(const std::vector<ColouredMesh>& meshes,
                      const ColouredPoints& points, PlyFormat format) {
  const Eigen::Index num_points = points.points.cols();
  if (points.rgb.cols() != 0 && points.rgb.cols() != num_points) {
    throw std::invalid_argument("FormatPly: point colours must have 0 or " +
                                std::to_string(num_points) + " columns, got " +
                                std::to_string(points.rgb.cols()));
  }
  std::int64_t num_vertices = num_points;
  std::int64_t num_faces = 0;
  for (const ColouredMesh& m : meshes) {
    num_vertices += m.mesh.vertices.cols();
    num_faces += m.mesh.triangles.cols();
  }
  if (num_vertices > std::numeric_limits<std::int32_t>::max()) {
    throw std::invalid_argument("FormatPly: more than 2^31 - 1 vertices");
  }
  std::string out;
  out += "ply\n";
  out += format == PlyFormat::kAscii ? "format ascii 1.0\n"
                                     : "format binary_little_endian 1.0\n";
  out += "comment dsavoid envelopes: " + std::to_string(meshes.size()) +
         " meshes, " + std::to_string(num_points) + " points\n";
  out += "element vertex " + std::to_string(num_vertices) + "\n";
  out += "property float x\nproperty float y\nproperty float z\n";
  out += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  out += "element face " + std::to_string(num_faces) + "\n";
  out += "property list uchar int vertex_indices\n";
  out += "end_header\n";
  out.reserve(out.size() + static_cast<std::size_t>(num_vertices) * 16 +
              static_cast<std::size_t>(num_faces) * 13);

  for (const ColouredMesh& m : meshes) {
    for (Eigen::Index i = 0; i < m.mesh.vertices.cols(); ++i) {
      AppendVertex(m.mesh.vertices.col(i), m.rgb, format, &out);
    }
  }
  const std::uint8_t grey[3] = {128, 128, 128};
  for (Eigen::Index i = 0; i < num_points; ++i) {
    const std::uint8_t* rgb =
        points.rgb.cols() == 0 ? grey : points.rgb.col(i).data();
    AppendVertex(points.points.col(i), rgb, format, &out);
  }
  std::int32_t base = 0;
  for (const ColouredMesh& m : meshes) {
    const Eigen::Index nv = m.mesh.vertices.cols();
    for (Eigen::Index f = 0; f < m.mesh.triangles.cols(); ++f) {
      const Eigen::Vector3i tri = m.mesh.triangles.col(f);
      if ((tri.array() < 0).any() || (tri.array() >= nv).any()) {
        throw std::invalid_argument("FormatPly: triangle " + std::to_string(f) +
                                    " has a vertex index outside [0, " +
                                    std::to_string(nv) + ")");
      }
      if (format == PlyFormat::kAscii) {
        out += "3 " + std::to_string(base + tri[0]) + ' ' +
               std::to_string(base + tri[1]) + ' ' +
               std::to_string(base + tri[2]) + '\n';
      } else {
        out.push_back(3);
        for (int i = 0; i < 3; ++i) {
          AppendLittleEndian(static_cast<std::int32_t>(base + tri[i]), &out);
        }
      }
    }
    base += static_cast<std::int32_t>(nv);
  }
  return out;
}

void WritePly(const std::string& path, const std::vector<ColouredMesh>& meshes,
              const ColouredPoints& points, PlyFormat format) {
  WriteFileAtomically(path, FormatPly(meshes, points, format));
}

}  // namespace dsavoid
