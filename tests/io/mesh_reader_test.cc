#include "dsavoid/io/mesh_reader.h"

#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "cloud_test_util.h"

namespace dsavoid {
namespace {

using ::testing::HasSubstr;
using testing::TempDir;

class MeshReaderTest : public ::testing::Test {
 protected:
  struct Failure {
    std::string where;
    std::string problem;
  };

  Failure ErrorOf(const std::string& name, const std::string& bytes) {
    const std::string path = dir_.Write(name, bytes);
    try {
      ReadMesh(path);
    } catch (const CloudError& e) {
      EXPECT_EQ(e.file(), path);
      EXPECT_EQ(std::string(e.what()),
                path + ": " + e.field() + ": " + e.problem());
      return {e.field(), e.problem()};
    }
    ADD_FAILURE() << "no CloudError for " << name << ":\n"
                  << bytes.substr(0, 400);
    return {};
  }

  TempDir dir_;
};

// A unit square (one quad) and a triangle on top, as OFF.
const char kOff[] =
    "OFF\n"
    "# vertices then faces\n"
    "5 2 0\n"
    "0 0 0\n"
    "1 0 0\n"
    "1 1 0\n"
    "0 1 0   # trailing comment\n"
    "\n"
    "0.5 0.5 1\n"
    "4 0 1 2 3\n"
    "3 0 1 4 255 0 0\n";

void ExpectSquareAndTriangle(const Mesh& mesh) {
  ASSERT_EQ(mesh.vertices.cols(), 5);
  EXPECT_EQ(mesh.vertices.col(4), Eigen::Vector3d(0.5, 0.5, 1));
  ASSERT_EQ(mesh.triangles.cols(), 3);
  EXPECT_EQ(mesh.triangles.col(0), Eigen::Vector3i(0, 1, 2));
  EXPECT_EQ(mesh.triangles.col(1), Eigen::Vector3i(0, 2, 3));
  EXPECT_EQ(mesh.triangles.col(2), Eigen::Vector3i(0, 1, 4));
}

TEST_F(MeshReaderTest, OffQuadIsFanTriangulated) {
  ExpectSquareAndTriangle(ReadMesh(dir_.Write("m.off", kOff)));
}

TEST_F(MeshReaderTest, OffVariants) {
  // Counts on the keyword line, COFF colours, CRLF, uppercase extension.
  const std::string coff =
      "COFF 3 1 0\r\n0 0 0 1 0 0 1\r\n1 0 0 0 1 0 1\r\n0 1 0 0 0 1 1\r\n"
      "3 0 1 2\r\n";
  const Mesh mesh = ReadMesh(dir_.Write("m.OFF", coff));
  EXPECT_EQ(mesh.vertices.cols(), 3);
  EXPECT_EQ(mesh.triangles.cols(), 1);
  // Two counts only (no edge count), no faces.
  EXPECT_EQ(ParseOff("OFF\n1 0\n1 2 3\n", "p.off").triangles.cols(), 0);
}

TEST_F(MeshReaderTest, OffEmptyFile) {
  const Failure f = ErrorOf("e.off", "");
  EXPECT_EQ(f.where, "(file)");
  EXPECT_EQ(f.problem, "expected an OFF header, found an empty file");
}

TEST_F(MeshReaderTest, OffBadKeyword) {
  Failure f = ErrorOf("k.off", "ply\n");
  EXPECT_EQ(f.where, "line 1");
  EXPECT_EQ(f.problem,
            "expected 'OFF' (or COFF, NOFF, CNOFF, STOFF), found 'ply'");
  f = ErrorOf("k.off", "4OFF\n1 0 0\n0 0 0 0\n");
  EXPECT_THAT(f.problem, HasSubstr("found '4OFF'"));
  f = ErrorOf("k.off", "OFF BINARY\n");
  EXPECT_EQ(f.problem, "expected an ASCII OFF file, found OFF BINARY");
}

TEST_F(MeshReaderTest, OffBadCounts) {
  Failure f = ErrorOf("c.off", "OFF\n3\n");
  EXPECT_EQ(f.where, "line 2");
  EXPECT_EQ(f.problem, "expected the counts 'nv nf ne', found 1 values");
  f = ErrorOf("c.off", "OFF\n-3 1 0\n");
  EXPECT_EQ(f.problem, "expected a non-negative integer count, found '-3'");
  f = ErrorOf("c.off", "OFF\n3e9 1 0\n");
  EXPECT_EQ(f.problem, "expected a non-negative integer count, found '3e9'");
  f = ErrorOf("c.off", "OFF\n3000000000 1 0\n");
  EXPECT_EQ(f.problem,
            "expected at most 2147483647 vertices and faces, found 3000000000 "
            "and 1");
  f = ErrorOf("c.off", "OFF\n");
  EXPECT_EQ(f.problem,
            "expected the counts 'nv nf ne', found the end of the file");
}

TEST_F(MeshReaderTest, OffCountsBeyondTheFile) {
  const Failure f = ErrorOf("big.off", "OFF\n100000000 1 0\n0 0 0\n");
  EXPECT_EQ(f.where, "line 2");
  EXPECT_EQ(f.problem,
            "expected at least 600000007 bytes for 100000000 vertices and 1 "
            "faces, found 6 bytes");
}

TEST_F(MeshReaderTest, OffTruncated) {
  // Long numbers so that the size check passes and the lines run out.
  const std::string v = "0.000000 0.000000 0.000000\n";
  Failure f = ErrorOf("t.off", "OFF\n3 1 0\n" + v + v + v);
  EXPECT_EQ(f.where, "line 5");
  EXPECT_EQ(f.problem, "expected 1 face lines, found 0 (end of file)");
  f = ErrorOf("t.off", "OFF\n3 0 0\n" + v + v + "# gone\n");
  EXPECT_EQ(f.where, "line 5");
  EXPECT_EQ(f.problem, "expected 3 vertex lines, found 2 (end of file)");
}

TEST_F(MeshReaderTest, OffBadVertexAndFaceLines) {
  // The comment pads the file so that the size check passes.
  const std::string head =
      "OFF\n3 1 0\n# ------------------------------\n0 0 0\n1 0 0\n";
  Failure f = ErrorOf("v.off", head + "0 1\n3 0 1 2\n");
  EXPECT_EQ(f.where, "line 6");
  EXPECT_EQ(f.problem, "expected a vertex 'x y z', found 2 values");
  f = ErrorOf("v.off", head + "0 nan 0\n3 0 1 2\n");
  EXPECT_EQ(f.problem, "expected a finite vertex coordinate, found 'nan'");
  f = ErrorOf("v.off", head + "0 1 zero\n3 0 1 2\n");
  EXPECT_EQ(f.problem, "expected a finite vertex coordinate, found 'zero'");
  f = ErrorOf("f.off", head + "0 1 0\n3 0 1 3\n");
  EXPECT_EQ(f.where, "line 7");
  EXPECT_EQ(f.problem, "expected a vertex index in [0, 3), found '3'");
  f = ErrorOf("f.off", head + "0 1 0\n3 0 -1 2\n");
  EXPECT_EQ(f.problem, "expected a vertex index in [0, 3), found '-1'");
  f = ErrorOf("f.off", head + "0 1 0\n2 0 1\n");
  EXPECT_EQ(f.problem, "expected a face 'k i0 .. ik-1' with k >= 3, found '2'");
  f = ErrorOf("f.off", head + "0 1 0\n4 0 1 2\n");
  EXPECT_EQ(f.problem,
            "expected 4 vertex indices (and up to 4 colour values), found 3 "
            "values");
  f = ErrorOf("f.off", head + "0 1 0\n3 0 1 2 1 1 1 1 1\n");
  EXPECT_EQ(f.problem,
            "expected 3 vertex indices (and up to 4 colour values), found 8 "
            "values");
  f = ErrorOf("f.off", head + "0 1 0\n3 0 1 2 red\n");
  EXPECT_EQ(f.problem, "expected a colour value, found 'red'");
  f = ErrorOf("f.off", head + "0 1 0\n3 0 1 2\n3 0 1 2\n");
  EXPECT_EQ(f.where, "line 8");
  EXPECT_EQ(f.problem, "expected the end of the file after 1 faces, found '3'");
}

const char kObj[] =
    "# square and a triangle\n"
    "mtllib none.mtl\n"
    "o thing\n"
    "v 0 0 0\n"
    "v 1 0 0\n"
    "v 1 1 0 1.0\n"
    "v 0 1 0 0.5 0.5 0.5\n"
    "vt 0 0\n"
    "vn 0 0 1\n"
    "g group\n"
    "usemtl red\n"
    "s off\n"
    "f 1/1/1 2/1/1 3//1 4\n"
    "v 0.5 0.5 1\n"
    "f -5 -4 -1  # relative\n";

TEST_F(MeshReaderTest, ObjFacesWithAllReferenceForms) {
  ExpectSquareAndTriangle(ReadMesh(dir_.Write("m.obj", kObj)));
}

TEST_F(MeshReaderTest, ObjProblems) {
  Failure f = ErrorOf("n.obj", "# nothing\nf 1 2 3\n");
  EXPECT_EQ(f.where, "(file)");
  EXPECT_EQ(f.problem,
            "expected at least one vertex line 'v x y z', found none");
  const std::string verts = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
  f = ErrorOf("r.obj", verts + "f 1 2 0\n");
  EXPECT_EQ(f.where, "line 4");
  EXPECT_EQ(f.problem,
            "expected a vertex reference in 1..3 or -1..-3 (i, i/t, i//n, "
            "i/t/n), found '0'");
  f = ErrorOf("r.obj", verts + "f 1 2 4\n");
  EXPECT_THAT(f.problem, HasSubstr("found '4'"));
  f = ErrorOf("r.obj", verts + "f 1 2 -4\n");
  EXPECT_THAT(f.problem, HasSubstr("found '-4'"));
  f = ErrorOf("r.obj", verts + "f 1 2 x/1\n");
  EXPECT_THAT(f.problem, HasSubstr("found 'x/1'"));
  f = ErrorOf("r.obj", verts + "f 1 2\n");
  EXPECT_EQ(f.problem,
            "expected a face 'f a b c ...' with at least 3 vertices, found 2");
  f = ErrorOf("v.obj", "v 0 0\n");
  EXPECT_EQ(f.where, "line 1");
  EXPECT_EQ(f.problem, "expected a vertex 'x y z', found 2 values");
  f = ErrorOf("v.obj", "v 0 0 inf\n");
  EXPECT_EQ(f.problem, "expected a finite vertex coordinate, found 'inf'");
}

TEST_F(MeshReaderTest, PlyMesh) {
  const std::string ply =
      "ply\nformat ascii 1.0\nelement vertex 5\nproperty float x\n"
      "property float y\nproperty float z\nelement face 2\n"
      "property list uchar int vertex_indices\nend_header\n"
      "0 0 0\n1 0 0\n1 1 0\n0 1 0\n0.5 0.5 1\n4 0 1 2 3\n3 0 1 4\n";
  ExpectSquareAndTriangle(ReadMesh(dir_.Write("m.ply", ply)));
  std::string with_nan = ply;
  with_nan.replace(with_nan.find("0.5 0.5 1"), 9, "0.5 nan 1");
  const Failure f = ErrorOf("nan.ply", with_nan);
  EXPECT_EQ(f.where, "vertex 4");
  EXPECT_EQ(f.problem,
            "expected finite coordinates, found (0.500000, nan, 1.000000)");
}

TEST_F(MeshReaderTest, PathProblems) {
  const std::string stl = dir_.Write("m.stl", "solid x\n");
  EXPECT_THAT([&] { ReadMesh(stl); },
              ::testing::ThrowsMessage<CloudError>(
                  stl + ": (file): expected a .off, .obj or .ply mesh file, "
                        "found '.stl'"));
  EXPECT_THAT([&] { ReadMesh(dir_.path()); },
              ::testing::ThrowsMessage<CloudError>(
                  dir_.path() + ": (file): expected a .off, .obj or .ply mesh "
                                "file, found a directory"));
  const std::string missing = dir_.File("none.off");
  EXPECT_THAT([&] { ReadMesh(missing); },
              ::testing::ThrowsMessage<CloudError>(
                  HasSubstr("expected an existing regular file")));
  const std::filesystem::path folder =
      std::filesystem::path(dir_.path()) / "folder.obj";
  std::filesystem::create_directory(folder);
  EXPECT_THAT([&] { ReadMesh(folder.string()); },
              ::testing::ThrowsMessage<CloudError>(
                  HasSubstr("expected a regular file, found a directory")));
}

TEST_F(MeshReaderTest, EveryPrefixAndRandomCorruptionFailCleanly) {
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> byte(0, 255);
  for (const std::string& file : {std::string(kOff), std::string(kObj)}) {
    const bool off = file[0] == 'O';
    const auto attempt = [&](const std::string& bytes) {
      try {
        const Mesh mesh = off ? ParseOff(bytes, "f") : ParseObj(bytes, "f");
        EXPECT_TRUE(mesh.vertices.allFinite());
        if (mesh.triangles.size() > 0) {
          EXPECT_GE(mesh.triangles.minCoeff(), 0);
          EXPECT_LT(mesh.triangles.maxCoeff(), mesh.vertices.cols());
        }
      } catch (const CloudError&) {
      }
    };
    for (std::size_t n = 0; n < file.size(); ++n) attempt(file.substr(0, n));
    std::uniform_int_distribution<std::size_t> position(0, file.size() - 1);
    for (int trial = 0; trial < 1000; ++trial) {
      std::string corrupt = file;
      corrupt[position(rng)] = static_cast<char>(byte(rng));
      attempt(corrupt);
    }
  }
}

// --- Real data (skipped when ../shared/data is absent) --------------------

TEST(MeshRealDataTest, PrincetonShapeBenchmarkMatchesItsIndex) {
  const auto folder = testing_data::SharedData() / "psb";
  DSAVOID_REQUIRE_SHARED(folder);
  // classes.csv: model,class,vertices,faces.
  std::map<std::string, std::pair<long, long>> counts;
  std::ifstream csv(folder / "classes.csv");
  std::string line;
  std::getline(csv, line);
  while (std::getline(csv, line)) {
    std::stringstream row(line);
    std::string model, cls, v, f;
    std::getline(row, model, ',');
    std::getline(row, cls, ',');
    std::getline(row, v, ',');
    std::getline(row, f, ',');
    counts[model] = {std::stol(v), std::stol(f)};
  }
  int meshes = 0;
  for (const auto& entry : std::filesystem::directory_iterator(folder)) {
    if (entry.path().extension() != ".off") continue;
    const Mesh mesh = ReadMesh(entry.path().string());
    ++meshes;
    const std::string model = entry.path().stem().string();
    ASSERT_TRUE(counts.count(model)) << model;
    EXPECT_EQ(mesh.vertices.cols(), counts[model].first) << model;
    EXPECT_GE(mesh.triangles.cols(), counts[model].second) << model;
    // Rescaled so that the largest extent is 0.95.
    const Eigen::Vector3d extent =
        mesh.vertices.rowwise().maxCoeff() - mesh.vertices.rowwise().minCoeff();
    EXPECT_NEAR(extent.maxCoeff(), 0.95, 0.01) << model;
  }
  EXPECT_EQ(meshes, 71);
}

TEST(MeshRealDataTest, YcbObjectsInMetres) {
  const auto folder = testing_data::SharedData() / "ycb";
  DSAVOID_REQUIRE_SHARED(folder);
  int meshes = 0;
  for (const auto& entry : std::filesystem::directory_iterator(folder)) {
    if (entry.path().extension() != ".off") continue;
    const Mesh mesh = ReadMesh(entry.path().string());
    ++meshes;
    EXPECT_GT(mesh.vertices.cols(), 1000) << entry.path();
    EXPECT_EQ(mesh.triangles.cols(), 16384) << entry.path();  // 16k scans.
    const Eigen::Vector3d extent =
        mesh.vertices.rowwise().maxCoeff() - mesh.vertices.rowwise().minCoeff();
    // Household objects: a few centimetres to about 30 cm.
    EXPECT_GT(extent.maxCoeff(), 0.03) << entry.path();
    EXPECT_LT(extent.maxCoeff(), 0.4) << entry.path();
  }
  EXPECT_EQ(meshes, 10);
}

}  // namespace
}  // namespace dsavoid
