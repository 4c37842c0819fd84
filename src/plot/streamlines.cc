#include "dsavoid/plot/streamlines.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace dsavoid {
namespace plot {

bool StreamlineOptions::IsValid(std::string* why) const {
  const auto fail = [why](const std::string& message) {
    if (why != nullptr) *why = message;
    return false;
  };
  if (!(std::isfinite(spacing) && spacing > 0 && spacing <= 1)) {
    return fail("streamline spacing must be in (0, 1], got " +
                std::to_string(spacing));
  }
  if (!(std::isfinite(step) && step > 0 && step <= 1)) {
    return fail("streamline step must be in (0, 1], got " +
                std::to_string(step));
  }
  if (!(std::isfinite(min_length) && min_length >= 0)) {
    return fail("streamline min_length must be >= 0, got " +
                std::to_string(min_length));
  }
  if (!(std::isfinite(min_relative_speed) && min_relative_speed >= 0)) {
    return fail("streamline min_relative_speed must be >= 0, got " +
                std::to_string(min_relative_speed));
  }
  if (max_steps <= 0) {
    return fail("streamline max_steps must be > 0, got " +
                std::to_string(max_steps));
  }
  return true;
}

namespace {

// Tracing happens in cell units: q = ((x - x_min) / cx, (y - y_min) / cy),
// so one step has the same length on screen along both axes.
class Tracer {
 public:
  Tracer(const PlaneField& field, const PlotRange& range,
         const StreamlineOptions& options)
      : field_(field), range_(range), options_(options) {
    const double size = std::max(range.width(), range.height());
    const double cell = options.spacing * size;
    nx_ = std::max(1, static_cast<int>(std::ceil(range.width() / cell - 1e-9)));
    ny_ =
        std::max(1, static_cast<int>(std::ceil(range.height() / cell - 1e-9)));
    cx_ = range.width() / nx_;
    cy_ = range.height() / ny_;
    owner_.assign(static_cast<size_t>(nx_) * ny_, -1);
  }

  int nx() const { return nx_; }
  int ny() const { return ny_; }

  Eigen::Vector2d ToPlane(const Eigen::Vector2d& q) const {
    return {range_.x_min + q.x() * cx_, range_.y_min + q.y() * cy_};
  }

  // Velocity in cell units; false where undefined.
  bool Velocity(const Eigen::Vector2d& q, Eigen::Vector2d* w) const {
    Eigen::Vector2d v;
    if (!field_(ToPlane(q), &v) || !v.allFinite()) return false;
    *w = Eigen::Vector2d(v.x() / cx_, v.y() / cy_);
    return true;
  }

  void SetSpeedFloor(double floor) { speed_floor_ = floor; }

  int Cell(const Eigen::Vector2d& q) const {
    const int i = std::clamp(static_cast<int>(std::floor(q.x())), 0, nx_ - 1);
    const int j = std::clamp(static_cast<int>(std::floor(q.y())), 0, ny_ - 1);
    return j * nx_ + i;
  }
  bool Inside(const Eigen::Vector2d& q) const {
    return q.x() >= 0 && q.y() >= 0 && q.x() <= nx_ && q.y() <= ny_;
  }
  int& owner(int cell) { return owner_[cell]; }

  // Unit direction of the flow (times sign) at q; false to stop.
  bool Direction(const Eigen::Vector2d& q, double sign,
                 Eigen::Vector2d* u) const {
    Eigen::Vector2d w;
    if (!Velocity(q, &w)) return false;
    const double speed = w.norm();
    if (!(speed > speed_floor_) || speed == 0.0) return false;
    *u = sign * w / speed;
    return true;
  }

