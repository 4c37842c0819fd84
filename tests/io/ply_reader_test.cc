#include "dsavoid/io/ply_reader.h"

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "cloud_test_util.h"

namespace dsavoid {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;
using testing::TempDir;
using testing_util::Put;
using testing_util::PutBigEndian;

const char kAsciiCube[] =
    "ply\n"
    "format ascii 1.0\n"
    "comment a unit square and a triangle\n"
    "element vertex 5\n"
    "property float x\n"
    "property float y\n"
    "property double z\n"
    "property uchar red\n"
    "property uchar green\n"
    "property uchar blue\n"
    "element face 2\n"
    "property list uchar int vertex_indices\n"
    "element edge 1\n"
    "property int vertex1\n"
    "property list uchar float weights\n"
    "end_header\n"
    "0 0 0 255 0 0\n"
    "1 0 0 0 255 0\n"
    "1 1 0 0 0 255\n"
    "0 1 0 10 20 30\n"
    "0.5 0.5 1.25 1 2 3\n"
    "4 0 1 2 3\n"
    "3 0 1 4\n"
    "0 2 0.5 0.25\n";

class PlyReaderTest : public ::testing::Test {
 protected:
  struct Failure {
    std::string where;
    std::string problem;
  };

  Failure ErrorOf(const std::string& bytes,
                  const CloudReadOptions& options = {}) {
    const std::string path = dir_.Write("bad.ply", bytes);
    try {
      ReadPly(path, options);
    } catch (const CloudError& e) {
      EXPECT_EQ(e.file(), path);
      EXPECT_EQ(std::string(e.what()),
                path + ": " + e.field() + ": " + e.problem());
      return {e.field(), e.problem()};
    }
    ADD_FAILURE() << "no CloudError for:\n" << bytes.substr(0, 400);
    return {};
  }

