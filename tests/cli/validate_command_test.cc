// `dsavoid validate`, run as the real binary: outputs, skipped meshes,
// shards that merge to the one-run summary, bad input.

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_test_util.h"
#include "common/shared_data.h"
#include "dsavoid/geometry/primitive_mesh.h"

namespace dsavoid {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using testing::ReadAll;
using testing::RunDsavoid;
using testing::RunResult;
using testing::TempDir;
using Json = nlohmann::json;

void WriteText(const std::string& path, const std::string& text) {
  fs::create_directories(fs::path(path).parent_path());
  std::ofstream(path) << text;
}

std::string Off(const Mesh& mesh) {
  std::ostringstream out;
  out.precision(17);
  out << "OFF\n"
      << mesh.vertices.cols() << " " << mesh.triangles.cols() << " 0\n";
  for (Eigen::Index i = 0; i < mesh.vertices.cols(); ++i) {
    out << mesh.vertices(0, i) << " " << mesh.vertices(1, i) << " "
        << mesh.vertices(2, i) << "\n";
  }
  for (Eigen::Index t = 0; t < mesh.triangles.cols(); ++t) {
    out << "3 " << mesh.triangles(0, t) << " " << mesh.triangles(1, t) << " "
        << mesh.triangles(2, t) << "\n";
  }
  return out.str();
}

// Three good meshes (one in the benchmark's nested layout), one malformed,
// one flat, and their classes.
void MakeMeshes(const TempDir& dir) {
  WriteText(dir.File("meshes/m1.off"), Off(BoxMesh({0.3, 0.2, 0.1})));
  WriteText(dir.File("meshes/db/0/m2/m2.off"),
            Off(CylinderMesh(0.05, 0.2, 24)));
  WriteText(dir.File("meshes/m3.off"), Off(SphereMesh(0.1, 8, 16)));
  WriteText(dir.File("meshes/bad.off"),
            "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n");
  WriteText(dir.File("meshes/flat.off"),
            "OFF\n4 2 0\n0 0 0\n1 0 0\n0 1 0\n1 1 0\n3 0 1 2\n3 1 3 2\n");
  WriteText(dir.File("meshes/classes.csv"),
            "model,class\nm1,Box\nm2,Can\nm3,Ball\n");
}

const char kFast[] = " --points 400";

Json ReadJson(const std::string& path) { return Json::parse(ReadAll(path)); }

// The summary without what depends on the machine: run times and fit times.
Json Comparable(Json summary) {
  summary.erase("run");
  for (auto& [name, method] : summary["methods"].items()) {
    if (!method.is_null()) method.erase("median_fit_ms");
  }
  return summary;
}

// results.csv without its fit_ms column (the 16th).
std::string WithoutFitTimes(const std::string& csv) {
  std::istringstream in(csv);
  std::string out, line;
  while (std::getline(in, line)) {
    int field = 0;
    std::string kept;
    bool quoted = false;
    for (char c : line) {
      if (c == '"') quoted = !quoted;
      if (c == ',' && !quoted) ++field;
      if (field != 15) kept += c;
    }
    out += kept + "\n";
  }
  return out;
}

TEST(ValidateCommandTest, WritesEveryOutputAndSkipsBadMeshes) {
  TempDir dir;
  MakeMeshes(dir);
  const RunResult r = RunDsavoid(
      dir, std::string("validate --meshes meshes --out out") + kFast);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");  // no progress bar off a terminal
  EXPECT_EQ(testing::FolderEntries(dir.File("out")),
            (std::vector<std::string>{"report.md", "report.png", "results.csv",
                                      "summary.json", "worst_0.png",
                                      "worst_1.png", "worst_2.png"}));
  const Json s = ReadJson(dir.File("out/summary.json"));
  EXPECT_EQ(s["meshes"], 3);
  EXPECT_EQ(s["closed_meshes"], 3);
  ASSERT_EQ(s["skipped"].size(), 2u);
  EXPECT_EQ(s["skipped"][0]["file"], "bad.off");
  EXPECT_THAT(s["skipped"][0]["reason"].get<std::string>(), HasSubstr("7"));
  EXPECT_EQ(s["skipped"][1]["file"], "flat.off");
  EXPECT_THAT(s["skipped"][1]["reason"].get<std::string>(), HasSubstr("flat"));
  for (const char* m :
       {"ours", "aabb", "pca_box", "min_obb", "mvee", "sphere", "hull"}) {
    ASSERT_TRUE(s["methods"][m].is_object()) << m;
    EXPECT_EQ(s["methods"][m]["min_coverage"], 1.0) << m;
    for (const char* key : {"median_volume_ratio", "p90_volume_ratio",
                            "median_hausdorff", "median_fit_ms"}) {
      EXPECT_TRUE(s["methods"][m][key].is_number()) << m << " " << key;
    }
  }
  EXPECT_TRUE(s["methods"]["ours_decomposed"].is_null());
  const std::string csv = ReadAll(dir.File("out/results.csv"));
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 3 * 7);
  EXPECT_THAT(csv, HasSubstr("m2,Can,full,ours,"));
  const std::string md = ReadAll(dir.File("out/report.md"));
  EXPECT_THAT(md, HasSubstr("| Can | 1 |"));
  EXPECT_THAT(md, HasSubstr("![m"));
  EXPECT_THAT(md, HasSubstr("| flat.off |"));
}

