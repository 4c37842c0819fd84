// `dsavoid fit --library`, run as the real binary: a scene sampled with
// `dsavoid sample` holds a library object (the shipped `can`, whose model
// is sampled from its procedural mesh) at a known pose and an unknown box;
// the can is recognised at its place, the box fitted. (The paper's mug is in
// the library too and must not be forced onto either; as the recognised
// object it is less reliable, see docs/library.md, "Measurements".)

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "cli_test_util.h"

namespace dsavoid {
namespace {

using ::testing::HasSubstr;
using testing::RunDsavoid;
using testing::RunResult;
using testing::SourceFile;
using ::testing::StartsWith;
using testing::TempDir;
using Json = nlohmann::ordered_json;

std::string Numbers(const Eigen::VectorXd& v) {
  std::ostringstream out;
  out.precision(17);
  out << "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) out << (i ? ", " : "") << v[i];
  out << "]";
  return out.str();
}

// A can (a cylinder of radius 3.4 cm, 10.2 cm tall: the superquadric
// closest to the mesh of data/meshes/can.off) stands on the table, yawed by
// 0.6 rad; an 8 x 8 x 20 cm box stands next to it.
struct CanScene {
  Eigen::Vector3d can_center = Eigen::Vector3d(0.1, 0.05, 0.051);
  Eigen::Quaterniond can_q =
      Eigen::Quaterniond(Eigen::AngleAxisd(0.6, Eigen::Vector3d::UnitZ()));
  Eigen::Vector3d box_center = Eigen::Vector3d(-0.15, -0.05, 0.1);

  std::string Yaml() const {
    const Eigen::Vector4d q(can_q.w(), can_q.x(), can_q.y(), can_q.z());
    return "dimension: 3\n"
           "ds: {type: linear, target: [0.4, 0, 0.1], gain: 1}\n"
           "obstacles:\n"
           "  - name: can\n"
           "    center: " +
           Numbers(can_center) +
           "\n"
           "    orientation: " +
           Numbers(q) +
           "\n"
           "    shape: {type: superquadric, axes: [0.034, 0.034, 0.051], "
           "eps: [0.1, 1]}\n"
           "  - name: box\n"
           "    center: " +
           Numbers(box_center) +
           "\n"
           "    shape: {type: superellipsoid, axes: [0.04, 0.04, 0.1], "
           "powers: [4, 4, 4]}\n";
  }
};

class FitLibraryTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_.Write("scene.yaml", scene_.Yaml());
    const RunResult sample = RunDsavoid(
        dir_,
        "sample --scene scene.yaml --out scene.pcd --viewpoint 0,-0.8,0.6 "
        "--points 3000 --table -0.4,-0.3,0.4,0.3 --table-points 15000 "
        "--noise 0.001 --seed 3 --summary sample.json");
    ASSERT_EQ(sample.exit_code, 0) << sample.err;
    std::filesystem::create_directory(dir_.File("lib"));
    for (const char* name : {"mug", "drawer", "can"}) {
      std::filesystem::copy_file(
          SourceFile("configs/library/") + name + ".yaml",
          dir_.File("lib/") + name + ".yaml");
    }
    std::filesystem::copy_file(SourceFile("configs/library/can_points.csv"),
                               dir_.File("lib/can_points.csv"));
  }

  TempDir dir_;
  CanScene scene_;
};

