// Bad input end to end (issue 13): every dsavoid subcommand and every flag
// that takes a file, run as the real binary on broken inputs generated in a
// temporary folder. Each case must end with exit code 2, one message on
// stderr that names the file (or flag), nothing on stdout, no output file
// or temporary file left behind, and no crash or hang.
//
// The cases run a few at a time (each dsavoid-full process costs about
// 0.5 s of CPU to load its libraries). With DSAVOID_BAD_INPUT_TABLE=FILE the
// test also writes the table of every case and its message (Markdown) to
// FILE: scripts/bad_input_table.sh puts it into docs/reliability.md.

#include <sys/stat.h>
#include <sys/wait.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "cli_test_util.h"
#include "dsavoid/io/pcd_writer.h"
#include "dsavoid/io/point_cloud.h"

namespace dsavoid {
namespace {

namespace fs = std::filesystem;
using testing::DsavoidBinary;
using testing::ReadAll;
using testing::SourceFile;
using testing::TempDir;

// One row of the table: `dsavoid <args>` run in the work folder, where
// `{out}` stands for the case's own output folder (empty before and after).
struct Case {
  std::string command;  // The subcommand, as in the table.
  std::string flag;     // The flag or positional under test.
  std::string problem;  // What is wrong with it.
  std::string args;     // Command line after `dsavoid` (shell words).
  std::string named;    // Text the message must contain (file or flag).
};

struct Outcome {
  int exit_code = -1;
  std::string out;
  std::string err;
  std::vector<std::string> left;  // Entries left in the output folder.
};

// ---------------------------------------------------------------------------
// Input files.

const char kScene2[] = R"(dimension: 2
ds: {type: linear, target: [3, 0], gain: [1, 1]}
obstacles:
  - {center: [0, 0], shape: {type: sphere, radius: 1}}
simulation: {dt: 0.05, duration: 2, starts: [[-3, 0.1]]}
)";

const char kScene3[] = R"(dimension: 3
ds: {type: linear, target: [1, 0, 0], gain: 1}
obstacles:
  - {center: [0, 0, 0.1], shape: {type: sphere, radius: 0.1}}
simulation: {dt: 0.05, duration: 2, starts: [[-1, 0, 0.1]]}
)";

// A stream scene; OBJECTS is replaced by the object list.
const char kStream[] = R"(description: "bad input test"
camera: {position: [1.1, -0.65, 0.9], look_at: [0.0, -0.65, 0.1],
         up: [0, 0, 1], range: [0.3, 4.0]}
objects:
OBJECTS
robot: {start: [0.0, -0.3, 0.25], target: [0.0, -1.0, 0.06],
        ds: {type: linear, gain: [1, 1, 1]}, rate: 500, max_speed: 0.5}
duration: 0.2
seed: 14
)";

const char kBoxObject[] =
    "  - {name: box, primitive: box, size: [0.12, 0.36, 0.24],\n"
    "     position: [0, -0.65, 0.12]}\n";

std::string StreamScene(const std::string& objects) {
  std::string text = kStream;
  text.replace(text.find("OBJECTS\n"), 8, objects);
  return text;
}

std::string MeshObject(const std::string& mesh) {
  return "  - {name: m, mesh: " + mesh + ", position: [0, -0.65, 0.1]}\n";
}

// A tetrahedron (OFF); `last_face` is its fourth face.
std::string TetraOff(const std::string& x1 = "0.1",
                     const std::string& last_face = "3 1 2 3") {
  return "OFF\n4 4 0\n0 0 0\n" + x1 +
         " 0 0\n0 0.1 0\n0 0 0.1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n" + last_face +
         "\n";
}

// Points on a sphere of radius 5 cm about (0, 0, 0.1) (golden spiral).
std::vector<Eigen::Vector3d> SpherePoints(int n) {
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - (2.0 * i + 1.0) / n;
    const double r = std::sqrt(1.0 - z * z);
    const double phi = 2.399963229728653 * i;
    points.emplace_back(0.05 * r * std::cos(phi), 0.05 * r * std::sin(phi),
                        0.1 + 0.05 * z);
  }
  return points;
}