TEST(ValidateCommandTest, MaxPartsAddsTheDecomposedMethod) {
  TempDir dir;
  MakeMeshes(dir);
  const RunResult r = RunDsavoid(
      dir,
      std::string("validate --meshes meshes --out out --max-parts 4") + kFast);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Json s = ReadJson(dir.File("out/summary.json"));
  ASSERT_TRUE(s["methods"]["ours_decomposed"].is_object());
  // Every part set encloses its mesh's samples, as ours does.
  EXPECT_EQ(s["methods"]["ours_decomposed"]["min_coverage"], 1.0);
  EXPECT_EQ(s["run"]["max_parts"], 4);
  const std::string csv = ReadAll(dir.File("out/results.csv"));
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 3 * 8);
  EXPECT_THAT(csv, HasSubstr(",ours_decomposed,"));
}

TEST(ValidateCommandTest, ShardsMergeToTheOneRunSummary) {
  TempDir dir;
  MakeMeshes(dir);
  const std::string base = std::string("validate --meshes meshes") + kFast;
  ASSERT_EQ(RunDsavoid(dir, base + " --out one --jobs 2").exit_code, 0);
  ASSERT_EQ(RunDsavoid(dir, base + " --out s0 --shard 0/2").exit_code, 0);
  ASSERT_EQ(RunDsavoid(dir, base + " --out s1 --shard 1/2").exit_code, 0);
  const RunResult merged =
      RunDsavoid(dir, "validate --merge s1 s0 --out merged");
  ASSERT_EQ(merged.exit_code, 0) << merged.err;
  const Json one = ReadJson(dir.File("one/summary.json"));
  const Json m = ReadJson(dir.File("merged/summary.json"));
  EXPECT_EQ(Comparable(m), Comparable(one));
  EXPECT_EQ(m["run"]["shard"], "merged 2");
  EXPECT_NE(ReadJson(dir.File("s0/summary.json"))["meshes"], 3);
  EXPECT_EQ(WithoutFitTimes(ReadAll(dir.File("merged/results.csv"))),
            WithoutFitTimes(ReadAll(dir.File("one/results.csv"))));
  // Incomplete or repeated shard sets are refused, nothing written.
  RunResult r = RunDsavoid(dir, "validate --merge s0 --out bad1");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("missing shards: 1/2"));
  r = RunDsavoid(dir, "validate --merge s0 s0 --out bad2");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("repeated"));
  r = RunDsavoid(dir, "validate --merge s0 meshes --out bad3");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("summary.json"));
  for (const char* out : {"bad1", "bad2", "bad3"}) {
    EXPECT_FALSE(fs::exists(dir.File(out))) << out;
  }
}

