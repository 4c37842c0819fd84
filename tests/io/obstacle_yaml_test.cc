#include "dsavoid/io/obstacle_yaml.h"

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "common/temp_dir.h"
#include "dsavoid/core/polytope.h"
#include "dsavoid/core/rotation.h"
#include "dsavoid/core/sphere.h"
#include "dsavoid/core/superellipsoid.h"
#include "dsavoid/core/superquadric.h"
#include "dsavoid/io/scene.h"
#include "dsavoid/io/yaml_field.h"

namespace dsavoid {
namespace {

using ::testing::HasSubstr;
using DynamicObstacle = Obstacle<Eigen::Dynamic>;

// Rotations are written as an angle or a quaternion: equal to rounding.
constexpr double kRotationTol = 1e-15;

DynamicObstacle MakeObstacle(std::unique_ptr<Shape> shape,
                             const Eigen::VectorXd& center,
                             const Eigen::MatrixXd& R) {
  DynamicObstacle o(std::move(shape));
  o.SetPose(center, R);
  return o;
}

// The message of the YamlError `call` throws ("" if none).
template <typename Call>
std::string YamlErrorOf(const Call& call) {
  try {
    call();
  } catch (const YamlError& e) {
    return e.what();
  }
  return "";
}

// Same shape parameters, bit for bit.
void ExpectSameShape(const Shape& a, const Shape& b) {
  ASSERT_EQ(a.type_name(), b.type_name());
  ASSERT_EQ(a.dimension(), b.dimension());
  if (const auto* s = dynamic_cast<const Sphere*>(&a)) {
    EXPECT_EQ(s->radius(), dynamic_cast<const Sphere&>(b).radius());
  } else if (const auto* e = dynamic_cast<const Superellipsoid*>(&a)) {
    const auto& f = dynamic_cast<const Superellipsoid&>(b);
    EXPECT_EQ(e->axes(), f.axes());
    EXPECT_EQ(e->powers(), f.powers());
    EXPECT_EQ(e->axes_negative(), f.axes_negative());
    EXPECT_EQ(e->powers_negative(), f.powers_negative());
  } else if (const auto* q = dynamic_cast<const Superquadric*>(&a)) {
    const auto& r = dynamic_cast<const Superquadric&>(b);
    EXPECT_TRUE(q->axes() == r.axes());
    EXPECT_EQ(q->eps1(), r.eps1());
    EXPECT_EQ(q->eps2(), r.eps2());
  } else if (const auto* p = dynamic_cast<const Polytope*>(&a)) {
    const auto& r = dynamic_cast<const Polytope&>(b);
    EXPECT_TRUE(p->normals() == r.normals());
    EXPECT_TRUE(p->offsets() == r.offsets());
    EXPECT_EQ(p->smoothing(), r.smoothing());
  } else {
    ADD_FAILURE() << "shape type not covered: " << a.type_name();
  }
}

// Every property bit for bit, the rotation to rounding.
void ExpectExactObstacle(const DynamicObstacle& a, const DynamicObstacle& b) {
  EXPECT_EQ(a.name(), b.name());
  ASSERT_EQ(a.dimension(), b.dimension());
  ExpectSameShape(a.shape(), b.shape());
  EXPECT_TRUE(a.center() == b.center()) << a.center() << "\nvs\n" << b.center();
  EXPECT_LE((a.rotation() - b.rotation()).cwiseAbs().maxCoeff(), kRotationTol)
      << a.rotation() << "\nvs\n"
      << b.rotation();
  EXPECT_TRUE(a.safety_factor() == b.safety_factor());
  EXPECT_EQ(a.reactivity(), b.reactivity());
  EXPECT_EQ(a.tail_effect(), b.tail_effect());
  EXPECT_TRUE(a.velocity() == b.velocity());
}

// One obstacle of every shape type, with awkward numbers (no short decimal
// form) and every optional property set.
std::vector<DynamicObstacle> EveryShapeType(int d) {
  const double third = 1.0 / 3.0;
  std::vector<DynamicObstacle> list;
  Eigen::VectorXd center = Eigen::VectorXd::LinSpaced(d, -0.1, std::sqrt(2));
  Eigen::MatrixXd R = Eigen::MatrixXd::Identity(d, d);
  if (d == 2) R = Rotation2D(0.7);
  if (d == 3) R = RotationFromQuaternion(0.5, 0.5, -0.5, 0.5);

  list.push_back(MakeObstacle(std::make_unique<Sphere>(d, third), center, R));
  list.back().set_name("ball");

  std::vector<double> axes(d), powers(d), axes_neg(d), powers_neg(d);
  for (int i = 0; i < d; ++i) {
    axes[i] = 0.1 * (i + 1) + third;
    powers[i] = 1.0 + 0.3 * i;
    axes_neg[i] = 1e-3 + third * (i + 2);
    powers_neg[i] = 0.75 + i / 7.0;
  }
  list.push_back(MakeObstacle(
      std::make_unique<Superellipsoid>(axes, powers, axes_neg, powers_neg),
      -center, R.transpose()));
  list.back().set_name("blob with spaces: and a colon");
  Eigen::VectorXd eta = Eigen::VectorXd::LinSpaced(d, 1.1, 1.0 + third);
  list.back().set_safety_factor(eta);
  list.back().set_reactivity(M_PI);
  list.back().set_tail_effect(false);
  list.back().set_velocity(Eigen::VectorXd::LinSpaced(d, 0.25, -third));

  if (d == 3) {
    list.push_back(MakeObstacle(std::make_unique<Superquadric>(
                                    Eigen::Vector3d(0.1, 0.2, third), 0.3, 1.7),
                                center * 3, R));
    list.back().set_safety_factor(1.25);
  }

  // The 2d planes +-e_i, slightly tilted, with different offsets.
  Eigen::MatrixXd normals(d, 2 * d);
  Eigen::VectorXd offsets(2 * d);
  for (int i = 0; i < d; ++i) {
    normals.col(2 * i) = Eigen::VectorXd::Unit(d, i);
    normals.col(2 * i + 1) = -Eigen::VectorXd::Unit(d, i);
    normals(((i + 1) % d), 2 * i) = 0.1 * third;
    offsets[2 * i] = 1.0 + third * i;
    offsets[2 * i + 1] = 0.5 + 0.1 * i;
  }
  list.push_back(MakeObstacle(
      std::make_unique<Polytope>(normals, offsets, 0.0123), center, R));
  list.back().set_velocity(Eigen::VectorXd::Constant(d, 1e-300));
  return list;
}

TEST(ObstacleYamlTest, EveryShapeTypeRoundTripsExactlyIn2D3DAnd5D) {
  for (int d : {2, 3, 5}) {
    SCOPED_TRACE("d = " + std::to_string(d));
    const std::vector<DynamicObstacle> list = EveryShapeType(d);
    // One obstacle at a time.
    for (const DynamicObstacle& obstacle : list) {
      const std::string yaml = ObstacleToYaml(obstacle);
      const DynamicObstacle back = ParseObstacle(yaml, "entry.yaml", d);
      ExpectExactObstacle(obstacle, back);
      // Written again, the text is the same.
      EXPECT_EQ(ObstacleToYaml(back), yaml);
    }
    // As an obstacles document.
    const std::string yaml = ObstaclesToYaml(list);
    const std::vector<DynamicObstacle> back = ParseObstacles(yaml, "o.yaml");
    ASSERT_EQ(back.size(), list.size()) << yaml;
    for (size_t k = 0; k < list.size(); ++k) {
      ExpectExactObstacle(list[k], back[k]);
    }
    EXPECT_EQ(ObstaclesToYaml(back), yaml);
  }
}

TEST(ObstacleYamlTest, SuperellipsoidWithoutNegativeSideWritesNone) {
  DynamicObstacle o =
      MakeObstacle(std::make_unique<Superellipsoid>(
                       std::vector<double>{1, 2}, std::vector<double>{1, 1.5}),
                   Eigen::Vector2d(0, 0), Rotation2D(0));
  const std::string yaml = ObstacleToYaml(o);
  EXPECT_THAT(yaml, HasSubstr("shape: {type: superellipsoid, axes: [1, 2], "
                              "powers: [1, 1.5]}"));
  ExpectExactObstacle(o, ParseObstacle(yaml, "entry.yaml", 2));
}

TEST(ObstacleYamlTest, ReadsOneMappingWithDefaults) {
  const DynamicObstacle o = ParseObstacle(
      "center: [1, 2]\nshape: {type: sphere, radius: 0.5}\n", "e.yaml", 2);
  EXPECT_EQ(o.name(), "");
  EXPECT_TRUE(o.center() == Eigen::Vector2d(1, 2));
  EXPECT_TRUE(o.rotation() == Eigen::Matrix2d::Identity());
  EXPECT_TRUE(o.safety_factor() == Eigen::Vector2d::Ones());
  EXPECT_EQ(o.reactivity(), 1.0);
  EXPECT_TRUE(o.tail_effect());
  EXPECT_TRUE(o.velocity() == Eigen::Vector2d::Zero());
}

TEST(ObstacleYamlTest, ErrorsNameFileAndField) {
  const auto parse = [](const std::string& text, int d = 2) {
    return YamlErrorOf([&] { ParseObstacle(text, "entry.yaml", d); });
  };
  EXPECT_THAT(parse("{center: [0, 0], shape: {type: sphere, radius: 1}, "
                    "colour: red}"),
              ::testing::StartsWith("entry.yaml: colour: unknown key "
                                    "(expected one of: name, center,"));
  EXPECT_EQ(parse("{shape: {type: sphere, radius: 1}}"),
            "entry.yaml: center: required key is missing");
  EXPECT_EQ(parse("{center: [0, 0]}"),
            "entry.yaml: shape: required key is missing");
  EXPECT_EQ(parse("{center: [0, 0], shape: {type: sphere, radius: 1}}", 3),
            "entry.yaml: center: must have 3 numbers, got 2");
  EXPECT_EQ(parse("{center: [0, 0], shape: {type: sphere, radius: 1}, "
                  "safety_factor: [1, 0.5]}"),
            "entry.yaml: safety_factor[1]: must be >= 1, got 0.5");
  EXPECT_EQ(parse("{center: [0, 0], shape: {type: sphere, radius: 1}, "
                  "reactivity: 0}"),
            "entry.yaml: reactivity: must be > 0, got 0");
  EXPECT_EQ(parse("{center: [0, 0], shape: {type: sphere, radius: 1}, "
                  "name: ''}"),
            "entry.yaml: name: must not be empty");
  EXPECT_EQ(parse("{center: [0, .nan], shape: {type: sphere, radius: 1}}"),
            "entry.yaml: center[1]: must be a finite number, got '.nan'");
  EXPECT_EQ(parse("{center: [0, 0], shape: {type: sphere, radius: 1}, "
                  "orientation: [1, 0, 0, 0]}"),
            "entry.yaml: orientation: must be an angle in radians or a 2x2 "
            "matrix");
  EXPECT_THAT(parse("center: [0, 0\n"),
              ::testing::StartsWith("entry.yaml: line "));
}

TEST(ObstacleYamlTest, NodeLevelReadAndWrite) {
  // An entry embedded in another document (as the object library does).
  const YAML::Node doc = YAML::Load(
      "entries:\n  - id: cup\n    obstacle: {center: [0, 0, 1], shape: "
      "{type: sphere, radius: 0.1}}\n");
  const YamlField root(doc, "library.yaml", "");
  const YamlField entry = root.Required("entries").Element(0);
  const DynamicObstacle o = ObstacleFromYaml(entry.Required("obstacle"), 3);
  EXPECT_TRUE(o.center() == Eigen::Vector3d(0, 0, 1));
  EXPECT_EQ(
      YamlErrorOf([&] { ObstacleFromYaml(entry.Required("obstacle"), 2); }),
      "library.yaml: entries[0].obstacle.center: must have 2 numbers, "
      "got 3");
  const std::vector<DynamicObstacle> list =
      ObstacleListFromYaml(YamlField(YAML::Load("[{center: [1, 1], shape: "
                                                "{type: sphere, radius: 2}}]"),
                                     "l.yaml", "obstacles"),
                           2);
  ASSERT_EQ(list.size(), 1u);
  EXPECT_EQ(YamlErrorOf([] {
              ObstacleListFromYaml(
                  YamlField(YAML::Load("{a: 1}"), "l.yaml", "obstacles"), 2);
            }),
            "l.yaml: obstacles: must be a list, got a mapping");

  YAML::Emitter out;
  out << YAML::BeginMap << YAML::Key << "id" << YAML::Value << "cup"
      << YAML::Key << "obstacle" << YAML::Value;
  EmitObstacle(o, &out);
  out << YAML::EndMap;
  const YamlField written(YAML::Load(out.c_str()), "w.yaml", "");
  ExpectExactObstacle(o, ObstacleFromYaml(written.Required("obstacle"), 3));
}

TEST(ObstacleYamlTest, LoadObstaclesInfersTheDimension) {
  testing::TempDir dir;
  const std::string path =
      dir.Write("o.yaml",
                "obstacles:\n  - {center: [0, 0, 1], shape: {type: sphere, "
                "radius: 1}}\n");
  const std::vector<Obstacle<Eigen::Dynamic>> obstacles = LoadObstacles(path);
  ASSERT_EQ(obstacles.size(), 1u);
  EXPECT_EQ(obstacles[0].dimension(), 3);
  EXPECT_EQ(obstacles[0].name(), "obstacle0");
  try {
    LoadObstacles(path, 2);
    FAIL() << "no error";
  } catch (const YamlError& e) {
    EXPECT_EQ(std::string(e.what()),
              path + ": obstacles[0].center: must have 2 numbers, got 3");
  }
  const std::string empty = dir.Write("e.yaml", "obstacles: []\n");
  try {
    LoadObstacles(empty);
    FAIL() << "no error";
  } catch (const YamlError& e) {
    EXPECT_EQ(std::string(e.what()),
              empty + ": obstacles: is empty, and no dimension is given");
  }
  EXPECT_TRUE(LoadObstacles(empty, 2).empty());
  const std::string extra =
      dir.Write("x.yaml", "obstacles: []\ndimension: 2\nds: {}\n");
  try {
    LoadObstacles(extra);
    FAIL() << "no error";
  } catch (const YamlError& e) {
    EXPECT_EQ(std::string(e.what()),
              extra +
                  ": ds: unknown key (expected one of: dimension, "
                  "obstacles)");
  }
}

TEST(SaveObstaclesTest, RoundTripIn2D3DAnd7D) {
  std::vector<Obstacle<Eigen::Dynamic>> two;
  two.push_back(
      MakeObstacle(std::make_unique<Superellipsoid>(
                       std::vector<double>{1, 2}, std::vector<double>{1, 1},
                       std::vector<double>{3, 2}, std::vector<double>{2, 1}),
                   Eigen::Vector2d(0.1, -0.3), Rotation2D(0.7)));
  two[0].set_name("blob with spaces: and colon");
  two[0].set_safety_factor(Eigen::Vector2d(1.1, 1.3));
  two[0].set_reactivity(2.5);
  two[0].set_tail_effect(false);
  two[0].set_velocity(Eigen::Vector2d(0.25, -1.0 / 3.0));
  two.push_back(MakeObstacle(std::make_unique<Sphere>(2, 1.0 / 7.0),
                             Eigen::Vector2d(5, 5), Rotation2D(-3.0)));

  std::vector<Obstacle<Eigen::Dynamic>> three;
  three.push_back(MakeObstacle(
      std::make_unique<Superellipsoid>(std::vector<double>{1, 2, 3},
                                       std::vector<double>{1, 2, 1.5}),
      Eigen::Vector3d(1, 2, 3), RotationFromQuaternion(0.5, 0.5, -0.5, 0.5)));
  three[0].set_safety_factor(1.25);

  std::vector<Obstacle<Eigen::Dynamic>> seven;
  Eigen::MatrixXd R7 = Eigen::MatrixXd::Identity(7, 7);
  R7.topLeftCorner(2, 2) = Rotation2D(0.3);
  Eigen::VectorXd c7(7);
  c7 << 0, -1.1, 0, 0, 0, 0, 0;
  seven.push_back(MakeObstacle(std::make_unique<Sphere>(7, 0.087), c7, R7));

  testing::TempDir dir;
  for (const auto* list : {&two, &three, &seven}) {
    const std::string path = dir.File("out.yaml");
    SaveObstacles(path, *list);
    for (const std::string& name : dir.Entries()) {
      EXPECT_NE(name[0], '.') << "temporary file left: " << name;
    }
    const std::vector<Obstacle<Eigen::Dynamic>> back = LoadObstacles(path);
    ASSERT_EQ(back.size(), list->size()) << testing::ReadAll(path);
    for (size_t k = 0; k < back.size(); ++k) {
      if ((*list)[k].name().empty()) {
        EXPECT_EQ(back[k].name(), "obstacle" + std::to_string(k));
      } else {
        ExpectExactObstacle((*list)[k], back[k]);
      }
      EXPECT_EQ(back[k].shape().type_name(), (*list)[k].shape().type_name());
    }
    // And usable as a scene's obstacles_file.
    const int d = list->front().dimension();
    const std::string scene =
        dir.Write("scene.yaml", "dimension: " + std::to_string(d) +
                                    "\nds: {type: linear, gain: 1}\n"
                                    "obstacles_file: out.yaml\n");
    EXPECT_EQ(LoadScene(scene).obstacles.size(), list->size());
  }
}

TEST(SaveObstaclesTest, WritesReadableYaml) {
  std::vector<Obstacle<Eigen::Dynamic>> list;
  list.push_back(MakeObstacle(std::make_unique<Sphere>(2, 0.1),
                              Eigen::Vector2d(1, 2), Rotation2D(0)));
  list[0].set_name("cup");
  const std::string yaml = ObstaclesToYaml(list);
  EXPECT_THAT(yaml, HasSubstr("dimension: 2"));
  EXPECT_THAT(yaml, HasSubstr("name: cup"));
  EXPECT_THAT(yaml, HasSubstr("center: [1, 2]"));
  EXPECT_THAT(yaml, HasSubstr("shape: {type: sphere, radius: 0.1}"));
  EXPECT_THAT(yaml, HasSubstr("safety_factor: 1"));
  EXPECT_THAT(yaml, HasSubstr("tail_effect: true"));
}

TEST(SaveObstaclesTest, Errors) {
  std::vector<Obstacle<Eigen::Dynamic>> mixed;
  mixed.push_back(MakeObstacle(std::make_unique<Sphere>(2, 1),
                               Eigen::Vector2d::Zero(),
                               Eigen::Matrix2d::Identity()));
  mixed.push_back(MakeObstacle(std::make_unique<Sphere>(3, 1),
                               Eigen::Vector3d::Zero(),
                               Eigen::Matrix3d::Identity()));
  EXPECT_THROW(
      {
        try {
          ObstaclesToYaml(mixed);
        } catch (const std::invalid_argument& e) {
          EXPECT_STREQ(e.what(),
                       "ObstaclesToYaml: obstacles of dimensions 2 and 3");
          throw;
        }
      },
      std::invalid_argument);
  testing::TempDir dir;
  const std::string path = dir.File("no/such/folder/o.yaml");
  try {
    SaveObstacles(path, {});
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              path + ": (file): cannot create: No such file or directory");
  }
  // Unwritable data leaves an existing file untouched.
  const std::string existing = dir.Write("keep.yaml", "old\n");
  EXPECT_THROW(SaveObstacles(existing, mixed), std::invalid_argument);
  EXPECT_EQ(testing::ReadAll(existing), "old\n");
  EXPECT_EQ(dir.Entries(), std::vector<std::string>{"keep.yaml"});
}

}  // namespace
}  // namespace dsavoid
