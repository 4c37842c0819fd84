#include "dsavoid/io/shape_yaml.h"

#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "dsavoid/core/polytope.h"
#include "dsavoid/core/sphere.h"
#include "dsavoid/core/superellipsoid.h"
#include "dsavoid/core/superquadric.h"
#include "dsavoid/io/yaml_error.h"

namespace dsavoid {
namespace {

std::unique_ptr<Shape> Read(const std::string& yaml, int d) {
  return ShapeFromYaml(
      YamlField(ParseYamlDocument(yaml, "s.yaml"), "s.yaml", "shape"), d);
}

std::string ErrorOf(const std::string& yaml, int d) {
  try {
    Read(yaml, d);
  } catch (const YamlError& e) {
    return e.what();
  }
  return "";
}

std::string Write(const Shape& shape) {
  YAML::Emitter out;
  ShapeToYaml(shape, &out);
  return out.c_str();
}

TEST(ShapeYamlTest, Sphere) {
  const std::unique_ptr<Shape> shape = Read("{type: sphere, radius: 2}", 3);
  const auto& sphere = dynamic_cast<const Sphere&>(*shape);
  EXPECT_EQ(sphere.dimension(), 3);
  EXPECT_EQ(sphere.radius(), 2.0);
  EXPECT_EQ(Write(sphere), "{type: sphere, radius: 2}");
}

TEST(ShapeYamlTest, SuperellipsoidDefaultsAndAsymmetry) {
  const std::unique_ptr<Shape> ellipse =
      Read("{type: superellipsoid, axes: [1, 2]}", 2);
  const auto& e = dynamic_cast<const Superellipsoid&>(*ellipse);
  EXPECT_EQ(e.powers(), (std::vector<double>{1, 1}));
  EXPECT_FALSE(e.is_asymmetric());
  EXPECT_EQ(Write(e), "{type: superellipsoid, axes: [1, 2], powers: [1, 1]}");

  const std::unique_ptr<Shape> blob = Read(
      "{type: superellipsoid, axes: [1, 2], powers: [1, 1], "
      "axes_negative: [3, 2], powers_negative: [2, 1]}",
      2);
  const auto& b = dynamic_cast<const Superellipsoid&>(*blob);
  EXPECT_TRUE(b.is_asymmetric());
  // The paper's Fig. 4 obstacle: (x/3)^4 on the negative side.
  EXPECT_NEAR(b.Gamma(Eigen::Vector2d(-3, 0)), 1.0, 1e-15);
  EXPECT_NEAR(b.Gamma(Eigen::Vector2d(1, 0)), 1.0, 1e-15);
  EXPECT_EQ(Write(b),
            "{type: superellipsoid, axes: [1, 2], powers: [1, 1], "
            "axes_negative: [3, 2], powers_negative: [2, 1]}");
  // Only one side given: the other defaults to the positive side.
  const std::unique_ptr<Shape> half =
      Read("{type: superellipsoid, axes: [1, 2], axes_negative: [3, 2]}", 2);
  const auto& h = dynamic_cast<const Superellipsoid&>(*half);
  EXPECT_EQ(h.powers_negative(), (std::vector<double>{1, 1}));
}

TEST(ShapeYamlTest, RoundTripExactNumbers) {
  const Superellipsoid s({0.1, 1.0 / 3.0, 2e-7}, {1.0, 2.5, 0.75});
  const std::unique_ptr<Shape> back = Read(Write(s), 3);
  const auto& b = dynamic_cast<const Superellipsoid&>(*back);
  EXPECT_EQ(b.axes(), s.axes());
  EXPECT_EQ(b.powers(), s.powers());
}

TEST(ShapeYamlTest, Errors) {
  EXPECT_EQ(ErrorOf("[sphere]", 2),
            "s.yaml: shape: must be a mapping with a type, e.g. {type: "
            "sphere, radius: 1}");
  EXPECT_EQ(ErrorOf("{type: [sphere], radius: 1}", 2),
            "s.yaml: shape.type: must be a string, got a list");
  EXPECT_THAT(ErrorOf("{type: blob}", 2),
              ::testing::StartsWith("s.yaml: shape.type: unknown shape type "
                                    "'blob' (expected one of: sphere, "
                                    "superellipsoid"));
  EXPECT_EQ(ErrorOf("{type: sphere, radius: -1}", 2),
            "s.yaml: shape.radius: must be > 0, got -1");
  EXPECT_EQ(ErrorOf("{type: superellipsoid, axes: [1, 2], powers: [1]}", 2),
            "s.yaml: shape.powers: must have 2 numbers, got 1");
  EXPECT_EQ(ErrorOf("{type: superellipsoid, axes: [1, 2], "
                    "powers_negative: [1, 0.25]}",
                    2),
            "s.yaml: shape.powers_negative[1]: must be > 0.5, got 0.25");
  EXPECT_EQ(ErrorOf("{type: superellipsoid, axes: [1, 2], "
                    "axes_negative: [0, 1]}",
                    2),
            "s.yaml: shape.axes_negative[0]: must be > 0, got 0");
  EXPECT_EQ(ErrorOf("{type: superellipsoid, axis: [1, 2]}", 2),
            "s.yaml: shape.axis: unknown key (expected one of: type, axes, "
            "powers, axes_negative, powers_negative)");
  // 1/a overflows for a denormal axis: the core's check, on the field.
  EXPECT_THAT(ErrorOf("{type: superellipsoid, axes: [1e-320, 1]}", 2),
              ::testing::StartsWith("s.yaml: shape: invalid shape: "));
}

TEST(ShapeYamlTest, SuperquadricRoundTrip) {
  const std::unique_ptr<Shape> shape =
      Read("{type: superquadric, axes: [0.1, 0.2, 0.3], eps: [0.5, 1.25]}", 3);
  const auto& q = dynamic_cast<const Superquadric&>(*shape);
  EXPECT_EQ(q.axes(), Eigen::Vector3d(0.1, 0.2, 0.3));
  EXPECT_EQ(q.eps1(), 0.5);
  EXPECT_EQ(q.eps2(), 1.25);
  EXPECT_EQ(Write(q),
            "{type: superquadric, axes: [0.1, 0.2, 0.3], eps: [0.5, 1.25]}");
  const Superquadric exact(Eigen::Vector3d(1.0 / 3.0, 2e-7, 5.0), 0.1, 1.9);
  const std::unique_ptr<Shape> back = Read(Write(exact), 3);
  const auto& b = dynamic_cast<const Superquadric&>(*back);
  EXPECT_EQ(b.axes(), exact.axes());
  EXPECT_EQ(b.eps1(), exact.eps1());
  EXPECT_EQ(b.eps2(), exact.eps2());
}

TEST(ShapeYamlTest, SuperquadricErrors) {
  EXPECT_EQ(ErrorOf("{type: superquadric, axes: [1, 2], eps: [1, 1]}", 2),
            "s.yaml: shape.type: superquadric needs dimension 3, got 2");
  EXPECT_EQ(ErrorOf("{type: superquadric, axes: [1, 2, 3]}", 3),
            "s.yaml: shape.eps: required key is missing");
  EXPECT_EQ(ErrorOf("{type: superquadric, axes: [1, 2, 3], eps: [1]}", 3),
            "s.yaml: shape.eps: must have 2 numbers, got 1");
  EXPECT_EQ(ErrorOf("{type: superquadric, axes: [1, 2, 3], eps: [1, 2]}", 3),
            "s.yaml: shape.eps[1]: must be in [0.1, 1.9], got 2");
  EXPECT_EQ(ErrorOf("{type: superquadric, axes: [1, 0, 3], eps: [1, 1]}", 3),
            "s.yaml: shape.axes[1]: must be > 0, got 0");
  EXPECT_EQ(ErrorOf("{type: superquadric, axes: [1, 1, 3], eps: [1, 1], "
                    "powers: [1, 1, 1]}",
                    3),
            "s.yaml: shape.powers: unknown key (expected one of: type, axes, "
            "eps)");
}

TEST(ShapeYamlTest, PolytopeRoundTrip) {
  // The triangle x <= 1, y <= 1, -x - y <= 1 around the origin.
  const std::unique_ptr<Shape> shape = Read(
      "{type: polytope, normals: [[1, 0], [0, 1], [-1, -1]], "
      "offsets: [1, 1, 1], smoothing: 0.1}",
      2);
  const auto& p = dynamic_cast<const Polytope&>(*shape);
  EXPECT_EQ(p.num_planes(), 3);
  EXPECT_EQ(p.normals().col(2), Eigen::Vector2d(-1, -1));
  EXPECT_EQ(p.smoothing(), 0.1);
  EXPECT_EQ(Write(p),
            "{type: polytope, normals: [[1, 0], [0, 1], [-1, -1]], offsets: "
            "[1, 1, 1], smoothing: 0.1}");
  // Default smoothing; exact numbers back.
  const std::unique_ptr<Shape> cube = Read(
      "{type: polytope, normals: [[1, 0, 0], [-1, 0, 0], [0, 1, 0], "
      "[0, -1, 0], [0, 0, 1], [0, 0, -1]], offsets: [0.1, 0.2, 0.3, 0.4, "
      "0.5, 0.6]}",
      3);
  const auto& c = dynamic_cast<const Polytope&>(*cube);
  EXPECT_EQ(c.smoothing(), kDefaultPolytopeSmoothing);
  const std::unique_ptr<Shape> back = Read(Write(c), 3);
  const auto& b = dynamic_cast<const Polytope&>(*back);
  EXPECT_EQ(b.normals(), c.normals());
  EXPECT_EQ(b.offsets(), c.offsets());
  EXPECT_EQ(b.smoothing(), c.smoothing());
}

TEST(ShapeYamlTest, PolytopeErrors) {
  EXPECT_EQ(ErrorOf("{type: polytope, normals: [[1, 0], [0, 1], [-1, -1]], "
                    "offsets: [1, 1]}",
                    2),
            "s.yaml: shape.offsets: must have 3 numbers, got 2");
  EXPECT_EQ(ErrorOf("{type: polytope, normals: [[1, 0], [0, 1], [-1, -1]], "
                    "offsets: [1, 0, 1]}",
                    2),
            "s.yaml: shape.offsets[1]: must be > 0, got 0");
  EXPECT_EQ(ErrorOf("{type: polytope, normals: [[1, 0], [0, 1], [-1, -1]], "
                    "offsets: [1, 1, 1], smoothing: 2}",
                    2),
            "s.yaml: shape.smoothing: must be in [1e-04, 1], got 2");
  EXPECT_THAT(ErrorOf("{type: polytope, normals: [[1, 0, 0], [0, 1, 0], "
                      "[-1, -1, 0]], offsets: [1, 1, 1]}",
                      2),
              ::testing::StartsWith("s.yaml: shape.normals"));
  // Unbounded (no plane bounds -y): the core's check, on the field.
  EXPECT_THAT(ErrorOf("{type: polytope, normals: [[1, 0], [-1, 0], [0, 1]], "
                      "offsets: [1, 1, 1]}",
                      2),
              ::testing::StartsWith("s.yaml: shape: invalid shape: "));
}

TEST(ShapeYamlTest, TypeNames) {
  const std::vector<std::string> names = ShapeTypeNames();
  ASSERT_GE(names.size(), 2u);
  EXPECT_EQ(names[0], "sphere");
  EXPECT_EQ(names[1], "superellipsoid");
}

TEST(ShapeYamlTest, EmitNumbers) {
  YAML::Emitter out;
  const double values[3] = {0.5, -1, 1e20};
  EmitNumbers(values, 3, &out);
  EXPECT_STREQ(out.c_str(), "[0.5, -1, 1e+20]");
}

}  // namespace
}  // namespace dsavoid
