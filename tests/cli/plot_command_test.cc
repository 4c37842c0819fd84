// `dsavoid plot` (and `simulate --plot`), run as the real binary.

#include <algorithm>
#include <cstdint>
#include <filesystem>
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
using testing::TempDir;

// Paper Fig. 4a in small: the asymmetric obstacle, linear DS to (3, 0).
const char kScene[] = R"(dimension: 2
ds: {type: linear, target: [3, 0], gain: [1, 1]}
obstacles:
  - name: asymmetric
    center: [0, 0]
    shape: {type: superellipsoid, axes: [1, 2], powers: [1, 1],
            axes_negative: [3, 2], powers_negative: [2, 1]}
    safety_factor: 1.2
simulation:
  dt: 0.05
  duration: 10
  starts: [[-6, 0], [-6, 2]]
)";

// A 3-D scene for slices.
const char kScene3d[] = R"(dimension: 3
ds: {type: linear, target: [3, 0, 0], gain: 1}
obstacles:
  - {center: [0, 0, 0], shape: {type: sphere, radius: 1}}
simulation:
  dt: 0.05
  duration: 5
  starts: [[-3, 0.2, 0.1]]
)";

struct PngSize {
  bool valid = false;
  std::uint32_t width = 0;
  std::uint32_t height = 0;
};

// Checks the PNG signature and reads the IHDR size.
PngSize ReadPngSize(const std::string& bytes) {
  PngSize size;
  const std::string signature = "\x89PNG\r\n\x1a\n";
  if (bytes.size() < 24 || bytes.compare(0, 8, signature) != 0 ||
      bytes.compare(12, 4, "IHDR") != 0) {
    return size;
  }
  const auto be32 = [&](size_t i) {
    return (static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[i]))
            << 24) |
           (static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[i + 1]))
            << 16) |
           (static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[i + 2]))
            << 8) |
           static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[i + 3]));
  };
  size.valid = true;
  size.width = be32(16);
  size.height = be32(20);
  return size;
}

std::vector<std::string> Files(const TempDir& dir) {
  std::vector<std::string> names;
  for (const auto& entry : std::filesystem::directory_iterator(dir.path())) {
    names.push_back(entry.path().filename().string());
  }
  std::sort(names.begin(), names.end());  // directory order is unspecified
  return names;
}

TEST(PlotCommandTest, WritesAPngOfTheRequestedSize) {
  TempDir dir;
  dir.Write("scene.yaml", kScene);
  const RunResult r =
      RunDsavoid(dir, "plot --scene scene.yaml --out fig.png --size 640,400");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const PngSize size = ReadPngSize(testing::ReadAll(dir.File("fig.png")));
  EXPECT_TRUE(size.valid);
  EXPECT_EQ(size.width, 640u);
  EXPECT_EQ(size.height, 400u);
  // Nothing else is left behind (no temporary file).
  EXPECT_THAT(Files(dir),
              ::testing::UnorderedElementsAre("scene.yaml", "fig.png"));
}

// A time-varying DS (it turns with t), for --time.
const char kSceneTimed[] = R"yaml(dimension: 2
ds: {type: expression, expressions: ["-x1 + sin(t)", "-x2 + cos(t)"]}
obstacles:
  - {center: [0, 0], shape: {type: sphere, radius: 1}}
simulation:
  dt: 0.05
  duration: 2
  starts: [[-3, 0.5]]
)yaml";

// Every flag changes the figure: each run differs from the same run without
// that flag (PNG bytes: the encoder is deterministic, so equal pixels give
// equal files), and the flags also work all together.
TEST(PlotCommandTest, EachFlagChangesTheFigure) {
  TempDir dir;
  dir.Write("s3.yaml", kScene3d);
  dir.Write("s2.yaml", kScene);
  dir.Write("timed.yaml", kSceneTimed);
  int run = 0;
  const auto render = [&](const std::string& scene, const std::string& flags) {
    const std::string out = "fig" + std::to_string(run++) + ".png";
    const RunResult r = RunDsavoid(dir, "plot --scene " + scene + " --out " +
                                            out + " --size 240,200 " + flags);
    EXPECT_EQ(r.exit_code, 0) << flags << ": " << r.err;
    return testing::ReadAll(dir.File(out));
  };
  struct Case {
    const char* scene;
    const char* base;
    const char* flag;
  };
  const Case cases[] = {
      {"s3.yaml", "", "--range -4,4,-3,3"},
      {"s3.yaml", "", "--axes 1,3"},
      {"s3.yaml", "", "--slice 0,0,0.6"},
      {"timed.yaml", "", "--time 2"},
      {"s3.yaml", "", "--no-streamlines"},
      {"s3.yaml", "", "--no-trajectories"},
      {"s3.yaml", "", "--no-target"},
      {"s2.yaml", "", "--nominal"},
      // Fig. 4a stalls at the saddle (-3, 0)... without Algorithm 1.
      {"s2.yaml", "", "--escape off"},
      {"s2.yaml", "", "--series gamma"},
      {"s3.yaml", "", "--symbol theta"},
      {"s3.yaml", "", "--unit rad"},
      {"s3.yaml", "", "--title 'a slice'"},
      {"s3.yaml", "", "--density 4"},
      {"s2.yaml", "", "--equilibria"},
  };
  for (const Case& c : cases) {
    const std::string without = render(c.scene, c.base);
    const std::string with =
        render(c.scene, std::string(c.base) + " " + c.flag);
    ASSERT_FALSE(without.empty()) << c.flag;
    EXPECT_TRUE(with != without) << c.flag << " left the figure unchanged";
  }
  // --size sets the image size; all flags at once still give a figure.
  const RunResult r = RunDsavoid(
      dir,
      "plot --scene s3.yaml --out all.png --size 400,300 "
      "--range -4,4,-3,3 --axes 1,3 --slice 0,0.2,0 --time 0 --nominal "
      "--escape off --symbol theta --unit rad --title 'a slice' "
      "--density 12 --no-target");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const PngSize size = ReadPngSize(testing::ReadAll(dir.File("all.png")));
  EXPECT_EQ(size.width, 400u);
  EXPECT_EQ(size.height, 300u);
}

