// `dsavoid field`, run as the real binary.

#include <cmath>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "cli_test_util.h"

namespace dsavoid {
namespace {

using ::testing::HasSubstr;
using testing::RunDsavoid;
using testing::RunResult;
using ::testing::StartsWith;
using testing::TempDir;

// One unit sphere at the origin, DS to (3, 0).
const char kSphereScene[] = R"(dimension: 2
ds: {type: linear, target: [3, 0], gain: [1, 1]}
obstacles:
  - {name: ball, center: [0, 0], shape: {type: sphere, radius: 1}}
)";

const char kPoints[] = "x1,x2\n0,2\n100,0\n";

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

std::vector<double> Numbers(const std::string& csv_line) {
  std::vector<double> values;
  std::istringstream row(csv_line);
  for (std::string cell; std::getline(row, cell, ',');) {
    values.push_back(std::stod(cell));
  }
  return values;
}

// Runs `args` in a folder holding scene.yaml and points.csv (and, if
// `existing_out`, an out.csv with "old") and checks the failure contract:
// exit code 2, `message` on stderr, nothing on stdout, no file created or
// changed.
void ExpectFailure(const std::string& scene, const std::string& points,
                   const std::string& args, const std::string& message,
                   bool existing_out = false) {
  TempDir dir;
  dir.Write("scene.yaml", scene);
  dir.Write("points.csv", points);
  if (existing_out) dir.Write("out.csv", "old\n");
  const std::vector<std::string> before = dir.Entries();
  const RunResult r = RunDsavoid(dir, args);
  EXPECT_EQ(r.exit_code, 2) << args;
  EXPECT_EQ(r.err, message + "\n") << args;
  EXPECT_EQ(r.out, "") << args;
  EXPECT_EQ(dir.Entries(), before) << args;
  if (existing_out) EXPECT_EQ(testing::ReadAll(dir.File("out.csv")), "old\n");
}

const char kArgs[] = "field --scene scene.yaml --points points.csv";
const char kArgsOut[] =
    "field --scene scene.yaml --points points.csv --out out.csv";

void ExpectSceneFailure(const std::string& scene, const std::string& message) {
  ExpectFailure(scene, kPoints, kArgsOut, message);
  ExpectFailure(scene, kPoints, kArgsOut, message, /*existing_out=*/true);
}

void ExpectPointsFailure(const std::string& points,
                         const std::string& message) {
  ExpectFailure(kSphereScene, points, kArgsOut, message);
}

TEST(FieldCommandTest, WritesTheFieldToStdout) {
  TempDir dir;
  dir.Write("scene.yaml", kSphereScene);
  dir.Write("points.csv", kPoints);
  const RunResult r = RunDsavoid(dir, kArgs);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  const std::vector<std::string> lines = Lines(r.out);
  ASSERT_EQ(lines.size(), 3u) << r.out;
  EXPECT_EQ(lines[0], "x1,x2,f1,f2,v1,v2,gamma_min");
  // At (0, 2): Gamma = 4, n = e2, lambda_1 = 3/4, lambda_2 = 5/4 (Eq. 6):
  // f = (3, -2) -> v = (5/4 * 3, 3/4 * -2).
  EXPECT_EQ(lines[1], "0,2,3,-2,3.75,-1.5,4");
  // Far away the modulation vanishes (up to 1e-4 = 1 / Gamma).
  const std::vector<double> far = Numbers(lines[2]);
  ASSERT_EQ(far.size(), 7u);
  EXPECT_EQ(far[2], -97.0);
  EXPECT_NEAR(far[4], -97.0, 97.0 * 2e-4);
  EXPECT_NEAR(far[5], 0.0, 1e-12);
  EXPECT_EQ(far[6], 10000.0);
  EXPECT_EQ(dir.Entries(),
            (std::vector<std::string>{"points.csv", "scene.yaml"}));
}

TEST(FieldCommandTest, WritesTheOutFileAtomically) {
  TempDir dir;
  dir.Write("scene.yaml", kSphereScene);
  dir.Write("points.csv", kPoints);
  dir.Write("out.csv", "old\n");
  const RunResult r = RunDsavoid(dir, std::string(kArgsOut) + " --time 1.5");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err, "");
  EXPECT_EQ(dir.Entries(),
            (std::vector<std::string>{"out.csv", "points.csv", "scene.yaml"}));
  const std::vector<std::string> lines =
      Lines(testing::ReadAll(dir.File("out.csv")));
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[1], "0,2,3,-2,3.75,-1.5,4");
}