// PCD header with WIDTH `width`, HEIGHT `height`, POINTS `points`.
std::string PcdHeader(int width, int height, int points,
                      const std::string& data,
                      const std::string& viewpoint = "0 0 0 1 0 0 0") {
  return "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n"
         "COUNT 1 1 1\nWIDTH " +
         std::to_string(width) + "\nHEIGHT " + std::to_string(height) +
         "\nVIEWPOINT " + viewpoint + "\nPOINTS " + std::to_string(points) +
         "\nDATA " + data + "\n";
}

std::string AsciiRows(const std::vector<Eigen::Vector3d>& points) {
  std::ostringstream rows;
  for (const Eigen::Vector3d& p : points) {
    rows << p.x() << ' ' << p.y() << ' ' << p.z() << '\n';
  }
  return rows.str();
}

std::string FloatRows(const std::vector<Eigen::Vector3d>& points) {
  std::string bytes;
  for (const Eigen::Vector3d& p : points) {
    for (int k = 0; k < 3; ++k) {
      const auto f = static_cast<float>(p[k]);
      bytes.append(reinterpret_cast<const char*>(&f), sizeof f);
    }
  }
  return bytes;
}

std::string PlyHeader(const std::string& format, int vertices) {
  return "ply\nformat " + format + " 1.0\nelement vertex " +
         std::to_string(vertices) +
         "\nproperty float x\nproperty float y\nproperty float z\n"
         "end_header\n";
}

// A float64 .npy table of `rows` x 2 declared with shape (declared, 2).
std::string Npy(int declared, const std::vector<double>& values) {
  std::string header = "{'descr': '<f8', 'fortran_order': False, 'shape': (" +
                       std::to_string(declared) + ", 2), }";
  while ((10 + header.size() + 1) % 64 != 0) header += ' ';
  header += '\n';
  std::string bytes = std::string("\x93NUMPY\x01\x00", 8);
  bytes += static_cast<char>(header.size() & 0xff);
  bytes += static_cast<char>(header.size() >> 8);
  bytes += header;
  bytes.append(reinterpret_cast<const char*>(values.data()),
               values.size() * sizeof(double));
  return bytes;
}

std::string ReadSource(const std::string& path) {
  return ReadAll(SourceFile(path));
}

