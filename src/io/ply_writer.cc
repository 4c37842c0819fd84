#include "dsavoid/io/ply_writer.h"

#include <charconv>
#include <cstring>
#include <limits>
#include <stdexcept>

#include "dsavoid/io/atomic_file.h"

namespace dsavoid {
namespace {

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