TEST(FieldCommandTest, OutToStandardStreams) {
  TempDir dir;
  dir.Write("scene.yaml", kSphereScene);
  dir.Write("points.csv", kPoints);
  const RunResult plain = RunDsavoid(dir, kArgs);
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  for (const char* stream : {"-", "/dev/stdout"}) {
    const RunResult r =
        RunDsavoid(dir, std::string(kArgs) + " --out " + stream);
    ASSERT_EQ(r.exit_code, 0) << stream << r.err;
    EXPECT_EQ(r.out, plain.out) << stream;
    EXPECT_EQ(r.err, "");
  }
  const RunResult r =
      RunDsavoid(dir, std::string(kArgs) + " --out /dev/stderr");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err, plain.out);
  EXPECT_EQ(dir.Entries(),
            (std::vector<std::string>{"points.csv", "scene.yaml"}));
}

// Every DS type of the scene file is evaluated (MakeDynamics), with --time.
TEST(FieldCommandTest, EvaluatesNonLinearAndTimeVaryingDs) {
  TempDir dir;
  dir.Write("scene.yaml",
            "dimension: 2\nds: {type: expression, expressions: ['-x1 + t', "
            "'-3 * x2 * x1']}\n");
  dir.Write("points.csv", "x1,x2\n1,2\n");
  RunResult r = RunDsavoid(dir, std::string(kArgs) + " --time 2");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // No obstacles: v = f = (-1 + 2, -3 * 2 * 1).
  EXPECT_EQ(Lines(r.out).at(1), "1,2,1,-6,1,-6,inf");

  // The limit cycle of Fig. 3c at a point on its circle moves along it.
  dir.Write("scene.yaml",
            "dimension: 2\nds: {type: limit_cycle, radius: 1, speed: 1}\n");
  dir.Write("points.csv", "x1,x2\n1,0\n");
  r = RunDsavoid(dir, kArgs);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::vector<double> cycle = Numbers(Lines(r.out).at(1));
  ASSERT_EQ(cycle.size(), 7u);
  EXPECT_NEAR(cycle[2], 0.0, 1e-12);  // no radial component on the circle
  EXPECT_NE(cycle[3], 0.0);           // tangential
}

TEST(FieldCommandTest, ShortestExactDigits) {
  TempDir dir;
  dir.Write("scene.yaml",
            "dimension: 2\nds: {type: linear, target: [0, 0], gain: 1}\n");
  dir.Write("points.csv",
            "x1,x2\n0.1,0.3333333333333333\n0.10000000000000001,1e-7\n");
  const RunResult r = RunDsavoid(dir, kArgs);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // No obstacles: v = f and gamma_min = inf. The shortest digits that read
  // back to the same double (0.10000000000000001 is 0.1).
  EXPECT_EQ(Lines(r.out).at(1),
            "0.1,0.3333333333333333,-0.1,-0.3333333333333333,-0.1,"
            "-0.3333333333333333,inf");
  EXPECT_EQ(Lines(r.out).at(2), "0.1,1e-07,-0.1,-1e-07,-0.1,-1e-07,inf");
  EXPECT_EQ(Numbers(Lines(r.out).at(1))[1], 1.0 / 3.0);
}

// Points (N, 2) as .npy bytes, float64 C order.
std::string PointsNpy(const std::vector<double>& values) {
  std::string header = "{'descr': '<f8', 'fortran_order': False, 'shape': (" +
                       std::to_string(values.size() / 2) + ", 2), }";
  while ((10 + header.size() + 1) % 64 != 0) header += ' ';
  header += '\n';
  std::string bytes("\x93NUMPY\x01\x00", 8);
  bytes += static_cast<char>(header.size());
  bytes += '\0';
  bytes += header;
  bytes.append(reinterpret_cast<const char*>(values.data()),
               values.size() * sizeof(double));
  return bytes;
}

