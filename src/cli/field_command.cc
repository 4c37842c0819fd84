#include "cli/field_command.h"

#include <cmath>
#include <memory>
#include <string>

#include "dsavoid/io/atomic_file.h"
#include "dsavoid/io/field_io.h"
#include "dsavoid/io/input_error.h"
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

std::string PointLabel(const FieldTable& table, Eigen::Index j) {
  std::string label = "point " + std::to_string(j + 1) + " (";
  for (Eigen::Index i = 0; i < table.dimension(); ++i) {
    label += (i == 0 ? "" : ", ") + FormatNumber(table.points()(i, j));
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
  const bool npy = options.format == "npy";
  // The points are read into the first d rows of the output table
  // (docs/performance.md); the batch writes f, v and gamma_min into the
  // other rows and the writers take the table as it is.
  FieldTable table =
      npy ? ReadFieldPointsNpy(options.points_path, scene.dimension)
          : ReadFieldPointsCsv(options.points_path, scene.dimension);
  const Eigen::Index d = scene.dimension;
  const FieldBatchResult batch = EvaluateSceneField(
      scene, *dynamics, options.time, table.points(),
      {table.row(2 * d), table.row(d), table.row(3 * d), table.stride()});
  if (!batch.ok()) {
    throw InputError(options.points_path,
                     PointLabel(table, batch.first_nonfinite_nominal),
                     "the nominal velocity is not finite there");
  }
  AtomicFile out(options.out_path.empty() ? "-" : options.out_path);
  if (npy) {
    WriteFieldTableNpy(out, table);
  } else {
    WriteFieldTableCsv(out, table);
  }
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