// Writes every input file under `dir`/in.
void WriteInputs(const TempDir& dir) {
  fs::create_directories(dir.File("in/folder"));
  const auto put = [&](const std::string& name, const std::string& text) {
    fs::create_directories(fs::path(dir.File("in/" + name)).parent_path());
    dir.Write("in/" + name, text);
  };
  // Good inputs (each case breaks one thing).
  const std::vector<Eigen::Vector3d> sphere = SpherePoints(300);
  put("s2.yaml", kScene2);
  put("s3.yaml", kScene3);
  put("p.csv", "x1,x2\n-2,0.5\n1,1\n");
  put("cloud.pcd", PcdHeader(300, 1, 300, "ascii") + AsciiRows(sphere));
  put("stream.yaml", StreamScene(kBoxObject));
  put("tet.off", TetraOff());
  put("perception.yaml", ReadSource("configs/perception.yaml"));
  put("lib/box.yaml", ReadSource("configs/library/box.yaml"));
  put("meshes/tet.off", TetraOff());
  put("batch/cloud.pcd", ReadAll(dir.File("in/cloud.pcd")));
  put("plain.txt", "a regular file, not a folder\n");
  put("replay/frame_0.pcd", ReadAll(dir.File("in/cloud.pcd")));

  // Empty files and binary garbage (fixed seed).
  for (const char* ext : {"yaml", "csv", "pcd", "ply", "off"}) {
    put(std::string("empty.") + ext, "");
  }
  std::mt19937 random(13);
  std::string garbage(2048, '\0');
  for (char& c : garbage) c = static_cast<char>(random() & 0xff);
  for (const char* ext :
       {"yaml", "csv", "npy", "pcd", "ply", "off", "obj", "cla", "json"}) {
    put(std::string("garbage.") + ext, garbage);
  }
  put("merge/summary.json", garbage);
  put("merge/results.csv", garbage);
  put("replay_garbage/frame_0.pcd", garbage);

  // Named pipes (a reader that opened one would wait forever).
  for (const char* name : {"in/fifo.yaml", "in/fifo.pcd"}) {
    ASSERT_EQ(::mkfifo(dir.File(name).c_str(), 0600), 0) << name;
  }

  // Wrong extensions (good contents).
  put("cloud.xyz", ReadAll(dir.File("in/cloud.pcd")));
  put("tet.stl", TetraOff());

  // Non-finite numbers.
  std::string nan_scene = kScene2;
  nan_scene.replace(nan_scene.find("center: [0, 0]"), 14, "center: [.nan, 0]");
  put("nan_scene.yaml", nan_scene);
  std::string inf_scene = kScene3;
  inf_scene.replace(inf_scene.find("radius: 0.1"), 11, "radius: .inf");
  put("inf_scene.yaml", inf_scene);
  put("nan.csv", "x1,x2\n-2,0.5\nnan,1\n");
  put("nan.npy", Npy(2, {-2, 0.5, std::nan(""), 1}));
  put("nan_viewpoint.pcd",
      PcdHeader(300, 1, 300, "ascii", "0 nan 0 1 0 0 0") + AsciiRows(sphere));
  std::string nan_config = ReadSource("configs/perception.yaml");
  nan_config.replace(nan_config.find("voxel_size: 0.005"), 17,
                     "voxel_size: .nan");
  put("nan_config.yaml", nan_config);
  put("nan_stream.yaml",
      StreamScene("  - {name: box, primitive: box, size: [.nan, 0.36, 0.24],\n"
                  "     position: [0, -0.65, 0.12]}\n"));
  put("nan_vertex.off", TetraOff("nan"));
  std::string nan_entry = ReadSource("configs/library/box.yaml");
  nan_entry.replace(nan_entry.find("center: [0, 0, 0]"), 17,
                    "center: [0, .inf, 0]");
  put("lib_nan/box.yaml", nan_entry);

  // YAML of the wrong kind.
  put("lib_perception/perception.yaml", ReadSource("configs/perception.yaml"));
  put("obstacles_perception.yaml",
      "dimension: 3\nds: {type: linear, target: [1, 0, 0], gain: 1}\n"
      "obstacles_file: perception.yaml\n");
  put("obstacles_missing.yaml",
      "dimension: 3\nds: {type: linear, target: [1, 0, 0], gain: 1}\n"
      "obstacles_file: none.yaml\n");

  // Meshes with an out-of-range face index.
  put("bad_face.off", TetraOff("0.1", "3 1 2 99"));
  put("bad_face.obj",
      "v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nv 0 0 0.1\n"
      "f 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 9\n");
  put("bad_face.ply",
      "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\n"
      "property float y\nproperty float z\nelement face 4\n"
      "property list uchar int vertex_indices\nend_header\n"
      "0 0 0\n0.1 0 0\n0 0.1 0\n0 0 0.1\n"
      "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 7\n");
  put("bad_meshes/bad_face.off", TetraOff("0.1", "3 1 2 99"));
  put("stream_bad_face.yaml", StreamScene(MeshObject("bad_face.off")));
  put("stream_nan_vertex.yaml", StreamScene(MeshObject("nan_vertex.off")));
  put("stream_garbage_mesh.yaml", StreamScene(MeshObject("garbage.ply")));

  // Clouds whose header lies about their size.
  const std::vector<Eigen::Vector3d> fifty(sphere.begin(), sphere.begin() + 50);
  put("more_ascii.pcd", PcdHeader(80, 1, 80, "ascii") + AsciiRows(fifty));
  put("fewer_ascii.pcd", PcdHeader(20, 1, 20, "ascii") + AsciiRows(fifty));
  put("more_binary.pcd", PcdHeader(80, 1, 80, "binary") + FloatRows(fifty));
  put("fewer_binary.pcd", PcdHeader(20, 1, 20, "binary") + FloatRows(fifty));
  put("grid.pcd", PcdHeader(10, 4, 50, "ascii") + AsciiRows(fifty));
  PointCloud cloud;
  cloud.points.resize(3, 50);
  for (int i = 0; i < 50; ++i) cloud.points.col(i) = fifty[i];
  cloud.width = 50;
  cloud.height = 1;
  PcdWriteOptions compressed;
  compressed.format = PcdFormat::kBinaryCompressed;
  std::string more_compressed = FormatPcd(cloud, compressed);
  for (const char* key : {"WIDTH 50\n", "POINTS 50\n"}) {
    const size_t at = more_compressed.find(key);
    ASSERT_NE(at, std::string::npos) << key;
    more_compressed.replace(at + std::strlen(key) - 3, 2, "80");
  }
  put("more_compressed.pcd", more_compressed);
  put("more.ply", PlyHeader("ascii", 80) + AsciiRows(fifty));
  put("fewer.ply", PlyHeader("ascii", 20) + AsciiRows(fifty));
  put("more_binary.ply",
      PlyHeader("binary_little_endian", 80) + FloatRows(fifty));
  put("fewer_binary.ply",
      PlyHeader("binary_little_endian", 20) + FloatRows(fifty));
  put("lying.npy", Npy(5, {-2, 0.5, 1, 1}));
}

