#pragma once
/// @file
/// The world model the controller reads (paper Fig. 11): perceived objects
/// are tracked, inflated by what we do not know and handed to the control
/// thread as one Modulator, without locks; the control thread modulates,
/// queries Gamma and clearance, and checks the quasi-static assumption at
/// every step, never waiting and never allocating.

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "dsavoid/core/modulator.h"
#include "dsavoid/core/triple_buffer.h"
#include "dsavoid/core/types.h"
#include "dsavoid/library/quasi_static.h"
#include "dsavoid/library/safety_inflation.h"
#include "dsavoid/library/tracker.h"

namespace dsavoid {

/// Options of the WorldModel, with their defaults.
struct WorldModelOptions {
  TrackerOptions tracker;
  InflationOptions inflation;
  QuasiStaticOptions quasi_static;
  /// Culling of far obstacles (footnote 7) is on: sigma = 1e-2, so an
  /// obstacle with Gamma^(-1/rho) <= 1e-2 (farther than about 10 inflated
  /// radii for rho = 1) costs one Gamma evaluation and no weights; the
  /// price is a velocity step of at most 1 % of |f| when an obstacle enters
  /// or leaves the relevant set (docs/world_model.md).
  ///
  /// Far obstacles are left out altogether (ModulationOptions::
  /// ignore_irrelevant, footnote 7 literally): also from the weights of the
  /// relevant ones, so that hundreds of far obstacles cost about as much
  /// per control step as none; the velocity step when an obstacle enters or
  /// leaves is bounded in docs/world_model.md. The quasi-static check then
  /// covers the relevant obstacles only.
  ModulationOptions modulation = {1e-2, InteriorPolicy::kEscapeNormal,
                                  /*prefilter=*/true,
                                  /*ignore_irrelevant=*/true};
  /// If true, every obstacle carries its tracked velocity v_o and the
  /// modulation is xdot = M (f - v_o) + v_o (Eq. 27 with moving obstacles,
  /// see Modulator); if false (the paper's quasi-static case) v_o = 0 and
  /// the motion enters through eta and rho only.
  bool use_obstacle_velocity = false;
  /// Publish tentative tracks too (an object then enters the controller at
  /// its first frame instead of after TrackerOptions::frames_to_confirm).
  bool publish_tentative = false;
  /// Tail effect of every obstacle (kappa of Eq. 23).
  bool tail_effect = true;

  /// True if the options are usable; otherwise `why` says what is wrong.
  bool IsValid(std::string* why) const;
};

/// One obstacle published by an Update.
struct WorldObstacle {
  int id = -1;
  TrackStatus status = TrackStatus::kTentative;
  Vec<3> position_W = Vec<3>::Zero();  ///< filtered centroid (m)
  Vec<3> velocity_W = Vec<3>::Zero();  ///< m/s
  Inflation inflation;                 ///< eta, rho and every term
};

/// What one Update did.
struct WorldUpdate {
  TrackerUpdate tracker;
  /// The published obstacles, in the order of the control thread's
  /// obstacle indices.
  std::vector<WorldObstacle> obstacles;
  /// The same obstacles as the control thread evaluates them (envelope,
  /// inflated eta and rho, tail effect, velocity; named `track <id>`), for
  /// figures and logs.
  std::vector<Obstacle<3>> published;
};

/// The result of one control step.
struct ControlStep {
  Modulated<3> modulated;  ///< xdot, Gamma_min, closest index, status
  /// This step switched to an obstacle set newer than the previous step's.
  bool new_world = false;
  /// Frame time of the obstacle set used (s); -infinity before the first
  /// Update, and `world_age` = t - world_time.
  double world_time = -std::numeric_limits<double>::infinity();
  double world_age = std::numeric_limits<double>::infinity();
  int num_obstacles = 0;
  /// Largest quasi-static ratio over the obstacles (QuasiStaticRatio, with
  /// the robot velocity taken as the modulated xdot), the id of that
  /// obstacle (-1 if none), the number of obstacles whose ratio is above
  /// QuasiStaticOptions::max_ratio with a significant approach speed
  /// (violations, CheckQuasiStatic) and above it at all (raw, the
  /// tracks' velocity noise included) at this step.
  double max_quasi_static_ratio = 0.0;
  int worst_id = -1;
  int quasi_static_violations = 0;
  int quasi_static_raw_violations = 0;
};

/// Gamma and clearance at a point.
struct WorldQuery {
  /// min_k Gamma_k of the inflated obstacles (+infinity if none) and the
  /// id of that obstacle (-1 if none).
  double gamma_min = std::numeric_limits<double>::infinity();
  int closest_id = -1;
  /// First-order distance (m) to the inflated surface of that obstacle:
  /// (Gamma - 1) / |grad Gamma|, exact on the surface, negative inside;
  /// +infinity if there is no obstacle.
  double clearance = std::numeric_limits<double>::infinity();
};

/// Counters of the quasi-static check since construction.
struct QuasiStaticSummary {
  std::int64_t steps = 0;            ///< control steps
  std::int64_t violating_steps = 0;  ///< steps with at least one violation
  std::int64_t violations = 0;       ///< (obstacle, step) pairs: violations
  /// (obstacle, step) pairs above max_ratio, significant or not.
  std::int64_t raw_violations = 0;
  double max_ratio = 0.0;  ///< largest ratio seen
};

/// The world model of the loop (see the file comment).
///
/// Threads: Update (and tracker()) from one perception thread; the control
/// functions (ModulatedVelocity, Query, quasi_static_ratios, obstacle_id,
/// quasi_static_summary) from one control thread. The two sides share only
/// a TripleBuffer: the control side never waits for perception, and
/// allocates and frees nothing (Update does, on its own thread).
class WorldModel {
 public:
  /// @throws std::invalid_argument if the options are not valid.
  explicit WorldModel(WorldModelOptions options = {});

