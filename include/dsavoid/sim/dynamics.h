#pragma once
/// @file
/// The nominal dynamical system f(t, x) that the obstacle avoidance
/// modulates (paper Eqs. 1-2: xdot = f(x) autonomous, xdot = f(t, x)
/// non-autonomous), and the error type of bad DS definitions.

#include <memory>
#include <stdexcept>
#include <string>

#include <Eigen/Core>

namespace dsavoid {

/// A bad DS definition. `field` names the offending part as in the scene
/// file's `ds` mapping (e.g. `expressions[1]`, `covariances[0]`; MakeDynamics
/// prefixes `ds.`), `problem` says what is wrong. what() reads
/// `<field>: <problem>`.
class DynamicsError : public std::invalid_argument {
 public:
  DynamicsError(const std::string& field, const std::string& problem)
      : std::invalid_argument(field + ": " + problem),
        field_(field),
        problem_(problem) {}

  const std::string& field() const { return field_; }
  const std::string& problem() const { return problem_; }

 private:
  std::string field_;
  std::string problem_;
};

/// A nominal DS f: (t, x) -> xdot in dimension d (2 <= d <= 16), in the
/// world frame W, x in scene units, t in seconds, xdot in scene units per
/// second.
///
/// Every DS has a target xi* (paper Sec. 4): the attractor of a stable DS,
/// the centre of a limit cycle. The simulator's `reached` test measures the
/// distance to it, and SetTarget moves it at run time (the attractor of a
/// linear or GMR DS moves with it; see each implementation).
///
/// Evaluation allocates nothing. Implementations may keep scratch space, so
/// one object must not be evaluated from two threads at once: Clone it.
class Dynamics {
 public:
  virtual ~Dynamics() = default;

  /// The state dimension d.
  int dimension() const { return dimension_; }

  /// Type name as written in scene files, e.g. "linear".
  virtual std::string type_name() const = 0;

  /// f(t, x) written to `f_W` (size d). A formula may produce a non-finite
  /// value (e.g. log of a negative number); callers check.
  /// @throws std::invalid_argument if x or f has the wrong size.
  virtual void Evaluate(double t, const Eigen::Ref<const Eigen::VectorXd>& x_W,
                        Eigen::Ref<Eigen::VectorXd> f_W) const = 0;

  /// The target xi* in W (size d).
  const Eigen::VectorXd& target() const { return target_; }

  /// Moves the target. Allocates nothing.
  /// @throws std::invalid_argument on a wrong size or a non-finite entry.
  void SetTarget(const Eigen::Ref<const Eigen::VectorXd>& target_W);

  /// A deep copy, evaluable independently (e.g. in another thread).
  virtual std::unique_ptr<Dynamics> Clone() const = 0;

 protected:
  /// @throws DynamicsError (field `target`) unless 2 <= dimension <= 16 and
  ///   target has size d and finite entries.
  Dynamics(int dimension, const Eigen::VectorXd& target);
  Dynamics(const Dynamics&) = default;
  Dynamics& operator=(const Dynamics&) = default;

  /// Called after the target changed (for implementations that bind it).
  virtual void OnTargetChanged() {}

  /// Throws std::invalid_argument unless x and f have size d.
  void CheckSizes(const Eigen::Ref<const Eigen::VectorXd>& x_W,
                  const Eigen::Ref<Eigen::VectorXd>& f_W) const;

 private:
  int dimension_;
  Eigen::VectorXd target_;
};

}  // namespace dsavoid