TEST(FieldCommandTest, NpyInAndOut) {
  TempDir dir;
  dir.Write("scene.yaml", kSphereScene);
  dir.Write("points.npy", PointsNpy({0, 2, 100, 0}));
  const RunResult r =
      RunDsavoid(dir,
                 "field --scene scene.yaml --points points.npy --out out.npy "
                 "--format npy");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string out = testing::ReadAll(dir.File("out.npy"));
  ASSERT_EQ(out.size(), 128u + 2 * 7 * 8);
  EXPECT_EQ(out.substr(10, 59),
            "{'descr': '<f8', 'fortran_order': False, 'shape': (2, 7), }");
  std::vector<double> row(7);
  std::memcpy(row.data(), out.data() + 128, 7 * 8);
  EXPECT_EQ(row, (std::vector<double>{0, 2, 3, -2, 3.75, -1.5, 4}));
  // The CSV reader does not take .npy bytes, nor the .npy reader CSV.
  ExpectFailure(kSphereScene, kPoints, std::string(kArgsOut) + " --format npy",
                "dsavoid: points.csv: (file): not a NumPy .npy file (no "
                "\\x93NUMPY magic)");
  ExpectFailure(kSphereScene, PointsNpy({0, 2, std::nan(""), 0}),
                std::string(kArgsOut) + " --format npy",
                "dsavoid: points.csv: row 2, column 1: x1 must be a finite "
                "number, got nan");
}

TEST(FieldCommandTest, ThreeAndSevenDimensions) {
  TempDir dir;
  dir.Write("s3.yaml", R"(dimension: 3
ds: {type: linear, target: [3, 0, 0], matrix: [[1, 0, 0], [0, 2, 0], [0, 0, 3]]}
obstacles:
  - center: [0, 0, 0]
    orientation: [1, 0, 0, 0]
    shape: {type: superellipsoid, axes: [1, 1, 1], powers: [1, 1, 1]}
)");
  dir.Write("p3.csv", "x1,x2,x3\n0,2,0\n");
  const RunResult r3 = RunDsavoid(dir, "field --scene s3.yaml --points p3.csv");
  ASSERT_EQ(r3.exit_code, 0) << r3.err;
  EXPECT_EQ(Lines(r3.out).at(0), "x1,x2,x3,f1,f2,f3,v1,v2,v3,gamma_min");
  EXPECT_EQ(Numbers(Lines(r3.out).at(1)),
            (std::vector<double>{0, 2, 0, 3, -4, 0, 3.75, -3, 0, 4}));

  dir.Write("s7.yaml", R"(dimension: 7
ds: {type: linear, gain: 1}
obstacles:
  - {center: [0, 0, 0, 0, 0, 0, 0], shape: {type: sphere, radius: 1}}
)");
  dir.Write("p7.csv", "x1,x2,x3,x4,x5,x6,x7\n0,2,0,0,0,0,0\n");
  const RunResult r7 = RunDsavoid(dir, "field --scene s7.yaml --points p7.csv");
  ASSERT_EQ(r7.exit_code, 0) << r7.err;
  // f = -x = (0, -2, 0, ...); on the normal, lambda_1 = 3/4.
  EXPECT_EQ(Numbers(Lines(r7.out).at(1)),
            (std::vector<double>{0, 2,    0, 0, 0, 0, 0,  //
                                 0, -2,   0, 0, 0, 0, 0,  //
                                 0, -1.5, 0, 0, 0, 0, 0, 4}));
}