TEST_F(FitLibraryTest, RecognisesTheCanAndFitsTheBox) {
  const RunResult fit =
      RunDsavoid(dir_,
                 "fit --cloud scene.pcd --library lib --out obstacles.yaml "
                 "--report report.json");
  ASSERT_EQ(fit.exit_code, 0) << fit.err;
  const Json report = Json::parse(testing::ReadAll(dir_.File("report.json")));
  ASSERT_EQ(report["objects"].size(), 2u) << report.dump(2);
  EXPECT_EQ(report["library"]["entries"], 3);
  EXPECT_EQ(report["library"]["recognised"], 1);
  EXPECT_TRUE(report["timing_ms"].contains("recognition"));
  int cans = 0;
  int fitted = 0;
  for (const Json& object : report["objects"]) {
    ASSERT_TRUE(object.contains("recognised")) << object.dump(2);
    ASSERT_TRUE(object.contains("recognition"));
    EXPECT_GE(object["recognition"]["time_ms"].get<double>(), 0.0);
    if (object["recognised"].is_null()) {
      // The box: fitted as without a library.
      ++fitted;
      EXPECT_TRUE(object["pose"].is_null());
      EXPECT_THAT(object["envelope"].get<std::string>(),
                  ::testing::AnyOf("superquadric", "polytope"));
      EXPECT_FALSE(object["fit_status"].is_null());
      const Eigen::Vector3d c(object["center"][0], object["center"][1],
                              object["center"][2]);
      EXPECT_LT((c - scene_.box_center).head<2>().norm(), 0.02)
          << c.transpose();
      continue;
    }
    ++cans;
    EXPECT_EQ(object["recognised"], "can");
    EXPECT_EQ(object["envelope"], "superquadric");
    EXPECT_TRUE(object["fit_status"].is_null());
    EXPECT_EQ(object["recognition"]["status"], "recognised");
    EXPECT_GE(object["recognition"]["fitness"].get<double>(), 0.75);
    EXPECT_LE(object["recognition"]["rms"].get<double>(), 0.006);
    EXPECT_GT(object["coverage"].get<double>(), 0.95);
    const Json& pose = object["pose"];
    const Eigen::Vector3d p(pose["position"][0], pose["position"][1],
                            pose["position"][2]);
    EXPECT_LT((p - scene_.can_center).norm(), 0.01) << p.transpose();
    const Eigen::Quaterniond q(pose["orientation"][0], pose["orientation"][1],
                               pose["orientation"][2], pose["orientation"][3]);
    EXPECT_NEAR(q.norm(), 1.0, 1e-9);
    // The can is symmetric about its axis (O's z: the mesh's axis) and
    // under a flip of it: compare the axis up to sign.
    const Eigen::Vector3d axis = q.toRotationMatrix().col(2);
    EXPECT_GT(std::abs(axis.dot(Eigen::Vector3d::UnitZ())),
              std::cos(10 * M_PI / 180))
        << axis.transpose();
    // The obstacle placed there is the can's entry envelope: its centre is
    // the pose's position (the entry's envelope sits at the origin of O).
    const Eigen::Vector3d c(object["center"][0], object["center"][1],
                            object["center"][2]);
    EXPECT_LT((c - p).norm(), 1e-9);
  }
  EXPECT_EQ(cans, 1);
  EXPECT_EQ(fitted, 1);
  // The obstacles file has the can entry's envelope at the estimated pose.
  const std::string obstacles = testing::ReadAll(dir_.File("obstacles.yaml"));
  const std::string entry =
      testing::ReadAll(SourceFile("configs/library/can.yaml"));
  const std::size_t at = entry.find("shape: ");
  ASSERT_NE(at, std::string::npos);
  EXPECT_THAT(obstacles,
              HasSubstr(entry.substr(at, entry.find('\n', at) - at)));
}

TEST_F(FitLibraryTest, WithoutLibraryTheReportIsUnchanged) {
  const RunResult fit = RunDsavoid(
      dir_, "fit --cloud scene.pcd --report report.json --out o.yaml");
  ASSERT_EQ(fit.exit_code, 0) << fit.err;
  const Json report = Json::parse(testing::ReadAll(dir_.File("report.json")));
  EXPECT_FALSE(report.contains("library"));
  for (const Json& object : report["objects"]) {
    EXPECT_FALSE(object.contains("recognised"));
  }
}

TEST_F(FitLibraryTest, BadLibraryFailsWithOneMessageAndNoFile) {
  std::filesystem::create_directory(dir_.File("empty"));
  std::filesystem::create_directory(dir_.File("broken"));
  dir_.Write("broken/cup.yaml",
             "name: cup\nenvelope: {center: [0, 0, .nan], shape: {type: "
             "sphere, radius: 1}}\n");
  std::filesystem::create_directory(dir_.File("nopoints"));
  std::filesystem::copy_file(SourceFile("configs/library/can.yaml"),
                             dir_.File("nopoints/can.yaml"));
  const struct {
    std::string library;
    std::string message;
  } cases[] = {
      {"nope", "command line: --library: library folder 'nope' not found"},
      {"empty", "empty: (file): the library has no entry (*.yaml)"},
      {"broken", "broken/cup.yaml: envelope.center[2]:"},
      {"nopoints", "nopoints/can.yaml: descriptor.points: points file"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.library);
    const RunResult r =
        RunDsavoid(dir_, "fit --cloud scene.pcd --library " + c.library +
                             " --out out.yaml --report out.json");
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_THAT(r.err, StartsWith("dsavoid: "));
    EXPECT_THAT(r.err, HasSubstr(c.message));
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir_.File("out.yaml")));
    EXPECT_FALSE(std::filesystem::exists(dir_.File("out.json")));
  }
}

}  // namespace
}  // namespace dsavoid
