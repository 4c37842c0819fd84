#include "cli/field_command.h"

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "dsavoid/io/atomic_file.h"
#include "dsavoid/io/csv.h"
#include "dsavoid/io/input_error.h"
#include "dsavoid/io/npy.h"
#include "dsavoid/io/scene.h"
#include "dsavoid/io/yaml_field.h"
#include "dsavoid/sim/batch_field.h"
#include "dsavoid/sim/dynamics.h"
#include "dsavoid/sim/scene_simulation.h"

namespace dsavoid {
namespace {

struct FieldOptions {
  std::string scene_path;
  std::string points_path;
  double time = 0.0;
  std::string out_path;
  std::string format = "csv";
};

std::string PointLabel(const Eigen::MatrixXd& points, Eigen::Index j) {
  std::string label = "point " + std::to_string(j + 1) + " (";
  for (Eigen::Index i = 0; i < points.rows(); ++i) {
    label += (i == 0 ? "" : ", ") + FormatNumber(points(i, j));
  }
  return label + ")";
}

void RunField(const FieldOptions& options) {
  if (!std::isfinite(options.time)) {
    throw InputError(
        "command line", "--time",
        "must be a finite number, got " + FormatNumber(options.time));
  }
  const Scene scene = LoadScene(options.scene_path);
  const std::unique_ptr<Dynamics> dynamics = MakeSceneDynamics(scene);
  const Eigen::MatrixXd points =
      options.format == "npy"
          ? ReadPointsNpy(options.points_path, scene.dimension)
          : ReadPointsCsv(options.points_path, scene.dimension);
  const Eigen::Index d = scene.dimension;
  const Eigen::Index n = points.cols();
  const auto check = [&](const FieldBatchResult& batch) {
    if (!batch.ok()) {
      throw InputError(options.points_path,
                       PointLabel(points, batch.first_nonfinite_nominal),
                       "the nominal velocity is not finite there");
    }
  };
  if (options.format == "npy") {
    // The output table (N, 3d + 1) in C order is the memory of this
    // (3d + 1) x N matrix: the batch writes into its columns and the file
    // is the header and that memory, with no copy.
    Eigen::MatrixXd table(3 * d + 1, n);
    table.topRows(d) = points;
    check(EvaluateSceneField(scene, *dynamics, options.time, points,
                             {table.data() + 2 * d, table.data() + d,
                              table.data() + 3 * d, 3 * d + 1}));
    AtomicFile out(options.out_path.empty() ? "-" : options.out_path);
    out.Write(NpyHeader(n, 3 * d + 1));
    out.Write(reinterpret_cast<const char*>(table.data()),
              static_cast<size_t>(table.size()) * sizeof(double));
    out.Commit();
    return;
  }
  Eigen::MatrixXd nominal(d, n);
  Eigen::MatrixXd modulated(d, n);
  Eigen::VectorXd gamma_min(n);
  check(
      EvaluateSceneField(scene, *dynamics, options.time, points,
                         {modulated.data(), nominal.data(), gamma_min.data()}));
  AtomicFile out(options.out_path.empty() ? "-" : options.out_path);
  WriteFieldCsv(out, points, nominal, modulated, gamma_min);
  out.Commit();
}

}  // namespace

void RegisterFieldCommand(CLI::App& app) {
  auto options = std::make_shared<FieldOptions>();
  CLI::App* field = app.add_subcommand(
      "field",
      "Nominal and modulated velocity of a scene at given points (CSV)");
  field->add_option("--scene", options->scene_path, "Scene file (YAML)")
      ->required()
      ->type_name("S.yaml");
  field
      ->add_option("--points", options->points_path,
                   "Points CSV, header x1,...,xd, one point per line")
      ->required()
      ->type_name("P.csv");
  field
      ->add_option("--time", options->time,
                   "Time t in s passed to the nominal DS (default 0); "
                   "obstacles stay at their scene pose")
      ->type_name("T");
  field
      ->add_option("--out", options->out_path,
                   "Output CSV x1..xd,f1..fd,v1..vd,gamma_min (default: "
                   "stdout)")
      ->type_name("V.csv");
  field
      ->add_option("--format", options->format,
                   "Format of --points and --out: csv (default) or npy "
                   "(NumPy .npy, float64: points (N, d), output (N, 3d+1) "
                   "with the CSV's columns)")
      ->check(CLI::IsMember({"csv", "npy"}))
      ->type_name("csv|npy");
  field->callback([options] { RunField(*options); });
}

}  // namespace dsavoid