// A full view's cloud holds every vertex of the mesh by default (the lamp's
// corners that are not corners of its hull among them); with
// --hull-vertices-only, the hull's only. The run says which.
TEST(ValidateCommandTest, FullViewsTakeEveryMeshVertexByDefault) {
  TempDir dir;
  const Mesh lamp = LampMesh(LampSize{});
  WriteText(dir.File("meshes/lamp.off"), Off(lamp));
  RunResult r = RunDsavoid(dir, std::string("validate --meshes meshes --out "
                                            "all --size 0") +
                                    kFast);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = RunDsavoid(dir, std::string("validate --meshes meshes --out hull "
                                  "--size 0 --hull-vertices-only") +
                          kFast);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(ReadJson(dir.File("all/summary.json"))["run"]["mesh_vertices"],
            true);
  EXPECT_EQ(ReadJson(dir.File("hull/summary.json"))["run"]["mesh_vertices"],
            false);
  // The points column (the 5th) of the ours row.
  const auto points = [&](const char* out) {
    std::istringstream in(ReadAll(dir.File(std::string(out) + "/results.csv")));
    std::string line;
    while (std::getline(in, line)) {
      if (line.find(",full,ours,") == std::string::npos) continue;
      std::istringstream fields(line);
      std::string field;
      for (int i = 0; i < 5; ++i) std::getline(fields, field, ',');
      return std::stol(field);
    }
    return -1L;
  };
  EXPECT_EQ(points("all"), 400 + static_cast<long>(lamp.vertices.cols()));
  EXPECT_GT(points("hull"), 400);
  EXPECT_LT(points("hull"), points("all"));
}

TEST(ValidateCommandTest, BadInputExitsWithTwoAndWritesNothing) {
  TempDir dir;
  MakeMeshes(dir);
  WriteText(dir.File("empty/readme.txt"), "no meshes");
  WriteText(dir.File("badclasses.csv"), "name,label\nm1,Box\n");
  struct Case {
    std::string args;
    std::string message;
  };
  const Case cases[] = {
      {"--meshes missing", "--meshes: 'missing' is not a folder"},
      {"--meshes empty", "no .off, .obj or .ply mesh"},
      {"--meshes meshes --views 0", "--views"},
      {"--meshes meshes --views some", "--views"},
      {"--meshes meshes --points 5", "--points"},
      {"--meshes meshes --jobs 0", "--jobs"},
      {"--meshes meshes --shard 2/2", "--shard"},
      {"--meshes meshes --size -1", "--size"},
      {"--meshes meshes --size nan", "--size"},
      {"--meshes meshes --max-volume-ratio 0.5", "--max-volume-ratio"},
      {"--meshes meshes --noise-margin -0.1", "--noise-margin"},
      {"--meshes meshes --superquadric-factor 0.9", "--superquadric-factor"},
      {"--meshes meshes --superquadric-factor nan", "--superquadric-factor"},
      {"--meshes meshes --max-parts 1", "--max-parts"},
      {"--meshes meshes --max-parts 65", "--max-parts"},
      {"--meshes meshes --max-parts x", "--max-parts"},
      {"--meshes meshes --classes badclasses.csv", "badclasses.csv"},
      {"--meshes meshes --classes nothere.cla", "nothere.cla"},
      {"", "--meshes"},
      {"--merge x --meshes meshes", "--merge"},
  };
  for (const Case& c : cases) {
    const RunResult r = RunDsavoid(dir, "validate " + c.args + " --out out");
    EXPECT_EQ(r.exit_code, 2) << c.args;
    EXPECT_THAT(r.err, HasSubstr(c.message)) << c.args;
    // One message (CLI11's range errors add a usage hint).
    EXPECT_EQ(r.err.rfind("dsavoid: ", 0), 0u) << r.err;
    EXPECT_EQ(r.err.find("dsavoid: ", 1), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir.File("out"))) << c.args;
  }
}

