#include "dsavoid/library/object_library.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "common/temp_dir.h"
#include "dsavoid/core/superellipsoid.h"
#include "dsavoid/io/csv.h"
#include "dsavoid/io/yaml_error.h"

namespace dsavoid {
namespace {

using ::testing::HasSubstr;
using testing::TempDir;

const char kMug[] = R"(name: mug
source: "paper Fig. 9"
envelope:
  center: [0, 0, 0]
  shape: {type: superellipsoid, axes: [0.05, 0.05, 0.05], powers: [2, 4, 2],
          axes_negative: [0.05, 0.08, 0.05], powers_negative: [2, 1, 2]}
preferences: {safety_factor: [1.2, 1.3, 1.4], reactivity: 2, tail_effect: false}
descriptor: {from: envelope, samples: 500}
)";

// The message of the YamlError thrown by parsing `text` as entry "e.yaml".
std::string ParseError(const std::string& text,
                       const std::string& folder = ".") {
  try {
    ParseLibraryEntry(text, "e.yaml", folder);
  } catch (const YamlError& e) {
    return e.what();
  }
  return "(no error)";
}

// A points CSV (x, y, z, nx, ny, nz) with `n` points on the unit sphere.
std::string SpherePoints(int n, double normal_scale = 1.0) {
  Eigen::MatrixXd rows(n, 6);
  for (int k = 0; k < n; ++k) {
    const double z = -1.0 + 2.0 * (k + 0.5) / n;
    const double phi = 2.399963 * k;
    const double r = std::sqrt(1 - z * z);
    const Eigen::Vector3d p(r * std::cos(phi), r * std::sin(phi), z);
    rows.row(k) << p.transpose(), normal_scale * p.transpose();
  }
  return FormatCsv(NumberedColumns("x", 6), rows);
}

TEST(ObjectLibraryTest, ParsesEveryField) {
  const LibraryEntry e = ParseLibraryEntry(kMug, "mug.yaml", ".");
  EXPECT_EQ(e.name, "mug");
  EXPECT_EQ(e.source, "paper Fig. 9");
  EXPECT_EQ(e.file, "mug.yaml");
  EXPECT_EQ(e.envelope_O.shape().type_name(), "superellipsoid");
  ASSERT_TRUE(e.preferences.safety_factor);
  EXPECT_EQ(*e.preferences.safety_factor, Eigen::Vector3d(1.2, 1.3, 1.4));
  EXPECT_EQ(*e.preferences.reactivity, 2.0);
  EXPECT_FALSE(*e.preferences.tail_effect);
  EXPECT_EQ(e.descriptor.from, DescriptorSource::kEnvelope);
  EXPECT_EQ(e.descriptor.samples, 500);
  // The envelope itself keeps the defaults: preferences are apart.
  EXPECT_EQ(e.envelope_O.safety_factor(), Eigen::VectorXd::Ones(3));
}

TEST(ObjectLibraryTest, DefaultsWhenOptionalKeysAreAbsent) {
  const LibraryEntry e = ParseLibraryEntry(
      "name: ball\nenvelope: {center: [0, 0, 0], shape: {type: sphere, "
      "radius: 0.1}}\n",
      "ball.yaml", ".");
  EXPECT_TRUE(e.preferences.empty());
  EXPECT_EQ(e.descriptor.from, DescriptorSource::kEnvelope);
  EXPECT_EQ(e.descriptor.samples, 2000);
  EXPECT_TRUE(e.source.empty());
}

TEST(ObjectLibraryTest, WritesAndReadsBackExactly) {
  const LibraryEntry e = ParseLibraryEntry(kMug, "mug.yaml", ".");
  const std::string yaml = LibraryEntryToYaml(e);
  const LibraryEntry back = ParseLibraryEntry(yaml, "back.yaml", ".");
  EXPECT_EQ(LibraryEntryToYaml(back), yaml);
  const auto& s = dynamic_cast<const Superellipsoid&>(back.envelope_O.shape());
  EXPECT_EQ(s.axes_negative(), (std::vector<double>{0.05, 0.08, 0.05}));
  EXPECT_EQ(s.powers(), (std::vector<double>{2, 4, 2}));
  EXPECT_EQ(*back.preferences.safety_factor, *e.preferences.safety_factor);
  EXPECT_EQ(back.source, e.source);
}

TEST(ObjectLibraryTest, PlacedObstacleComposesPoseAndPreferences) {
  LibraryEntry e = ParseLibraryEntry(
      "name: box\nenvelope: {center: [0, 0, -0.1], shape: {type: sphere, "
      "radius: 0.1}}\npreferences: {safety_factor: 1.5, reactivity: 3}\n",
      "box.yaml", ".");
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() =
      Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  pose.translation() = Eigen::Vector3d(1, 2, 3);
  const Obstacle<Eigen::Dynamic> o = e.PlacedObstacle(pose, "box0");
  EXPECT_EQ(o.name(), "box0");
  // R_x(90 deg) takes (0, 0, -0.1) to (0, 0.1, 0).
  EXPECT_NEAR((o.center() - Eigen::Vector3d(1, 2.1, 3)).norm(), 0, 1e-15);
  EXPECT_NEAR((o.rotation() - pose.linear()).norm(), 0, 1e-15);
  EXPECT_EQ(o.safety_factor(), Eigen::VectorXd::Constant(3, 1.5));
  EXPECT_EQ(o.reactivity(), 3.0);
  EXPECT_TRUE(o.tail_effect());
  Eigen::Isometry3d bad = pose;
  bad.translation()[0] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(e.PlacedObstacle(bad, "x"), std::invalid_argument);
  bad = pose;
  bad.linear() *= 2.0;
  EXPECT_THROW(e.PlacedObstacle(bad, "x"), std::invalid_argument);
}

TEST(ObjectLibraryTest, RejectsBadEntries) {
  const std::string env =
      "envelope: {center: [0, 0, 0], shape: {type: sphere, radius: 1}}\n";
  EXPECT_THAT(ParseError(env),
              HasSubstr("e.yaml: name: required key is missing"));
  EXPECT_THAT(ParseError("name: a\n"),
              HasSubstr("e.yaml: envelope: required key is missing"));
  EXPECT_THAT(ParseError("name: 'a b'\n" + env),
              HasSubstr("e.yaml: name: must be"));
  EXPECT_THAT(ParseError("name: ../x\n" + env),
              HasSubstr("e.yaml: name: must be"));
  EXPECT_THAT(ParseError("name: a\ncolour: red\n" + env),
              HasSubstr("e.yaml: colour: unknown key"));
  EXPECT_THAT(ParseError("name: a\nenvelope: {center: [0, 0, .nan], shape: "
                         "{type: sphere, radius: 1}}\n"),
              HasSubstr("e.yaml: envelope.center[2]:"));
  EXPECT_THAT(ParseError("name: a\nenvelope: {center: [0, 0, 0], shape: "
                         "{type: sphere, radius: .inf}}\n"),
              HasSubstr("e.yaml: envelope.shape.radius:"));
  EXPECT_THAT(ParseError("name: a\nenvelope: {center: [0, 0, 0], shape: "
                         "{type: cube, size: 1}}\n"),
              HasSubstr("e.yaml: envelope.shape.type:"));
  EXPECT_THAT(ParseError("name: a\nenvelope: {center: [0, 0], shape: "
                         "{type: sphere, radius: 1}}\n"),
              HasSubstr("e.yaml: envelope.center:"));
  EXPECT_THAT(ParseError("name: a\nenvelope: 3\n"),
              HasSubstr("e.yaml: envelope: must be an obstacle mapping"));
  EXPECT_THAT(
      ParseError("name: a\nenvelope: {center: [0, 0, 0], "
                 "safety_factor: 2, shape: {type: sphere, radius: 1}}\n"),
      HasSubstr("e.yaml: envelope.safety_factor: not allowed in a "
                "library envelope (set it under 'preferences')"));
  EXPECT_THAT(
      ParseError("name: a\n" + env + "preferences: {safety_factor: 0.5}\n"),
      HasSubstr("e.yaml: preferences.safety_factor: must be >= 1"));
  EXPECT_THAT(ParseError("name: a\n" + env +
                         "preferences: {safety_factor: [1, 2, .nan]}\n"),
              HasSubstr("e.yaml: preferences.safety_factor[2]:"));
  EXPECT_THAT(ParseError("name: a\n" + env + "preferences: {reactivity: 0}\n"),
              HasSubstr("e.yaml: preferences.reactivity: must be > 0"));
  EXPECT_THAT(ParseError("name: a\n" + env + "preferences: {kappa: 1}\n"),
              HasSubstr("e.yaml: preferences.kappa: unknown key"));
  EXPECT_THAT(ParseError("name: a\n" + env + "descriptor: {from: vfh}\n"),
              HasSubstr("e.yaml: descriptor.from: must be 'envelope' or "
                        "'points', got 'vfh'"));
  EXPECT_THAT(ParseError("name: a\n" + env +
                         "descriptor: {from: envelope, samples: 5}\n"),
              HasSubstr("e.yaml: descriptor.samples: must be between 100"));
  EXPECT_THAT(ParseError("name: a\n" + env + "descriptor: {from: points}\n"),
              HasSubstr("e.yaml: descriptor.points: required key is missing"));
  EXPECT_THAT(ParseError("name: a\n" + env +
                         "descriptor: {from: points, points: nope.csv}\n"),
              HasSubstr("e.yaml: descriptor.points: points file './nope.csv' "
                        "not found"));
  {
    const TempDir dir;
    std::filesystem::create_directories(dir.File("folder.csv"));
    EXPECT_THAT(ParseError("name: a\n" + env +
                               "descriptor: {from: points, points: "
                               "folder.csv}\n",
                           dir.path()),
                HasSubstr("folder.csv' is a directory"));
  }
  EXPECT_THAT(ParseError("name: a\n" + env +
                         "descriptor: {from: points, points: /etc/passwd}\n"),
              HasSubstr("e.yaml: descriptor.points: must be a file name"));
  EXPECT_THAT(ParseError("name: [a\n"), HasSubstr("e.yaml: line"));
}

TEST(ObjectLibraryTest, ReadsAndChecksPointsFiles) {
  TempDir dir;
  dir.Write("good.csv", SpherePoints(200));
  dir.Write("few.csv", SpherePoints(50));
  dir.Write("zero.csv", SpherePoints(200, 0.0));
  dir.Write("nan.csv", "x1,x2,x3,x4,x5,x6\n0,0,nan,0,0,1\n");
  const std::string env =
      "name: a\nenvelope: {center: [0, 0, 0], shape: {type: sphere, radius: "
      "1}}\ndescriptor: {from: points, points: ";
  const LibraryEntry e =
      ParseLibraryEntry(env + "good.csv}\n", "e.yaml", dir.path());
  EXPECT_EQ(e.descriptor.points_O.cols(), 200);
  EXPECT_EQ(e.descriptor.points_file, "good.csv");
  EXPECT_NEAR((e.descriptor.points_O - e.descriptor.normals_O).norm(), 0,
              1e-12);
  const SurfaceSamples s = DescriptorSamples(e);
  EXPECT_EQ(s.points, e.descriptor.points_O);
  EXPECT_THAT(ParseError(env + "few.csv}\n", dir.path()),
              HasSubstr("has 50 points, at least 100 are needed"));
  EXPECT_THAT(ParseError(env + "zero.csv}\n", dir.path()),
              HasSubstr("point 0 (line 2): normal must have length about 1"));
  try {
    ParseLibraryEntry(env + "nan.csv}\n", "e.yaml", dir.path());
    ADD_FAILURE() << "no error";
  } catch (const InputError& error) {
    EXPECT_THAT(error.what(), HasSubstr("nan.csv: line 2"));
  }
}

TEST(ObjectLibraryTest, EnvelopeSamplesLieOnTheSurfaceWithOutwardNormals) {
  const LibraryEntry e = ParseLibraryEntry(kMug, "mug.yaml", ".");
  const SurfaceSamples s = DescriptorSamples(e, 4);
  ASSERT_EQ(s.points.cols(), 500);
  for (Eigen::Index k = 0; k < s.points.cols(); ++k) {
    const Eigen::Vector3d p = s.points.col(k);
    EXPECT_NEAR(e.envelope_O.shape().Gamma(p), 1.0, 1e-9);
    EXPECT_NEAR(s.normals.col(k).norm(), 1.0, 1e-12);
    EXPECT_GT(s.normals.col(k).dot(p), 0.0);
  }
  // Deterministic for one seed.
  EXPECT_EQ(DescriptorSamples(e, 4).points, s.points);
}

TEST(ObjectLibraryTest, LoadsAFolderSortedAndRejectsDuplicates) {
  TempDir dir;
  dir.Write("mug.yaml", kMug);
  dir.Write("ball.yaml",
            "name: ball\nenvelope: {center: [0, 0, 0], shape: {type: sphere, "
            "radius: 0.1}}\n");
  dir.Write("notes.txt", "not an entry");
  const ObjectLibrary library = ObjectLibrary::Load(dir.path());
  ASSERT_EQ(library.size(), 2);
  EXPECT_EQ(library.entry(0).name, "ball");
  EXPECT_EQ(library.entry(1).name, "mug");
  EXPECT_EQ(library.Find("mug"), 1);
  EXPECT_EQ(library.Find("cup"), -1);
  EXPECT_THROW(library.entry(2), std::invalid_argument);

  dir.Write("cup.yaml", kMug);  // name mug in cup.yaml
  EXPECT_THAT([&] { ObjectLibrary::Load(dir.path()); },
              ::testing::ThrowsMessage<YamlError>(HasSubstr(
                  "cup.yaml: name: must be the file name without .yaml "
                  "('cup'), got 'mug'")));
  std::filesystem::remove(dir.File("cup.yaml"));
  std::filesystem::create_directory(dir.File("sub"));
  dir.Write("sub/mug.yaml", kMug);
  EXPECT_EQ(ObjectLibrary::Load(dir.path()).size(), 2);  // not recursive

  ObjectLibrary copy = library;
  EXPECT_THROW(copy.Add(library.entry(0)), std::invalid_argument);
  EXPECT_THAT([&] { ObjectLibrary::Load(dir.File("missing")); },
              ::testing::ThrowsMessage<InputError>(
                  HasSubstr("missing: (file): library folder not found")));
}

TEST(ObjectLibraryTest, SavesAtomicallyAndRefusesToOverwrite) {
  TempDir dir;
  dir.Write("pts.csv", SpherePoints(150));
  LibraryEntry e = ParseLibraryEntry(
      "name: orb\nenvelope: {center: [0, 0, 0], shape: {type: sphere, radius: "
      "1}}\ndescriptor: {from: points, points: pts.csv}\n",
      "orb.yaml", dir.path());
  e.descriptor.points_file = "orb_points.csv";
  TempDir out;
  SaveLibraryEntry(out.path(), e, false);
  const LibraryEntry back = LoadLibraryEntry(out.File("orb.yaml"));
  EXPECT_EQ(back.descriptor.points_O, e.descriptor.points_O);
  EXPECT_NEAR((back.descriptor.normals_O - e.descriptor.normals_O).norm(), 0,
              1e-14);
  EXPECT_THAT([&] { SaveLibraryEntry(out.path(), e, false); },
              ::testing::ThrowsMessage<InputError>(HasSubstr(
                  "orb.yaml: (file): library entry 'orb' exists (--force "
                  "replaces it)")));
  e.source = "again";
  SaveLibraryEntry(out.path(), e, true);
  EXPECT_EQ(LoadLibraryEntry(out.File("orb.yaml")).source, "again");
  // A missing folder: nothing written, no temporary left.
  EXPECT_THROW(SaveLibraryEntry(out.File("nope"), e, false), InputError);
  int files = 0;
  for (const auto& item : std::filesystem::directory_iterator(out.path())) {
    (void)item;
    ++files;
  }
  EXPECT_EQ(files, 2);
  e.name = "bad name";
  EXPECT_THROW(SaveLibraryEntry(out.path(), e, true), std::invalid_argument);
}

// --- the shipped library (configs/library) -------------------------------

std::string ShippedLibrary() {
  return std::string(DSAVOID_SOURCE_DIR) + "/configs/library";
}

// Gamma of the paper's equations, in O.
double PaperDrawer(const Eigen::Vector3d& x) {  // Fig. 9
  return std::pow(x[0] / 0.4, 4) + std::pow(x[1] / 0.4, 8) +
         std::pow(x[2] / 0.6, 4);
}
double PaperMug(const Eigen::Vector3d& x) {  // Fig. 9
  return x[1] > 0 ? std::pow(x[0] / 0.05, 4) + std::pow(x[1] / 0.05, 8) +
                        std::pow(x[2] / 0.05, 4)
                  : std::pow(x[0] / 0.05, 4) + std::pow(x[1] / 0.08, 2) +
                        std::pow(x[2] / 0.05, 4);
}
double PaperBox(const Eigen::Vector3d& x) {  // Sec. 8.3.1
  return std::pow(x[0] / 0.092, 4) + std::pow(x[1] / 0.23, 4) +
         std::pow(x[2] / 0.27, 4);
}
double PaperTable(const Eigen::Vector3d& x) {  // Sec. 8.3.1, about z_o
  return std::pow(x[0] / 3, 6) + std::pow(x[1] / 3, 6) +
         std::pow(x[2] / 0.01, 4);
}

TEST(ShippedLibraryTest, EveryEntryLoadsAndIsUsable) {
  const ObjectLibrary library = ObjectLibrary::Load(ShippedLibrary());
  for (const char* name : {"box", "can", "carton", "drawer", "mug", "table"}) {
    EXPECT_GE(library.Find(name), 0) << name;
  }
  for (const LibraryEntry& e : library.entries()) {
    SCOPED_TRACE(e.name);
    EXPECT_FALSE(e.source.empty());
    EXPECT_EQ(e.envelope_O.dimension(), 3);
    // The reference point is inside.
    EXPECT_LT(e.envelope_O.Gamma(e.envelope_O.center()), 1.0);
    const SurfaceSamples s = DescriptorSamples(e);
    ASSERT_GE(s.points.cols(), kMinDescriptorSamples);
    ASSERT_EQ(s.normals.cols(), s.points.cols());
    // Every sample is inside or on the envelope (the envelope encloses
    // the object) and has a unit normal.
    for (Eigen::Index k = 0; k < s.points.cols(); ++k) {
      EXPECT_LE(e.envelope_O.Gamma(s.points.col(k)), 1.0 + 1e-9) << k;
      EXPECT_NEAR(s.normals.col(k).norm(), 1.0, 1e-12);
    }
    // Written and read back, the entry is the same.
    TempDir dir;
    if (e.descriptor.from == DescriptorSource::kEnvelope) {
      EXPECT_EQ(LibraryEntryToYaml(ParseLibraryEntry(LibraryEntryToYaml(e),
                                                     "x.yaml", dir.path())),
                LibraryEntryToYaml(e));
    }
  }
}

TEST(ShippedLibraryTest, PaperEntriesHaveThePapersGamma) {
  const ObjectLibrary library = ObjectLibrary::Load(ShippedLibrary());
  struct Case {
    const char* name;
    double (*gamma)(const Eigen::Vector3d&);
    Eigen::Vector3d scale;  // half extents, for the random points
    std::vector<Eigen::Vector3d> on_surface;
  };
  const double h = std::pow(0.5, 0.25);  // (h)^4 = 1/2
  const std::vector<Case> cases = {
      {"drawer",
       &PaperDrawer,
       Eigen::Vector3d(0.4, 0.4, 0.6),
       {{0.4, 0, 0},
        {0, -0.4, 0},
        {0, 0, 0.6},
        {0.4 * h, 0, -0.6 * h},
        {0, 0.4 * std::pow(0.5, 0.125), 0.6 * h}}},
      {"mug",
       &PaperMug,
       Eigen::Vector3d(0.05, 0.08, 0.05),
       {{0.05, 0, 0},
        {0, 0.05, 0},
        {0, -0.08, 0},
        {0, 0, -0.05},
        {0.05 * h, -0.08 * std::sqrt(0.5), 0},
        {0, 0.05 * std::pow(0.5, 0.125), 0.05 * h}}},
      {"box",
       &PaperBox,
       Eigen::Vector3d(0.092, 0.23, 0.27),
       {{0.092, 0, 0}, {0, -0.23, 0}, {0, 0, 0.27}}},
      {"table",
       &PaperTable,
       Eigen::Vector3d(3, 3, 0.01),
       {{3, 0, 0}, {0, -3, 0}, {0, 0, 0.01}}},
  };
  std::mt19937_64 random(5);
  std::uniform_real_distribution<double> uniform(-1.5, 1.5);
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const int index = library.Find(c.name);
    ASSERT_GE(index, 0);
    const Obstacle<Eigen::Dynamic>& envelope = library.entry(index).envelope_O;
    for (const Eigen::Vector3d& x : c.on_surface) {
      EXPECT_NEAR(c.gamma(x), 1.0, 1e-12) << x.transpose();
      EXPECT_NEAR(envelope.Gamma(x), 1.0, 1e-12) << x.transpose();
    }
    // The same function everywhere, not only at those points.
    for (int k = 0; k < 1000; ++k) {
      const Eigen::Vector3d x(uniform(random) * c.scale[0],
                              uniform(random) * c.scale[1],
                              uniform(random) * c.scale[2]);
      const double paper = c.gamma(x);
      EXPECT_NEAR(envelope.Gamma(x), paper, 1e-12 * std::max(1.0, paper))
          << x.transpose();
    }
  }
  // The paper's preferences (Sec. 8.3.1).
  EXPECT_EQ(*library.entry(library.Find("box")).preferences.safety_factor,
            Eigen::Vector3d(2.5, 1.5, 1.2));
  EXPECT_EQ(*library.entry(library.Find("table")).preferences.safety_factor,
            Eigen::Vector3d::Constant(1.3));
}

}  // namespace
}  // namespace dsavoid