// ---------------------------------------------------------------------------
// The cases.

std::vector<Case> Cases() {
  std::vector<Case> cases;
  const auto add = [&](const std::string& command, const std::string& flag,
                       const std::string& problem, const std::string& args,
                       const std::string& named) {
    cases.push_back({command, flag, problem, args, named});
  };

  // field (the launcher's own command).
  const std::string field_points = " --points in/p.csv --out {out}/v.csv";
  for (const auto& [problem, file] :
       std::vector<std::pair<std::string, std::string>>{
           {"missing file", "in/missing.yaml"},
           {"directory", "in/folder"},
           {"named pipe", "in/fifo.yaml"},
           {"empty file", "in/empty.yaml"},
           {"binary garbage", "in/garbage.yaml"},
           {"wrong extension (a PCD)", "in/cloud.pcd"},
           {"non-finite number", "in/nan_scene.yaml"},
           {"wrong kind (stream scene)", "in/stream.yaml"},
           {"wrong kind (perception config)", "in/perception.yaml"}}) {
    add("field", "--scene", problem, "field --scene " + file + field_points,
        file);
  }
  add("field", "--scene obstacles_file", "missing file",
      "field --scene in/obstacles_missing.yaml" + field_points, "none.yaml");
  add("field", "--scene obstacles_file", "wrong kind (perception config)",
      "field --scene in/obstacles_perception.yaml" + field_points,
      "perception.yaml");
  const std::string field_scene = "field --scene in/s2.yaml --out {out}/v.csv";
  for (const auto& [problem, file] :
       std::vector<std::pair<std::string, std::string>>{
           {"missing file", "in/missing.csv"},
           {"directory", "in/folder"},
           {"empty file", "in/empty.csv"},
           {"binary garbage", "in/garbage.csv"},
           {"wrong extension (a PCD)", "in/cloud.pcd"},
           {"non-finite number", "in/nan.csv"}}) {
    add("field", "--points", problem, field_scene + " --points " + file, file);
  }
  const std::string field_npy =
      "field --scene in/s2.yaml --format npy --out {out}/v.npy --points ";
  add("field", "--points (npy)", "binary garbage", field_npy + "in/garbage.npy",
      "in/garbage.npy");
  add("field", "--points (npy)", "non-finite number", field_npy + "in/nan.npy",
      "in/nan.npy");
  add("field", "--points (npy)", "shape larger than the data",
      field_npy + "in/lying.npy", "in/lying.npy");
  const std::string field_ok = "field --scene in/s2.yaml --points in/p.csv";
  add("field", "--out", "missing folder", field_ok + " --out {out}/none/v.csv",
      "none/v.csv");
  add("field", "--out", "parent is a file",
      field_ok + " --out in/plain.txt/v.csv", "in/plain.txt/v.csv");
  add("field", "--out", "a directory", field_ok + " --out {out}", "out/");

  // simulate.
  const std::string sim_outs =
      " --out {out}/t.csv --summary {out}/s.json --plot {out}/p.png";
  add("simulate", "--scene", "missing file",
      "simulate --scene in/missing.yaml" + sim_outs, "in/missing.yaml");
  add("simulate", "--scene", "binary garbage",
      "simulate --scene in/garbage.yaml" + sim_outs, "in/garbage.yaml");
  add("simulate", "--scene", "non-finite number",
      "simulate --scene in/nan_scene.yaml" + sim_outs, "in/nan_scene.yaml");
  add("simulate", "--scene", "wrong kind (perception config)",
      "simulate --scene in/perception.yaml" + sim_outs, "in/perception.yaml");
  add("simulate", "--out", "missing folder",
      "simulate --scene in/s2.yaml --out {out}/none/t.csv --summary "
      "{out}/s.json --plot {out}/p.png",
      "none/t.csv");
  add("simulate", "--summary", "parent is a file",
      "simulate --scene in/s2.yaml --out {out}/t.csv --summary "
      "in/plain.txt/s.json --plot {out}/p.png",
      "in/plain.txt/s.json");
  add("simulate", "--plot", "missing folder",
      "simulate --scene in/s2.yaml --out {out}/t.csv --summary {out}/s.json "
      "--plot {out}/none/p.png",
      "none/p.png");

  // plot.
  add("plot", "--scene", "directory",
      "plot --scene in/folder --out {out}/p.png", "in/folder");
  add("plot", "--scene", "empty file",
      "plot --scene in/empty.yaml --out {out}/p.png", "in/empty.yaml");
  add("plot", "--scene", "wrong kind (stream scene)",
      "plot --scene in/stream.yaml --out {out}/p.png", "in/stream.yaml");
  add("plot", "--out", "missing folder",
      "plot --scene in/s2.yaml --out {out}/none/p.png", "none/p.png");

  // sample.
  add("sample", "--scene", "wrong extension (a PCD)",
      "sample --scene in/cloud.pcd --out {out}/c.pcd --summary {out}/s.json",
      "in/cloud.pcd");
  add("sample", "--scene", "non-finite number",
      "sample --scene in/inf_scene.yaml --out {out}/c.pcd --summary "
      "{out}/s.json",
      "in/inf_scene.yaml");
  add("sample", "--scene", "wrong kind (2-D scene)",
      "sample --scene in/s2.yaml --out {out}/c.pcd --summary {out}/s.json",
      "in/s2.yaml");
  add("sample", "--out", "missing folder",
      "sample --scene in/s3.yaml --out {out}/none/c.pcd --summary "
      "{out}/s.json",
      "none/c.pcd");
  add("sample", "--summary", "parent is a file",
      "sample --scene in/s3.yaml --out {out}/c.pcd --summary "
      "in/plain.txt/s.json",
      "in/plain.txt/s.json");

  // fit.
  const std::string fit_outs =
      " --out {out}/o.yaml --mesh {out}/m.ply --report {out}/r.json";
  for (const auto& [problem, file] :
       std::vector<std::pair<std::string, std::string>>{
           {"missing file", "in/missing.pcd"},
           {"empty folder", "in/folder"},
           {"named pipe", "in/fifo.pcd"},
           {"empty file (PCD)", "in/empty.pcd"},
           {"empty file (PLY)", "in/empty.ply"},
           {"binary garbage (PCD)", "in/garbage.pcd"},
           {"binary garbage (PLY)", "in/garbage.ply"},
           {"wrong extension", "in/cloud.xyz"},
           {"non-finite VIEWPOINT", "in/nan_viewpoint.pcd"},
           {"ascii POINTS larger than the data", "in/more_ascii.pcd"},
           {"ascii POINTS smaller than the data", "in/fewer_ascii.pcd"},
           {"binary POINTS larger than the data", "in/more_binary.pcd"},
           {"binary POINTS smaller than the data", "in/fewer_binary.pcd"},
           {"binary_compressed POINTS larger than the data",
            "in/more_compressed.pcd"},
           {"WIDTH x HEIGHT other than POINTS", "in/grid.pcd"},
           {"PLY vertex count larger than the data", "in/more.ply"},
           {"PLY vertex count smaller than the data", "in/fewer.ply"},
           {"binary PLY vertex count larger than the data",
            "in/more_binary.ply"},
           {"binary PLY vertex count smaller than the data",
            "in/fewer_binary.ply"}}) {
    add("fit", "--cloud", problem, "fit --single --cloud " + file + fit_outs,
        file);
  }
  const std::string fit_cloud = "fit --single --cloud in/cloud.pcd";
  for (const auto& [problem, file] :
       std::vector<std::pair<std::string, std::string>>{
           {"missing file", "in/missing.yaml"},
           {"empty file", "in/empty.yaml"},
           {"binary garbage", "in/garbage.yaml"},
           {"non-finite number", "in/nan_config.yaml"},
           {"wrong kind (library entry)", "in/lib/box.yaml"},
           {"wrong kind (stream scene)", "in/stream.yaml"}}) {
    add("fit", "--config", problem, fit_cloud + " --config " + file + fit_outs,
        file);
  }
  add("fit", "--out", "missing folder",
      fit_cloud +
          " --out {out}/none/o.yaml --mesh {out}/m.ply --report "
          "{out}/r.json",
      "none/o.yaml");
  add("fit", "--mesh", "parent is a file",
      fit_cloud +
          " --out {out}/o.yaml --mesh in/plain.txt/m.ply --report "
          "{out}/r.json",
      "in/plain.txt/m.ply");
  add("fit", "--report", "missing folder",
      fit_cloud +
          " --out {out}/o.yaml --mesh {out}/m.ply --report "
          "{out}/none/r.json",
      "none/r.json");
  add("fit", "--plot", "a directory",
      fit_cloud + fit_outs + " --plot in/folder", "in/folder");
  add("fit", "--summary (batch)", "missing folder",
      "fit --single --cloud in/batch --out {out}/b --summary {out}/none/s.json",
      "none/s.json");
  add("fit", "--report (batch)", "parent is a file",
      "fit --single --cloud in/batch --out {out}/b --summary {out}/s.json "
      "--report in/plain.txt/r",
      "in/plain.txt/r");
  add("fit", "--library", "missing folder",
      "fit --cloud in/cloud.pcd --library in/none" + fit_outs, "in/none");
  add("fit", "--library", "wrong kind (perception config as entry)",
      "fit --cloud in/cloud.pcd --library in/lib_perception" + fit_outs,
      "perception.yaml");

  // library add, list, show.
  for (const auto& [problem, file] :
       std::vector<std::pair<std::string, std::string>>{
           {"missing file", "in/missing.pcd"},
           {"directory", "in/folder"},
           {"binary POINTS smaller than the data", "in/fewer_binary.pcd"}}) {
    add("library add", "--cloud", problem,
        "library add --name n --dir {out} --cloud " + file, file);
  }
  for (const auto& [problem, file] :
       std::vector<std::pair<std::string, std::string>>{
           {"empty file", "in/empty.off"},
           {"binary garbage (OBJ)", "in/garbage.obj"},
           {"wrong extension", "in/tet.stl"},
           {"non-finite vertex", "in/nan_vertex.off"},
           {"face index out of range (OFF)", "in/bad_face.off"},
           {"face index out of range (OBJ)", "in/bad_face.obj"},
           {"face index out of range (PLY)", "in/bad_face.ply"}}) {
    add("library add", "--mesh", problem,
        "library add --name n --dir {out} --mesh " + file, file);
  }
  add("library add", "--dir", "missing folder",
      "library add --name n --dir {out}/none --mesh in/tet.off", "none");
  add("library list", "--dir", "wrong kind (perception config as entry)",
      "library list --dir in/lib_perception", "perception.yaml");
  add("library list", "--dir", "non-finite number in an entry",
      "library list --dir in/lib_nan", "box.yaml");
  add("library show", "--dir", "non-finite number in an entry",
      "library show box --dir in/lib_nan --figure {out}/f.png", "box.yaml");
  add("library show", "--figure", "missing folder",
      "library show box --dir in/lib --figure {out}/none/f.png", "none/f.png");

  // render.
  for (const auto& [problem, file] :
       std::vector<std::pair<std::string, std::string>>{
           {"missing file", "in/missing.yaml"},
           {"wrong kind (scene)", "in/s3.yaml"},
           {"non-finite number", "in/nan_stream.yaml"},
           {"mesh face index out of range", "bad_face.off"},
           {"mesh with a non-finite vertex", "nan_vertex.off"}}) {
    const std::string scene = file == "bad_face.off" ? "in/stream_bad_face.yaml"
                              : file == "nan_vertex.off"
                                  ? "in/stream_nan_vertex.yaml"
                                  : file;
    add("render", "scene", problem, "render " + scene + " --out {out}/r", file);
  }
  add("render", "--out", "parent is a file",
      "render in/stream.yaml --out in/plain.txt/r", "in/plain.txt/r");

  // stream and demo.
  add("stream", "scene", "binary garbage",
      "stream in/garbage.yaml --out {out}/s", "in/garbage.yaml");
  add("stream", "scene", "wrong kind (perception config)",
      "stream in/perception.yaml --out {out}/s", "in/perception.yaml");
  add("stream", "scene", "mesh of binary garbage",
      "stream in/stream_garbage_mesh.yaml --out {out}/s", "garbage.ply");
  add("stream", "--library", "wrong kind (perception config as entry)",
      "stream in/stream.yaml --out {out}/s --frames 2 --library "
      "in/lib_perception",
      "perception.yaml");
  add("stream", "--out", "a file", "stream in/stream.yaml --out in/plain.txt",
      "in/plain.txt");
  add("demo", "--out", "parent is a file", "demo --out in/plain.txt/d",
      "in/plain.txt/d");

  // stream --replay.
  for (const auto& [problem, folder] :
       std::vector<std::pair<std::string, std::string>>{
           {"missing folder", "in/none"},
           {"a file", "in/plain.txt"},
           {"empty folder", "in/folder"},
           {"a PCD of binary garbage", "in/replay_garbage"}}) {
    add("stream", "--replay", problem,
        "stream --replay " + folder + " --out {out}/s", folder);
  }
  add("stream", "--replay", "with a SCENE too",
      "stream in/stream.yaml --replay in/replay --out {out}/s", "--replay");
  add("stream", "--robot", "missing file",
      "stream --replay in/replay --robot in/missing.yaml --out {out}/s",
      "in/missing.yaml");
  add("stream", "--robot", "wrong kind (perception config)",
      "stream --replay in/replay --robot in/perception.yaml --out {out}/s",
      "in/perception.yaml");
  add("stream", "--robot", "non-finite number",
      "stream --replay in/replay --robot in/nan_stream.yaml --out {out}/s",
      "in/nan_stream.yaml");
  add("stream", "--rate", "not a number",
      "stream --replay in/replay --rate nan --out {out}/s", "--rate");
  add("stream", "--rate", "without --replay",
      "stream in/stream.yaml --rate 30 --out {out}/s", "--rate");

  // soak.
  for (const auto& [flag, value] :
       std::vector<std::pair<std::string, std::string>>{
           {"--scenes", "-3"},
           {"--starts", "0"},
           {"--duration", "nan"},
           {"--shard", "2/2"},
           {"--jobs", "-1"},
           {"--clouds", "1e3"},
           {"--stream", "-1"},
           {"--stream-duration", "inf"}}) {
    const std::string kind = flag == "--clouds"            ? "--fit "
                             : flag == "--stream-duration" ? "--stream 2 "
                                                           : "";
    add("soak", flag, "bad value (" + value + ")",
        "soak " + kind + flag + " " + value + " --out {out}/s.json", flag);
  }
  add("soak", "--stream", "with --fit",
      "soak --fit --stream 2 --out {out}/s.json", "--stream");
  add("soak", "--merge", "missing file",
      "soak --merge in/missing.json --out {out}/s.json", "in/missing.json");
  add("soak", "--merge", "binary garbage",
      "soak --merge in/merge/summary.json --out {out}/s.json",
      "in/merge/summary.json");
  add("soak", "--merge", "wrong kind (perception config)",
      "soak --merge in/perception.yaml --out {out}/s.json",
      "in/perception.yaml");
  add("soak", "--out", "missing folder",
      "soak --scenes 1 --starts 1 --out {out}/none/s.json", "none/s.json");

  // validate.
  add("validate", "--meshes", "missing folder",
      "validate --meshes in/none --out {out}/v", "in/none");
  add("validate", "--meshes", "only a mesh with a face index out of range",
      "validate --meshes in/bad_meshes --points 200 --out {out}/v",
      "bad_face.off");
  const std::string validate_ok =
      "validate --meshes in/meshes --points 200 --out {out}/v --classes ";
  add("validate", "--classes", "empty file", validate_ok + "in/empty.csv",
      "in/empty.csv");
  add("validate", "--classes", "binary garbage (CSV)",
      validate_ok + "in/garbage.csv", "in/garbage.csv");
  add("validate", "--classes", "binary garbage (.cla)",
      validate_ok + "in/garbage.cla", "in/garbage.cla");
  add("validate", "--out", "parent is a file",
      "validate --meshes in/meshes --points 200 --out in/plain.txt/v",
      "in/plain.txt/v");
  add("validate", "--merge", "summary.json of binary garbage",
      "validate --merge in/merge --out {out}/v", "in/merge/summary.json");
  return cases;
}