// Many points (several parsing and formatting chunks, blank lines among
// them): the CSV and the .npy paths give the same numbers, each point's row
// as a one-point run gives it.
TEST(FieldCommandTest, LargeInputsCsvAndNpyAgree) {
  TempDir dir;
  dir.Write("scene.yaml", kSphereScene);
  std::string csv = "x1,x2\n";
  std::vector<double> values;
  for (int j = 0; j < 30000; ++j) {
    const double x = -5.0 + j * (10.0 / 30000), y = 1.5 - j % 7 * 0.5;
    values.insert(values.end(), {x, y});
    char line[64];
    std::snprintf(line, sizeof(line), "%.17g,%.17g\n", x, y);
    csv += line;
    if (j % 1000 == 0) csv += "\n";
  }
  dir.Write("points.csv", csv);
  dir.Write("points.npy", PointsNpy(values));
  ASSERT_EQ(RunDsavoid(dir, std::string(kArgsOut)).exit_code, 0);
  ASSERT_EQ(RunDsavoid(dir,
                       "field --scene scene.yaml --points points.npy --out "
                       "out.npy --format npy")
                .exit_code,
            0);
  const std::vector<std::string> lines =
      Lines(testing::ReadAll(dir.File("out.csv")));
  const std::string npy = testing::ReadAll(dir.File("out.npy"));
  ASSERT_EQ(lines.size(), 30001u);
  ASSERT_EQ(npy.size(), 128u + 30000 * 7 * 8);
  for (size_t j : {size_t{0}, size_t{1}, size_t{14999}, size_t{29999}}) {
    std::vector<double> row(7);
    std::memcpy(row.data(), npy.data() + 128 + j * 7 * 8, 7 * 8);
    EXPECT_EQ(Numbers(lines[j + 1]), row) << j;
    dir.Write("one.csv",
              "x1,x2\n" +
                  lines[j + 1].substr(
                      0, lines[j + 1].find(',', lines[j + 1].find(',') + 1)) +
                  "\n");
    const RunResult one =
        RunDsavoid(dir, "field --scene scene.yaml --points one.csv");
    EXPECT_EQ(Lines(one.out).at(1), lines[j + 1]) << j;
  }
}

TEST(FieldCommandTest, DefaultSceneOfTheRunScript) {
  TempDir dir;
  const std::string root = DSAVOID_SOURCE_DIR;
  const RunResult r =
      RunDsavoid(dir, "field --scene '" + root +
                          "/configs/scenes/default.yaml' --points '" + root +
                          "/data/default_points.csv' --out field.csv");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::vector<std::string> lines =
      Lines(testing::ReadAll(dir.File("field.csv")));
  ASSERT_GT(lines.size(), 20u);
  EXPECT_EQ(lines[0], "x1,x2,f1,f2,v1,v2,gamma_min");
  for (size_t i = 1; i < lines.size(); ++i) {
    // Every default point lies outside the obstacles.
    const double gamma = std::stod(lines[i].substr(lines[i].rfind(',') + 1));
    EXPECT_GT(gamma, 1.0) << lines[i];
    EXPECT_EQ(lines[i].find("nan"), std::string::npos) << lines[i];
  }
}

// --- bad input: exit 2, one message, no output file ------------------------

TEST(FieldCommandErrorTest, UnknownKeys) {
  ExpectSceneFailure(std::string(kSphereScene) + "colour: red\n",
                     "dsavoid: scene.yaml: colour: unknown key (expected one "
                     "of: version, description, dimension, ds, "
                     "obstacles_file, obstacles, modulation, simulation)");
  ExpectSceneFailure(
      "dimension: 2\nds: {type: linear, gain: 1}\nobstacles:\n  - {center: "
      "[0, 0], shape: {type: sphere, radius: 1}, size: 2}\n",
      "dsavoid: scene.yaml: obstacles[0].size: unknown key (expected one of: "
      "name, center, orientation, shape, safety_factor, reactivity, "
      "tail_effect, velocity)");
}

TEST(FieldCommandErrorTest, WrongLengths) {
  ExpectSceneFailure(
      "dimension: 2\nds: {type: linear, target: [3, 0, 0], gain: 1}\n",
      "dsavoid: scene.yaml: ds.target: must have 2 numbers, got 3");
  ExpectSceneFailure(
      "dimension: 2\nds: {type: linear, gain: 1}\nobstacles:\n  - {center: "
      "[0], shape: {type: sphere, radius: 1}}\n",
      "dsavoid: scene.yaml: obstacles[0].center: must have 2 numbers, got 1");
}