  // Traces from q0 (whose cell is already owned by `id`) in direction
  // `sign`; appends points after q0 to `out` and returns the path length.
  double Trace(const Eigen::Vector2d& q0, double sign, int id,
               std::vector<Eigen::Vector2d>* out) {
    const double h = options_.step;
    const int max_in_cell = static_cast<int>(std::ceil(4.0 / h));
    Eigen::Vector2d q = q0;
    int cell = Cell(q);
    int in_cell = 0;
    double length = 0.0;
    Eigen::Vector2d previous = Eigen::Vector2d::Zero();
    for (int n = 0; n < options_.max_steps; ++n) {
      Eigen::Vector2d u1;
      Eigen::Vector2d u2;
      if (!Direction(q, sign, &u1)) break;
      if (!Direction(q + 0.5 * h * u1, sign, &u2)) break;
      // A sharp turn within one step: an equilibrium or a flip of the field
      // (a saddle); tracing on would only jitter.
      if (u1.dot(u2) < 0.7 || (n > 0 && previous.dot(u2) < 0.7)) break;
      previous = u2;
      Eigen::Vector2d next = q + h * u2;
      if (!Inside(next)) break;
      Eigen::Vector2d probe;
      if (!Velocity(next, &probe)) {
        // Ends at the edge of the undefined region (an obstacle), found by
        // bisection along the step, rather than a step short of it.
        double lo = 0.0;
        double hi = 1.0;
        for (int i = 0; i < 10; ++i) {
          const double mid = 0.5 * (lo + hi);
          (Velocity(q + mid * h * u2, &probe) ? lo : hi) = mid;
        }
        if (lo > 0.0) out->push_back(q + lo * h * u2);
        break;
      }
      const int next_cell = Cell(next);
      if (next_cell != cell) {
        if (owner_[next_cell] != -1) break;
        owner_[next_cell] = id;
        cell = next_cell;
        in_cell = 0;
      } else if (++in_cell > max_in_cell) {
        break;  // circling an equilibrium inside one cell
      }
      length += (next - q).norm();
      q = next;
      out->push_back(q);
    }
    return length;
  }

 private:
  const PlaneField& field_;
  PlotRange range_;
  StreamlineOptions options_;
  int nx_ = 1;
  int ny_ = 1;
  double cx_ = 1.0;
  double cy_ = 1.0;
  double speed_floor_ = 0.0;
  std::vector<int> owner_;
};

}  // namespace

std::vector<Streamline> TraceStreamlines(const PlaneField& field,
                                         const PlotRange& range,
                                         const StreamlineOptions& options) {
  std::string why;
  if (!range.IsValid(&why)) {
    throw std::invalid_argument("TraceStreamlines: " + why);
  }
  if (!options.IsValid(&why)) {
    throw std::invalid_argument("TraceStreamlines: " + why);
  }
  Tracer tracer(field, range, options);
  const int nx = tracer.nx();
  const int ny = tracer.ny();

  // Speed floor from the median speed over the cell centres.
  std::vector<double> speeds;
  speeds.reserve(static_cast<size_t>(nx) * ny);
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      Eigen::Vector2d w;
      if (tracer.Velocity(Eigen::Vector2d(i + 0.5, j + 0.5), &w)) {
        speeds.push_back(w.norm());
      }
    }
  }
  if (speeds.empty()) return {};
  std::nth_element(speeds.begin(), speeds.begin() + speeds.size() / 2,
                   speeds.end());
  tracer.SetSpeedFloor(options.min_relative_speed * speeds[speeds.size() / 2]);

  // Seeds from the border inwards (ring by ring), so that flows entering
  // the window start at its edge.
  std::vector<int> order(static_cast<size_t>(nx) * ny);
  std::iota(order.begin(), order.end(), 0);
  const auto ring = [nx, ny](int cell) {
    const int i = cell % nx;
    const int j = cell / nx;
    return std::min({i, j, nx - 1 - i, ny - 1 - j});
  };
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return ring(a) < ring(b); });

  std::vector<Streamline> lines;
  int id = 0;
  for (const int cell : order) {
    if (tracer.owner(cell) != -1) continue;
    const Eigen::Vector2d seed(cell % nx + 0.5, cell / nx + 0.5);
    Eigen::Vector2d probe;
    if (!tracer.Velocity(seed, &probe)) continue;
    tracer.owner(cell) = id;
    std::vector<Eigen::Vector2d> forward;
    std::vector<Eigen::Vector2d> backward;
    const double length = tracer.Trace(seed, 1.0, id, &forward) +
                          tracer.Trace(seed, -1.0, id, &backward);
    if (length < options.min_length) {
      // Too short to read: release its cells but keep the seed cell taken,
      // so the same seed is not tried again.
      for (int c = 0; c < nx * ny; ++c) {
        if (tracer.owner(c) == id && c != cell) tracer.owner(c) = -1;
      }
      ++id;
      continue;
    }
    Streamline line;
    line.reserve(forward.size() + backward.size() + 1);
    for (auto it = backward.rbegin(); it != backward.rend(); ++it) {
      line.push_back(tracer.ToPlane(*it));
    }
    line.push_back(tracer.ToPlane(seed));
    for (const Eigen::Vector2d& q : forward) line.push_back(tracer.ToPlane(q));
    lines.push_back(std::move(line));
    ++id;
  }
  return lines;
}

}  // namespace plot
}  // namespace dsavoid
