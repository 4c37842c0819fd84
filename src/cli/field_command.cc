#include "cli/field_command.h"

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "cli/output.h"
#include "dsavoid/core/modulator.h"
#include "dsavoid/core/obstacle.h"
#include "dsavoid/io/csv.h"
#include "dsavoid/io/input_error.h"
#include "dsavoid/io/scene.h"
#include "dsavoid/io/yaml_field.h"
#include "dsavoid/sim/dynamics.h"
#include "dsavoid/sim/scene_simulation.h"

namespace dsavoid {
namespace {

struct FieldOptions {
  std::string scene_path;
  std::string points_path;
  double time = 0.0;
  std::string out_path;
};

struct FieldResult {
  Eigen::MatrixXd nominal;    // d x N
  Eigen::MatrixXd modulated;  // d x N
  Eigen::VectorXd gamma_min;  // N
};

std::string PointLabel(const Eigen::MatrixXd& points, Eigen::Index j) {
  std::string label = "point " + std::to_string(j + 1) + " (";
  for (Eigen::Index i = 0; i < points.rows(); ++i) {
    label += (i == 0 ? "" : ", ") + FormatNumber(points(i, j));
  }
  return label + ")";
}

// Modulates the nominal field at every point with the fixed-size Modulator
// of dimension D.
template <int D>
FieldResult ComputeField(const Scene& scene, const Dynamics& dynamics,
                         const Eigen::MatrixXd& points, double t,
                         const std::string& points_path) {
  const Modulator<D> modulator(ConvertObstacles<D>(scene.obstacles),
                               scene.modulation);
  const Eigen::Index n = points.cols();
  const Eigen::Index d = points.rows();
  FieldResult result{Eigen::MatrixXd(d, n), Eigen::MatrixXd(d, n),
                     Eigen::VectorXd(n)};
  for (Eigen::Index j = 0; j < n; ++j) {
    const Eigen::VectorXd x = points.col(j);
    Eigen::VectorXd f(d);
    dynamics.Evaluate(t, x, f);
    if (!f.allFinite()) {
      throw InputError(points_path, PointLabel(points, j),
                       "the nominal velocity is not finite there");
    }
    const Vec<D> x_fixed = x;
    const Vec<D> f_fixed = f;
    const Modulated<D> m = modulator.Modulate(x_fixed, f_fixed);
    result.nominal.col(j) = f;
    result.modulated.col(j) = Eigen::VectorXd(m.velocity);
    result.gamma_min[j] = m.gamma_min;
  }
  return result;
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
      ReadPointsCsv(options.points_path, scene.dimension);
  FieldResult field;
  switch (scene.dimension) {
    case 2:
      field = ComputeField<2>(scene, *dynamics, points, options.time,
                              options.points_path);
      break;
    case 3:
      field = ComputeField<3>(scene, *dynamics, points, options.time,
                              options.points_path);
      break;
    default:
      field = ComputeField<Eigen::Dynamic>(scene, *dynamics, points,
                                           options.time, options.points_path);
      break;
  }
  WriteOutput(
      options.out_path,
      FormatFieldCsv(points, field.nominal, field.modulated, field.gamma_min));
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
  field->callback([options] { RunField(*options); });
}

}  // namespace dsavoid