TEST(ValidateCommandTest, ReadsBenchmarkClaFiles) {
  TempDir dir;
  MakeMeshes(dir);
  WriteText(dir.File("test.cla"),
            "PSB 1\n3 3\n\nBox 0 1\n1\n\nRound 0 0\n\nCan Round 2\n2\n3\n");
  const RunResult r =
      RunDsavoid(dir, std::string("validate --meshes meshes --classes test.cla "
                                  "--out out") +
                          kFast);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string csv = ReadAll(dir.File("out/results.csv"));
  EXPECT_THAT(csv, HasSubstr("m1,Box,"));
  EXPECT_THAT(csv, HasSubstr("m2,Can,"));
  EXPECT_THAT(csv, HasSubstr("m3,Can,"));
}

// A few real benchmark meshes (skipped without the shared data).
// The decomposition of a benchmark mesh does not follow memory addresses:
// every allocation from mmap (glibc's MALLOC_MMAP_THRESHOLD_) puts CGAL's
// hull at other addresses. m500 (a cup) decomposed into parts of another
// volume that way (ratio 0.8417 against 0.8309) until the hull measures of
// the decomposition used the canonical hull.
TEST(ValidateCommandTest, DecompositionDoesNotFollowTheHeap) {
  const fs::path psb = testing_data::SharedData("psb");
  DSAVOID_REQUIRE_SHARED(psb / "m500.off");
  DSAVOID_REQUIRE_SHARED(psb / "m1716.off");
  TempDir dir;
  fs::create_directories(dir.File("meshes"));
  // m1716 (a door) first, as in the benchmark's order, on the same thread.
  for (const char* name : {"m1716.off", "m500.off"}) {
    fs::copy_file(psb / name, dir.File("meshes") + "/" + name);
  }
  const std::string args =
      " validate --meshes meshes --max-parts 8 --jobs 1 --out ";
  RunResult r = RunDsavoid(dir, args.substr(1) + "plain");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = testing::RunCommand(dir, "MALLOC_MMAP_THRESHOLD_=4096 '" +
                                   testing::DsavoidBinary() + "'" + args +
                                   "mmap");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string plain =
      WithoutFitTimes(ReadAll(dir.File("plain/results.csv")));
  EXPECT_THAT(plain, HasSubstr(",ours_decomposed,"));
  EXPECT_EQ(WithoutFitTimes(ReadAll(dir.File("mmap/results.csv"))), plain);
}

TEST(ValidateCommandTest, BenchmarkMeshesAreCoveredInFullView) {
  const fs::path psb = testing_data::SharedData("psb");
  DSAVOID_REQUIRE_SHARED(psb / "m503.off");
  TempDir dir;
  fs::create_directories(dir.File("meshes"));
  for (const char* name : {"m503.off", "m1113.off"}) {
    if (fs::exists(psb / name))
      fs::copy_file(psb / name, dir.File("meshes") + "/" + name);
  }
  fs::copy_file(psb / "classes.csv", dir.File("meshes/classes.csv"));
  const RunResult r = RunDsavoid(
      dir, "validate --meshes meshes --points 2000 --out out --jobs 2");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Json s = ReadJson(dir.File("out/summary.json"));
  EXPECT_EQ(s["skipped"].size(), 0u);
  EXPECT_EQ(s["methods"]["ours"]["min_coverage"], 1.0);
  EXPECT_LT(s["methods"]["ours"]["median_volume_ratio"].get<double>(),
            s["methods"]["aabb"]["median_volume_ratio"].get<double>());
}

}  // namespace
}  // namespace dsavoid