// ---------------------------------------------------------------------------
// Running.

std::string Replace(std::string text, const std::string& from,
                    const std::string& to) {
  for (size_t at = text.find(from); at != std::string::npos;
       at = text.find(from, at + to.size())) {
    text.replace(at, from.size(), to);
  }
  return text;
}

std::vector<std::string> Entries(const std::string& folder) {
  std::vector<std::string> names;
  for (const auto& entry : fs::recursive_directory_iterator(folder)) {
    names.push_back(fs::relative(entry.path(), folder).string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

Outcome RunCase(const TempDir& dir, const TempDir& capture, size_t index,
                const Case& c) {
  const std::string out = "out/" + std::to_string(index);
  fs::create_directories(dir.File(out));
  const std::string so = capture.File(std::to_string(index) + ".out");
  const std::string se = capture.File(std::to_string(index) + ".err");
  // `timeout` turns a hang into exit code 124.
  const std::string line = "cd '" + dir.path() + "' && timeout 60 '" +
                           DsavoidBinary() + "' " +
                           Replace(c.args, "{out}", out) + " > '" + so +
                           "' 2> '" + se + "' < /dev/null";
  const int status = std::system(line.c_str());
  Outcome outcome;
  outcome.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + status;
  outcome.out = ReadAll(so);
  outcome.err = ReadAll(se);
  outcome.left = Entries(dir.File(out));
  return outcome;
}

// The message for the table: its first line, `|` escaped.
std::string TableText(const std::string& text) {
  std::string line = text.substr(0, text.find('\n'));
  return Replace(line, "|", "\\|");
}

TEST(BadInputTest, EveryCommandRejectsEveryBadInput) {
  TempDir dir;
  TempDir capture;
  ASSERT_NO_FATAL_FAILURE(WriteInputs(dir));
  const std::vector<std::string> inputs_before = Entries(dir.File("in"));
  const std::vector<Case> cases = Cases();
  std::vector<Outcome> outcomes(cases.size());
  std::atomic<size_t> next{0};
  const auto worker = [&] {
    for (size_t k = next++; k < cases.size(); k = next++) {
      outcomes[k] = RunCase(dir, capture, k, cases[k]);
    }
  };
  const unsigned threads =
      std::clamp(std::thread::hardware_concurrency(), 2u, 4u);
  std::vector<std::thread> pool;
  for (unsigned t = 0; t < threads; ++t) pool.emplace_back(worker);
  for (std::thread& t : pool) t.join();

  const std::string usage = "Run 'dsavoid --help' for usage.";
  std::ostringstream table;
  table << "| command | flag | bad input | exit | message |\n"
        << "|---|---|---|---|---|\n";
  for (size_t k = 0; k < cases.size(); ++k) {
    const Case& c = cases[k];
    const Outcome& o = outcomes[k];
    SCOPED_TRACE("case " + std::to_string(k) + ": dsavoid " + c.args +
                 "\nstderr: " + o.err);
    EXPECT_EQ(o.exit_code, 2);
    // One message naming the file: `dsavoid: ...` on one line (a command
    // line error adds the usage hint).
    EXPECT_EQ(o.err.rfind("dsavoid: ", 0), 0u);
    EXPECT_NE(o.err.find(c.named), std::string::npos) << "names " << c.named;
    std::vector<std::string> lines;
    std::istringstream err(o.err);
    for (std::string l; std::getline(err, l);) lines.push_back(l);
    EXPECT_TRUE(lines.size() == 1 || (lines.size() == 2 && lines[1] == usage))
        << lines.size() << " lines";
    EXPECT_EQ(o.out, "");
    // No output file, no temporary file, no folder.
    EXPECT_TRUE(o.left.empty()) << "left: " << o.left.front();
    table << "| " << c.command << " | `" << c.flag << "` | " << c.problem
          << " | " << o.exit_code << " | `" << TableText(o.err) << "` |\n";
  }
  // Nothing written next to the inputs either.
  EXPECT_EQ(Entries(dir.File("in")), inputs_before);

  const char* table_path = std::getenv("DSAVOID_BAD_INPUT_TABLE");
  if (table_path != nullptr && *table_path != '\0') {
    std::ofstream file(table_path);
    file << table.str();
    EXPECT_TRUE(file.good()) << table_path;
  }
}

}  // namespace
}  // namespace dsavoid