TEST(FieldCommandErrorTest, SafetyFactorBelowOne) {
  ExpectSceneFailure(
      "dimension: 2\nds: {type: linear, gain: 1}\nobstacles:\n"
      "  - {center: [0, 0], shape: {type: sphere, radius: 1}}\n"
      "  - {center: [5, 0], shape: {type: sphere, radius: 1}, "
      "safety_factor: 0.5}\n",
      "dsavoid: scene.yaml: obstacles[1].safety_factor: must be >= 1, got "
      "0.5");
}

TEST(FieldCommandErrorTest, ReactivityNotPositive) {
  ExpectSceneFailure(
      "dimension: 2\nds: {type: linear, gain: 1}\nobstacles:\n"
      "  - {center: [0, 0], shape: {type: sphere, radius: 1}, reactivity: "
      "0}\n",
      "dsavoid: scene.yaml: obstacles[0].reactivity: must be > 0, got 0");
}

TEST(FieldCommandErrorTest, NonFiniteNumbers) {
  ExpectSceneFailure(
      "dimension: 2\nds: {type: linear, gain: 1}\nobstacles:\n"
      "  - {center: [0, .nan], shape: {type: sphere, radius: 1}}\n",
      "dsavoid: scene.yaml: obstacles[0].center[1]: must be a finite number, "
      "got '.nan'");
  ExpectSceneFailure(
      "dimension: 2\nds: {type: linear, gain: 1}\nobstacles:\n"
      "  - {center: [0, 0], shape: {type: sphere, radius: .inf}}\n",
      "dsavoid: scene.yaml: obstacles[0].shape.radius: must be a finite "
      "number, got '.inf'");
  ExpectPointsFailure("x1,x2\n1,nan\n",
                      "dsavoid: points.csv: line 2, column 2: x2 must be a "
                      "finite number, got 'nan'");
  // A nominal velocity that overflows.
  ExpectFailure("dimension: 2\nds: {type: linear, gain: 1e300}\n",
                "x1,x2\n1,2\n1e300,0\n", kArgsOut,
                "dsavoid: points.csv: point 2 (1e+300, 0): the nominal "
                "velocity is not finite there");
}

TEST(FieldCommandErrorTest, DimensionMismatch) {
  ExpectSceneFailure(
      "dimension: 2\nds: {type: linear, gain: 1}\nobstacles:\n"
      "  - {center: [0, 0], shape: {type: superellipsoid, axes: [1, 1, 1]}}\n",
      "dsavoid: scene.yaml: obstacles[0].shape.axes: must have 2 numbers, got "
      "3");
  ExpectPointsFailure("x1,x2,x3\n1,2,3\n",
                      "dsavoid: points.csv: line 1: header must be 'x1,x2', "
                      "got 'x1,x2,x3'");
}

TEST(FieldCommandErrorTest, MissingFiles) {
  ExpectFailure(kSphereScene, kPoints,
                "field --scene nothere.yaml --points points.csv --out out.csv",
                "dsavoid: nothere.yaml: (file): cannot read: No such file or "
                "directory");
  ExpectFailure(kSphereScene, kPoints,
                "field --scene scene.yaml --points nothere.csv --out out.csv",
                "dsavoid: nothere.csv: (file): cannot read: No such file or "
                "directory");
  ExpectFailure(std::string(kSphereScene) + "obstacles_file: extra.yaml\n",
                kPoints, kArgsOut,
                "dsavoid: scene.yaml: obstacles_file: 'extra.yaml': cannot "
                "read: No such file or directory");
  ExpectFailure(kSphereScene, kPoints,
                "field --scene scene.yaml --points points.csv --out "
                "no/dir/out.csv",
                "dsavoid: no/dir/out.csv: (file): cannot create: No such file "
                "or directory");
}