TEST(PlotCommandTest, SimulatePlotWritesTheSameKindOfFigure) {
  TempDir dir;
  dir.Write("scene.yaml", kScene);
  const RunResult r = RunDsavoid(
      dir, "simulate --scene scene.yaml --out traj.csv --plot fig.png");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const PngSize size = ReadPngSize(testing::ReadAll(dir.File("fig.png")));
  EXPECT_TRUE(size.valid);
  EXPECT_EQ(size.width, 800u);
  EXPECT_EQ(size.height, 600u);
}

// Bad input: exit code 2, one message naming the flag, no output file.
void ExpectRejected(const char* scene, const std::string& flags,
                    const std::string& message) {
  TempDir dir;
  dir.Write("scene.yaml", scene);
  const RunResult r =
      RunDsavoid(dir, "plot --scene scene.yaml --out fig.png " + flags);
  EXPECT_EQ(r.exit_code, 2) << flags;
  EXPECT_THAT(r.err, HasSubstr(message)) << flags;
  EXPECT_THAT(Files(dir), ::testing::ElementsAre("scene.yaml")) << flags;
}

TEST(PlotCommandTest, RejectsBadFlags) {
  // Each case starts the binary (about 1 s here): one per message class.
  ExpectRejected(kScene, "--size 800x600",
                 "command line: --size: expected W,H (two whole numbers), "
                 "got '800x600'");
  ExpectRejected(kScene, "--size 100,600",
                 "--size: each side must be within 200..4000 pixels");
  ExpectRejected(kScene, "--size 800.5,600",
                 "--size: expected whole numbers, got '800.5,600'");
  ExpectRejected(kScene, "--range 1,2,3",
                 "--range: expected xmin,xmax,ymin,ymax (four numbers)");
  ExpectRejected(kScene, "--range 2,1,0,1", "--range: range needs xmin < xmax");
  ExpectRejected(kScene, "--range 0,1,0,nan",
                 "--range: values must be finite numbers");
  ExpectRejected(kScene, "--axes '1,2;1,3'",
                 "--axes: axis numbers must be within 1..2 (the scene's "
                 "dimension), got '1,3'");
  ExpectRejected(kScene, "--axes 2,2", "--axes: the two axes must differ");
  ExpectRejected(kScene3d, "--slice 0,0",
                 "--slice: expected 3 numbers (the scene's dimension)");
  ExpectRejected(kScene, "--escape maybe",
                 "--escape: expected on or off, got 'maybe'");
  ExpectRejected(kScene, "--density 1", "--density: must be within 4..200");
  ExpectRejected(kScene, "--series speed",
                 "--series: expected gamma, got 'speed'");
  ExpectRejected(kScene3d, "--equilibria",
                 "--equilibria: needs a 2-D scene, got dimension 3");
  ExpectRejected(kScene, "--title \"$(printf 'a\tb')\"", "printable ASCII");
  ExpectRejected(kScene, "--size 400,400 --axes '1,2;1,2;2,1;1,2;2,1'",
                 "--size: too small for 5 panels");
}

TEST(PlotCommandTest, RejectsMissingInputAndUnwritableOutput) {
  TempDir dir;
  RunResult r = RunDsavoid(dir, "plot --scene missing.yaml --out fig.png");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("missing.yaml"));
  dir.Write("scene.yaml", kScene);
  r = RunDsavoid(dir, "plot --scene scene.yaml --out no/such/dir/fig.png");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("no/such/dir/fig.png"));
  r = RunDsavoid(dir, "plot --scene scene.yaml");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("--out"));
  // A bad DS definition names the scene file and the field.
  dir.Write("bad.yaml",
            "dimension: 2\nds: {type: expression, expressions: ['-x1', "
            "'-x2 +']}\n");
  r = RunDsavoid(dir, "plot --scene bad.yaml --out fig.png");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("dsavoid: bad.yaml: ds.expressions[1]: "
                               "muParser: "));
  EXPECT_THAT(Files(dir), ::testing::ElementsAre("bad.yaml", "scene.yaml"));
}

}  // namespace
}  // namespace dsavoid
