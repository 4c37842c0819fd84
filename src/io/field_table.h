#pragma once
// The check shared by the writers of the `dsavoid field` table (CSV, .npy).

#include <stdexcept>
#include <string>

#include <Eigen/Core>

namespace dsavoid {

// Throws std::invalid_argument `<caller>: points, nominal, modulated must be
// d x N and gamma_min N` unless the sizes agree.
inline void CheckFieldTable(const char* caller, const Eigen::MatrixXd& points,
                            const Eigen::MatrixXd& nominal,
                            const Eigen::MatrixXd& modulated,
                            const Eigen::VectorXd& gamma_min) {
  const Eigen::Index d = points.rows();
  const Eigen::Index n = points.cols();
  if (nominal.rows() != d || nominal.cols() != n || modulated.rows() != d ||
      modulated.cols() != n || gamma_min.size() != n) {
    throw std::invalid_argument(
        std::string(caller) +
        ": points, nominal, modulated must be d x N and gamma_min N");
  }
}

}  // namespace dsavoid