  WorldModel(const WorldModel&) = delete;
  WorldModel& operator=(const WorldModel&) = delete;

  /// Perception thread: tracks one frame of observations taken at `time_s`,
  /// inflates every (confirmed) track and publishes the obstacle set.
  /// @throws std::invalid_argument as Tracker::Update; nothing is
  ///   published then.
  WorldUpdate Update(const std::vector<ObservedObject>& observations,
                     double time_s);

  /// Perception thread: the tracker's state.
  const Tracker& tracker() const { return tracker_; }

  /// Control thread: the modulated velocity at `x_W` for the nominal
  /// velocity `f_W` at control time `t_s`, using the newest published set,
  /// and the quasi-static check of every obstacle. Wait-free, allocates
  /// nothing.
  /// @throws std::invalid_argument as Modulator::Modulate.
  ControlStep ModulatedVelocity(const Vec<3>& x_W, const Vec<3>& f_W,
                                double t_s);

  /// Control thread: Gamma and clearance at `x_W` (newest set).
  /// Wait-free, allocates nothing.
  WorldQuery Query(const Vec<3>& x_W);

  /// Control thread: the quasi-static ratio of each obstacle at the last
  /// ModulatedVelocity (index k as in ControlStep::modulated.closest; 0 for
  /// an obstacle not checked: with ignore_irrelevant, those outside the
  /// relevant set); valid until the next control call.
  const std::vector<double>& quasi_static_ratios() const {
    return buffer_.current().ratios;
  }
  /// Control thread: the id of obstacle k of the current set.
  int obstacle_id(int k) const { return buffer_.current().ids.at(k); }
  /// Control thread: the obstacle set of the last control call (its
  /// Modulator, e.g. for the normal of the closest obstacle or a
  /// boundary-safe step); valid until the next control call.
  const Modulator<3>& modulator() const { return buffer_.current().modulator; }
  /// Control thread: counters of the quasi-static check.
  const QuasiStaticSummary& quasi_static_summary() const { return summary_; }

  const WorldModelOptions& options() const { return options_; }

 private:
  // One published obstacle set with what the control side needs beside
  // the Modulator; `ratios` is scratch the control side writes.
  struct Snapshot {
    Modulator<3> modulator{std::vector<Obstacle<3>>{}};
    std::vector<int> ids;
    std::vector<Vec<3>> velocities_W;
    std::vector<Mat<3>> velocity_covariances_W;  // of the track filters
    std::vector<double> ratios;
    std::vector<int> checked;  // ignoring: the entries of ratios written
    int num_checked = 0;
    double time = -std::numeric_limits<double>::infinity();
  };

  WorldModelOptions options_;
  Tracker tracker_;  // perception side
  TripleBuffer<Snapshot> buffer_;
  QuasiStaticSummary summary_;  // control side
};

}  // namespace dsavoid