  TempDir dir_;
};

TEST_F(PlyReaderTest, AsciiVerticesColoursAndFaces) {
  const PlyData data = ParsePlyData(kAsciiCube, "cube.ply");
  ASSERT_EQ(data.vertices.cols(), 5);
  EXPECT_EQ(data.vertices.col(4), Eigen::Vector3d(0.5, 0.5, 1.25));
  ASSERT_EQ(data.rgb.cols(), 5);
  EXPECT_EQ(data.rgb.col(3).cast<int>(), Eigen::Vector3i(10, 20, 30));
  ASSERT_EQ(data.face_count(), 2);
  EXPECT_EQ(data.face_offsets, (std::vector<std::int64_t>{0, 4, 7}));
  EXPECT_EQ(data.face_indices, (std::vector<int>{0, 1, 2, 3, 0, 1, 4}));

  const PointCloud cloud = ReadPly(dir_.Write("cube.ply", kAsciiCube));
  EXPECT_EQ(cloud.size(), 5);
  EXPECT_EQ(cloud.width, 5);
  EXPECT_EQ(cloud.height, 1);
  EXPECT_FALSE(cloud.organized);
  EXPECT_TRUE(cloud.has_rgb());
  EXPECT_EQ(cloud.stats.points_declared, 5);
}

// The same vertices in a binary file with mixed types, extra properties and
// an element with lists before the faces.
std::string BinaryFile(bool big_endian) {
  std::string out =
      std::string("ply\nformat ") +
      (big_endian ? "binary_big_endian" : "binary_little_endian") +
      " 1.0\n"
      "element vertex 3\n"
      "property short id\n"
      "property double x\n"
      "property float y\n"
      "property int z\n"
      "property list ushort uint ring\n"
      "property float red\n"
      "property float green\n"
      "property float blue\n"
      "element material 1\n"
      "property char kind\n"
      "element face 1\n"
      "property list uchar uint vertex_indices\n"
      "end_header\n";
  const auto put = [&](auto value) {
    if (big_endian) {
      PutBigEndian(value, &out);
    } else {
      Put(value, &out);
    }
  };
  const double xs[3] = {0.5, std::nan(""), -3.0};
  for (int i = 0; i < 3; ++i) {
    put(static_cast<std::int16_t>(-i));
    put(xs[i]);
    put(2.0f * static_cast<float>(i));
    put(static_cast<std::int32_t>(-70000 * i));
    put(static_cast<std::uint16_t>(i));  // Ring length i.
    for (int k = 0; k < i; ++k) put(static_cast<std::uint32_t>(k));
    put(1.0f);
    put(0.5f);
    put(-1.0f);
  }
  put(static_cast<std::int8_t>(7));
  put(static_cast<std::uint8_t>(3));
  for (std::uint32_t v : {2u, 1u, 0u}) put(v);
  return out;
}

TEST_F(PlyReaderTest, BinaryLittleAndBigEndian) {
  for (bool big : {false, true}) {
    SCOPED_TRACE(big ? "big endian" : "little endian");
    const std::string bytes = BinaryFile(big);
    const PlyData data = ParsePlyData(bytes, "b.ply");
    ASSERT_EQ(data.vertices.cols(), 3);
    EXPECT_EQ(data.vertices(0, 0), 0.5);
    EXPECT_TRUE(std::isnan(data.vertices(0, 1)));
    EXPECT_EQ(data.vertices.col(2), Eigen::Vector3d(-3, 4, -140000));
    EXPECT_EQ(data.rgb.col(0).cast<int>(), Eigen::Vector3i(255, 128, 0));
    EXPECT_EQ(data.face_indices, (std::vector<int>{2, 1, 0}));

    const PointCloud cloud = ParsePly(bytes, "b.ply");
    EXPECT_EQ(cloud.size(), 2);
    EXPECT_EQ(cloud.stats.points_declared, 3);
    EXPECT_EQ(cloud.stats.points_dropped_nonfinite, 1);
    EXPECT_EQ(cloud.points.col(1), Eigen::Vector3d(-3, 4, -140000));
    EXPECT_EQ(cloud.rgb.cols(), 2);
  }
}

TEST_F(PlyReaderTest, TrailingBytesAfterBinaryDataAreIgnored) {
  EXPECT_EQ(ParsePly(BinaryFile(false) + "\n\n", "b.ply").size(), 2);
}

// A vertex count smaller than the data: the rest is vertices, not padding.
TEST_F(PlyReaderTest, BinaryDataAfterTheLastElement) {
  const std::string file = BinaryFile(false);
  const Failure f = ErrorOf(file + "\n" + std::string(12, '\x3f'));
  EXPECT_EQ(f.where, "byte " + std::to_string(file.size() + 1) + " (data)");
  EXPECT_EQ(f.problem,
            "expected the end of the file after the last element or "
            "padding, found 12 more bytes of data (element counts smaller "
            "than the data)");
  EXPECT_EQ(ParsePly(file + std::string(5, '\0'), "b.ply").size(), 2);
}

TEST_F(PlyReaderTest, NonexistentPathAndDirectory) {
  const std::string missing = dir_.File("none.ply");
  EXPECT_THAT([&] { ReadPly(missing); },
              ::testing::ThrowsMessage<CloudError>(
                  missing + ": (file): expected an existing regular file, "
                            "found No such file or directory"));
  EXPECT_THAT([&] { ReadPly(dir_.path()); },
              ::testing::ThrowsMessage<CloudError>(
                  HasSubstr("expected a regular file, found a directory")));
}

TEST_F(PlyReaderTest, EmptyFile) {
  const Failure f = ErrorOf("");
  EXPECT_EQ(f.where, "(file)");
  EXPECT_EQ(f.problem, "expected a PLY header, found an empty file");
}

TEST_F(PlyReaderTest, NotAPlyFile) {
  const Failure f = ErrorOf("OFF\n3 1 0\n");
  EXPECT_EQ(f.where, "line 1");
  EXPECT_EQ(f.problem, "expected 'ply' (the PLY magic line), found 'OFF'");
}

TEST_F(PlyReaderTest, BadFormatLine) {
  Failure f = ErrorOf("ply\nformat binary 1.0\nend_header\n");
  EXPECT_EQ(f.where, "line 2");
  EXPECT_EQ(f.problem,
            "expected ascii, binary_little_endian or binary_big_endian, found "
            "'binary'");
  f = ErrorOf("ply\nformat ascii 2.0\nend_header\n");
  EXPECT_EQ(f.problem,
            "expected format <ascii|binary_little_endian|binary_big_endian> "
            "1.0, found 'format ascii 2.0'");
  f = ErrorOf("ply\nelement vertex 1\nend_header\n");
  EXPECT_EQ(f.where, "line 2");
  EXPECT_EQ(f.problem, "expected the format line, found 'element'");
}

TEST_F(PlyReaderTest, HeaderWithoutEnd) {
  const Failure f = ErrorOf("ply\nformat ascii 1.0\nelement vertex 1\n");
  EXPECT_EQ(f.where, "line 4");
  EXPECT_EQ(f.problem,
            "expected a PLY header ending with end_header, found the end of "
            "the file");
}

TEST_F(PlyReaderTest, BadPropertyLines) {
  const std::string start = "ply\nformat ascii 1.0\n";
  Failure f = ErrorOf(start + "property float x\nend_header\n");
  EXPECT_EQ(f.where, "line 3");
  EXPECT_EQ(f.problem,
            "expected an element line before the first property, found a "
            "property");
  f = ErrorOf(start + "element vertex 1\nproperty float128 x\nend_header\n");
  EXPECT_EQ(f.where, "line 4");
  EXPECT_EQ(f.problem,
            "expected a PLY type (char, uchar, ..., float, double), found "
            "'float128'");
  f = ErrorOf(start +
              "element face 1\nproperty list float int vertex_indices\n"
              "end_header\n");
  EXPECT_EQ(f.problem,
            "expected an integer list count type (uchar, int, ...), found "
            "'float'");
  f = ErrorOf(start +
              "element vertex 1\nproperty float x\nproperty float x\n"
              "end_header\n");
  EXPECT_EQ(f.where, "line 5");
  EXPECT_EQ(f.problem,
            "expected distinct property names in element 'vertex', found 'x' "
            "twice");
  f = ErrorOf(start + "element vertex -3\nend_header\n");
  EXPECT_EQ(f.where, "line 3 (element 'vertex')");
  EXPECT_EQ(f.problem, "expected a non-negative integer count, found '-3'");
  f = ErrorOf(start + "element vertex 1\nproperty float\nend_header\n");
  EXPECT_THAT(f.problem, StartsWith("expected property <type> <name>"));
  f = ErrorOf(start + "element vertex 1\nbogus\nend_header\n");
  EXPECT_THAT(f.problem, HasSubstr("found 'bogus'"));
}

TEST_F(PlyReaderTest, MissingVertexOrCoordinate) {
  const std::string start = "ply\nformat ascii 1.0\n";
  Failure f =
      ErrorOf(start + "element point 1\nproperty float x\nend_header\n1\n");
  EXPECT_EQ(f.where, "line 5 (end_header)");
  EXPECT_EQ(f.problem, "expected a vertex element, found none");
  f = ErrorOf(start +
              "element vertex 1\nproperty float x\nproperty float y\n"
              "end_header\n1 2\n");
  EXPECT_EQ(f.where, "line 3 (element 'vertex')");
  EXPECT_EQ(f.problem, "expected a scalar property z, found none");
  f = ErrorOf(start + "element vertex 0\nend_header\n");
  EXPECT_EQ(f.problem, "expected at least one property, found none");
  f = ErrorOf(start +
              "element vertex 1\nproperty float x\nproperty float y\n"
              "property float z\nelement face 1\nproperty int id\n"
              "end_header\n1 2 3\n1\n");
  EXPECT_EQ(f.where, "line 7 (element 'face')");
  EXPECT_EQ(f.problem,
            "expected an integer list property vertex_indices, found none");
}

const char kVertexHeader[] =
    "element vertex 2\nproperty float x\nproperty float y\nproperty float z\n";

TEST_F(PlyReaderTest, CountsBeyondTheFileAreRefusedBeforeAllocating) {
  Failure f = ErrorOf(std::string("ply\nformat binary_little_endian 1.0\n") +
                      "element vertex 2000000000\nproperty float x\n"
                      "property float y\nproperty float z\nend_header\n" +
                      std::string(24, '\0'));
  EXPECT_THAT(f.where, HasSubstr("(data)"));
  EXPECT_EQ(f.problem,
            "expected at least 24000000000 bytes for the declared elements, "
            "found 24 bytes");
  f = ErrorOf(std::string("ply\nformat ascii 1.0\n") + kVertexHeader +
              "element face 1000\nproperty list uchar int vertex_indices\n"
              "end_header\n0 0 0\n1 1 1\n3 0 1 0\n");
  EXPECT_EQ(f.problem,
            "expected at least 2011 bytes for the declared elements, found 20 "
            "bytes");
  CloudReadOptions options;
  options.max_points = 1;
  f = ErrorOf(std::string("ply\nformat ascii 1.0\n") + kVertexHeader +
                  "end_header\n0 0 0\n1 1 1\n",
              options);
  EXPECT_EQ(f.problem, "expected at most 1 vertices, found 2");
}

TEST_F(PlyReaderTest, TruncatedBinaryData) {
  std::string bytes = BinaryFile(false);
  bytes.resize(bytes.size() - 5);  // Inside the face list.
  const Failure f = ErrorOf(bytes);
  EXPECT_THAT(f.where, StartsWith("byte "));
  EXPECT_THAT(f.where,
              HasSubstr("(element 'face' 0, property 'vertex_indices')"));
  EXPECT_EQ(f.problem,
            "expected 3 list items (12 bytes), found the end of the file");
}

TEST_F(PlyReaderTest, AsciiValueProblems) {
  const std::string head =
      std::string("ply\nformat ascii 1.0\n") + kVertexHeader +
      "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
  Failure f = ErrorOf(head + "0 0 0\n1 one 1\n3 0 1 0\n");
  EXPECT_EQ(f.where, "line 11 (element 'vertex' 1, property 'y')");
  EXPECT_EQ(f.problem, "expected a number of type float, found 'one'");
  f = ErrorOf(head + "0 0 0\n1 1 1\n3 0 1 2\n");
  EXPECT_EQ(f.where, "line 12 (element 'face' 0, property 'vertex_indices')");
  EXPECT_EQ(f.problem, "expected a vertex index in [0, 2), found 2");
  f = ErrorOf(head + "0 0 0\n1 1 1\n2 0 1\n");
  EXPECT_EQ(f.problem, "expected a polygon of at least 3 vertices, found 2");
  f = ErrorOf(head + "0 0 0\n1 1 1\n300 0 1 2\n");
  EXPECT_EQ(f.problem, "expected an integer of type uchar, found '300'");
  f = ErrorOf(head + "0 0 0\n1 1 1\n3 0 1 1\n5\n");
  EXPECT_EQ(f.where, "line 13");
  EXPECT_EQ(f.problem,
            "expected the end of the file after the last element, found '5'");
  f = ErrorOf(head + "0 0 0\n1 1 1 3 0\n");
  EXPECT_EQ(f.problem, "expected an integer, found the end of the file");
}

TEST_F(PlyReaderTest, ManyPropertiesAndElementsInLinearTime) {
  std::string header = "ply\nformat ascii 1.0\nelement vertex 0\n";
  for (const char* axis : {"x", "y", "z"}) {
    header += std::string("property float ") + axis + "\n";
  }
  for (int p = 0; p < 100000; ++p) {
    header += "property uchar p" + std::to_string(p) + "\n";
  }
  for (int e = 0; e < 20000; ++e) {
    header += "element e" + std::to_string(e) + " 0\nproperty char c\n";
  }
  EXPECT_EQ(ParsePly(header + "end_header\n", "many.ply").size(), 0);
  const Failure f = ErrorOf(header + "element e7 0\nend_header\n");
  EXPECT_EQ(f.problem,
            "expected distinct element names, found 'e7' again (first on line "
            "100021)");
}

TEST_F(PlyReaderTest, NegativeListLength) {
  std::string bytes =
      "ply\nformat binary_little_endian 1.0\nelement vertex 1\n"
      "property float x\nproperty float y\nproperty float z\n"
      "property list char float extra\nend_header\n";
  for (int i = 0; i < 3; ++i) Put(1.0f, &bytes);
  Put(static_cast<std::int8_t>(-1), &bytes);
  const Failure f = ErrorOf(bytes);
  EXPECT_EQ(f.where, "byte 158 (element 'vertex' 0, property 'extra')");
  EXPECT_EQ(f.problem, "expected a non-negative list length, found -1");
}

TEST_F(PlyReaderTest, EveryPrefixAndRandomCorruptionFailCleanly) {
  const std::vector<std::string> files = {kAsciiCube, BinaryFile(false),
                                          BinaryFile(true)};
  std::mt19937 rng(99);
  std::uniform_int_distribution<int> byte(0, 255);
  const auto attempt = [](const std::string& bytes) {
    try {
      const PointCloud cloud = ParsePly(bytes, "fuzz");
      EXPECT_TRUE(cloud.points.allFinite());
    } catch (const CloudError&) {
    }
  };
  for (const std::string& file : files) {
    for (std::size_t n = 0; n < file.size(); ++n) attempt(file.substr(0, n));
    std::uniform_int_distribution<std::size_t> position(0, file.size() - 1);
    for (int trial = 0; trial < 1000; ++trial) {
      std::string corrupt = file;
      corrupt[position(rng)] = static_cast<char>(byte(rng));
      attempt(corrupt);
    }
  }
}

}  // namespace
}  // namespace dsavoid