TEST(FieldCommandErrorTest, MalformedCsv) {
  ExpectPointsFailure("x,y\n1,2\n",
                      "dsavoid: points.csv: line 1: header must be 'x1,x2', "
                      "got 'x,y'");
  ExpectPointsFailure("x1,x2\n1,2\n3,4,5\n",
                      "dsavoid: points.csv: line 3: expected 2 values "
                      "(x1,x2), got 3");
  ExpectPointsFailure("x1,x2\n1,two\n",
                      "dsavoid: points.csv: line 2, column 2: x2 must be a "
                      "finite number, got 'two'");
  ExpectPointsFailure("",
                      "dsavoid: points.csv: (file): empty, expected the "
                      "header 'x1,x2' and one point per line");
  ExpectPointsFailure("x1,x2\n",
                      "dsavoid: points.csv: (file): no points after the "
                      "header 'x1,x2'");
  // A bad line deep in a large file (its own parsing chunk, blank lines
  // before it): named by its line number, no output file.
  std::string large = "x1,x2\n";
  for (int j = 0; j < 40000; ++j) {
    large += j == 35000 ? "1,2,\n" : "0.12345678901234567,2\n";
    if (j % 100 == 0) large += "\n";
  }
  ExpectFailure(kSphereScene, large, kArgsOut,
                "dsavoid: points.csv: line 35352: expected 2 values (x1,x2), "
                "got 3",
                /*existing_out=*/true);
}

TEST(FieldCommandErrorTest, MalformedYaml) {
  TempDir dir;
  dir.Write("scene.yaml", "dimension: [2\n");
  dir.Write("points.csv", kPoints);
  const RunResult r = RunDsavoid(dir, kArgsOut);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, StartsWith("dsavoid: scene.yaml: line "));
  EXPECT_THAT(r.err, HasSubstr("YAML syntax error"));
  EXPECT_EQ(dir.Entries(),
            (std::vector<std::string>{"points.csv", "scene.yaml"}));
}

TEST(FieldCommandErrorTest, BadDsDefinition) {
  ExpectSceneFailure(
      "dimension: 2\nds: {type: expression, expressions: ['-x1', 'x2 +* "
      "2']}\n",
      "dsavoid: scene.yaml: ds.expressions[1]: muParser: Unexpected operator "
      "\"*\" found at position 4 in \"x2 +* 2\"");
  ExpectSceneFailure(
      "dimension: 2\nds: {type: expression, expressions: ['-x1', '-x2', "
      "'-x3']}\n",
      "dsavoid: scene.yaml: ds.expressions: must have 2 formulas (one per "
      "component), got 3");
}

TEST(FieldCommandErrorTest, BadFlags) {
  const std::string usage = "\nRun 'dsavoid --help' for usage.";
  ExpectFailure(kSphereScene, kPoints, "field --points points.csv",
                "dsavoid: command line: --scene is required" + usage);
  ExpectFailure(kSphereScene, kPoints, "field --scene scene.yaml",
                "dsavoid: command line: --points is required" + usage);
  ExpectFailure(kSphereScene, kPoints, std::string(kArgsOut) + " --time nan",
                "dsavoid: command line: --time: must be a finite number, got "
                "nan");
  ExpectFailure(kSphereScene, kPoints, std::string(kArgsOut) + " --time inf",
                "dsavoid: command line: --time: must be a finite number, got "
                "inf");
  TempDir dir;
  dir.Write("scene.yaml", kSphereScene);
  dir.Write("points.csv", kPoints);
  for (const std::string extra : {" --time abc", " --speed 2", " extra"}) {
    const RunResult r = RunDsavoid(dir, kArgsOut + extra);
    EXPECT_EQ(r.exit_code, 2) << extra;
    EXPECT_THAT(r.err, StartsWith("dsavoid: command line: ")) << extra;
    EXPECT_EQ(dir.Entries(),
              (std::vector<std::string>{"points.csv", "scene.yaml"}));
  }
}

}  // namespace
}  // namespace dsavoid
