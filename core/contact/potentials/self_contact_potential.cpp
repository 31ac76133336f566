#include "core/contact/potentials/self_contact_potential.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/contact/ccd/bounding_sphere.h"
#include "core/contact/ccd/ccd.h"
#include "core/contact/ccd/separating_axis.h"
#include "core/contact/distance/edge_edge_distance.h"
#include "core/contact/distance/point_triangle_distance.h"
#include "core/contact/potentials/barrier.h"
#include "core/model/sheet.h"

namespace modalfold {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
/// A long step's swept search keeps only the pairs that its moving spheres bring within this
/// many times its inflation somewhere on the path (near_on_path): every use of the path's
/// lists (the CCD at d̂, the line search's energies at d̂, the next lists within the
/// inflation) skips the others anyway, and twice the inflation leaves room for rounding at
/// the lists' edge. The kept pairs, and their order, are those the uses see: results do not
/// change, and the superset's memory stops growing with the square of the mesh.
constexpr double kSweptKeepGapFactor = 2.0;

/// The Hessian entries add_derivatives emits for `constraints`: the upper triangle of each
/// constraint's 3k × 3k block (k vertices).
size_t constraint_hessian_entries(const std::vector<ContactConstraint>& constraints) {
  size_t count = 0;
  for (const auto& c : constraints)
    count += upper_triangle_entries(static_cast<size_t>(3 * c.vertex_count()));
  return count;
}

}  // namespace

SelfContactPotential::SelfContactPotential(const Sheet& sheet, const ContactOptions& options,
                                           ContactHessian hessian)
    : SelfContactPotential(sheet, sheet_contact_body(sheet),
                           options.activation_distance > 0.0 ? options.activation_distance
                                                             : default_activation_distance(sheet),
                           options.mode, hessian) {}

SelfContactPotential::SelfContactPotential(const Sheet& sheet, ContactBody body,
                                           double activation_distance, ContactMode mode,
                                           ContactHessian hessian)
    : mode_(mode),
      hessian_(hessian),
      dhat_(activation_distance),
      band_(kActivationBand * dhat_),
      broad_(std::move(body.mesh), kActivationBand * dhat_,
             (mode == ContactMode::kOn ? kCandidateMargin : kOffCandidateMargin) * dhat_),
      height_field_(broad_.mesh()),
      // Only kAuto asks it (while off).
      relative_tree_(mode == ContactMode::kAuto
                         ? RelativeMotionTree(broad_.mesh(), body.rest_positions)
                         : RelativeMotionTree()),
      mirror_(sheet),
      selection_(std::move(body.selection)),
      kappa_(characteristic_barrier_stiffness(sheet.force_scale(), dhat_)),
      kappa_max_(kMaxStiffnessGrowth * kappa_),
      min_distance_(kInfinity),
      previous_min_distance_(kInfinity) {
  const Eigen::VectorXd& X = body.rest_positions;
  rest_edge_length2_.reserve(broad_.mesh().edges.size());
  for (const auto& e : broad_.mesh().edges) {
    rest_edge_length2_.push_back((X.segment<3>(3 * e[1]) - X.segment<3>(3 * e[0])).squaredNorm());
  }
}

bool SelfContactPotential::update(const Eigen::VectorXd& x) {
  // Off and asked again at the state of the last update (a solve starting where the last
  // one ended): the same answer, and nothing to measure again.
  if (mode_ == ContactMode::kAuto && updated_ && !active_ && x.size() == x_update_.size() &&
      x == x_update_) {
    return false;
  }
  exact_hessian_ = hessian_ == ContactHessian::kExact;
  if (hessian_ == ContactHessian::kAdaptive && updated_ && x.size() == x_update_.size()) {
    double motion2 = 0.0;
    for (Eigen::Index v = 0; v < x.size() / 3; ++v) {
      motion2 =
          std::max(motion2, (x.segment<3>(3 * v) - x_update_.segment<3>(3 * v)).squaredNorm());
    }
    exact_hessian_ = motion2 < (kExactHessianMotion * dhat_) * (kExactHessianMotion * dhat_);
  }
  if (mode_ == ContactMode::kAuto && far_certificate_) {
    // Off without touching the broad phase (which searches again, if ever needed, from its
    // own last build) when no pair and no mirror gap is within the band: by the step
    // max_step certified at the band (for the line search's states, on it up to rounding),
    // or by the height-field certificate and the distances of the pairs it leaves.
    const bool on_certified_step = steps_.on_certified_step(x, kStepCertificateSlack * dhat_);
    const double mirror_gap = mirror_.min_gap(x);
    if (mirror_gap >= band_) {
      double closest = kInfinity;
      bool clear = on_certified_step;
      if (!clear) {
        if (const auto left = pairs_left_by_height_field(x, nullptr, band_)) {
          closest = std::sqrt(smallest_squared_distance(broad_.mesh(), x, *left));
          clear = closest > band_;
        }
      }
      if (clear) {
        constraints_.clear();
        min_distance_ = std::min(closest, mirror_gap);
        x_update_ = x;
        updated_ = true;
        active_ = false;
        broad_.set_margin(kOffCandidateMargin * dhat_);
        return false;
      }
    }
  }
  // The lists hold every pair within the band at x by the uniform motion bound, on a step
  // the relative-motion tree cleared at the band (for the line search's states, on it up to
  // rounding), or by the tree at x.
  auto on_held_step = [&] {
    return steps_.on_held_step(x, kStepCertificateSlack * dhat_, broad_.builds());
  };
  if (!broad_.covers(x, band_) && !on_held_step() &&
      !lists_hold_by_relative_motion(x, nullptr, band_)) {
    const double coverage = steps_.path_coverage(x);
    if (coverage >= band_ + 0.5 * broad_.margin()) {
      broad_.adopt(steps_.path_candidates(), x, coverage);
    } else {
      broad_.update(x);
    }
  }
  if (x.size() == x_trial_.size() && x == x_trial_ && trial_min_distance_ < dhat_) {
    constraints_.swap(trial_constraints_);
    min_distance_ = trial_min_distance_;
    x_trial_.resize(0);
  } else {
    constraints_ = constraints_of(broad_.candidates(), x, min_distance_);
  }
  min_distance_ = std::min(min_distance_, mirror_.min_gap(x));
  x_update_ = x;
  updated_ = true;
  active_ = mode_ == ContactMode::kOn || min_distance_ < band_;
  broad_.set_margin((active_ ? kCandidateMargin : kOffCandidateMargin) * dhat_);
  if (active_) {
    kappa_ =
        update_barrier_stiffness(kappa_, kappa_max_, previous_min_distance_, min_distance_, dhat_);
    previous_min_distance_ = min_distance_;
  }
  return active_;
}

const std::vector<ContactConstraint>& SelfContactPotential::constraints_at(
    const Eigen::VectorXd& x) const {
  if (updated_ && x.size() == x_update_.size() && x == x_update_) return constraints_;
  if (x.size() == x_trial_.size() && x == x_trial_) return trial_constraints_;
  double& min_distance = trial_min_distance_;
  if (broad_.covers(x, dhat_)) {
    trial_constraints_ = constraints_of(broad_.candidates(), x, min_distance);
  } else if (steps_.path_coverage(x) >= dhat_) {
    trial_constraints_ = constraints_of(steps_.path_candidates(), x, min_distance);
  } else {
    trial_constraints_ = constraints_of(box_candidates(broad_.mesh(), x, dhat_), x, min_distance);
  }
  x_trial_ = x;
  return trial_constraints_;
}

std::vector<ContactConstraint> SelfContactPotential::constraints_of(
    const ContactCandidates& candidates, const Eigen::VectorXd& x, double& min_distance) const {
  const double s_hat = dhat_ * dhat_;
  if (!selection_) {
    return build_contact_constraints(broad_.mesh(), candidates, x, s_hat, rest_edge_length2_,
                                     min_distance);
  }
  return build_contact_constraints(broad_.mesh(), selection_->select(candidates), x, s_hat,
                                   rest_edge_length2_, min_distance);
}

double SelfContactPotential::energy(const Eigen::VectorXd& x) const {
  if (!active_) return 0.0;
  const double s_hat = dhat_ * dhat_;
  double sum = 0.0;
  for (const auto& c : constraints_at(x)) sum += constraint_barrier(c, x, s_hat);
  return kappa_ * (sum + mirror_.energy(x, s_hat));
}

void SelfContactPotential::add_derivatives(const Eigen::VectorXd& x, Eigen::VectorXd& gradient,
                                           std::vector<Eigen::Triplet<double>>& hessian) const {
  if (!active_) return;
  const double s_hat = dhat_ * dhat_;
  mirror_.add_derivatives(x, s_hat, kappa_, !exact_hessian_, gradient, hessian);
  Vector12d g;
  Matrix12d H;
  const std::vector<ContactConstraint>& constraints = constraints_at(x);
  const size_t entry_count = hessian.size() + constraint_hessian_entries(constraints);
  // Grown geometrically: a vector the caller keeps then settles at its largest size instead
  // of moving to fresh (page-faulting) memory whenever a few more constraints are active.
  if (entry_count > hessian.capacity())
    hessian.reserve(std::max(entry_count, hessian.capacity() + hessian.capacity() / 2));
  for (const auto& c : constraints) {
    constraint_barrier_derivatives(c, x, s_hat, !exact_hessian_, g, H);
    const int n = c.vertex_count();
    for (int i = 0; i < n; ++i) {
      gradient.segment<3>(3 * c.vertices[i]) += kappa_ * g.segment<3>(3 * i);
      for (int j = 0; j < n; ++j) {
        // The upper triangle in full indices (extra_potential.h): the stencil's vertices are
        // distinct, so block (i, j) lies above the diagonal when vertex i's index is the
        // smaller, and on it (its upper half) when i = j.
        if (c.vertices[i] > c.vertices[j]) continue;
        for (int a = 0; a < 3; ++a) {
          const int row = 3 * c.vertices[i] + a;
          for (int b = i == j ? a : 0; b < 3; ++b) {
            hessian.emplace_back(row, 3 * c.vertices[j] + b, kappa_ * H(3 * i + a, 3 * j + b));
          }
        }
      }
    }
  }
}

void SelfContactPotential::add_gradient(const Eigen::VectorXd& x, Eigen::VectorXd& gradient) const {
  if (!active_) return;
  const double s_hat = dhat_ * dhat_;
  mirror_.add_gradient(x, s_hat, kappa_, gradient);
  Vector12d g;
  for (const auto& c : constraints_at(x)) {
    constraint_barrier_gradient(c, x, s_hat, g);
    for (int i = 0; i < c.vertex_count(); ++i)
      gradient.segment<3>(3 * c.vertices[i]) += kappa_ * g.segment<3>(3 * i);
  }
}

std::size_t SelfContactPotential::hessian_entry_count(const Eigen::VectorXd& x) const {
  if (!active_) return 0;
  return mirror_.hessian_entry_bound() + constraint_hessian_entries(constraints_at(x));
}

std::size_t SelfContactPotential::hessian_entry_count(const Eigen::VectorXd& x,
                                                      const std::vector<int>& sources) const {
  if (!active_) return 0;
  const int most = sources.empty() ? 1 : *std::max_element(sources.begin(), sources.end());
  size_t count = mirror_.hessian_entry_bound() * static_cast<size_t>(most * most);
  for (const auto& c : constraints_at(x)) {
    // Of the constraint's upper triangle, block (i, j), i above j, becomes at most 9 s_i s_j
    // entries and the upper half of block (i, i) at most 6 s_i²: 9 Σ_{i<j} s_i s_j + 6 Σ s_i²,
    // which is (9 (Σ s_i)² + 3 Σ s_i²) / 2.
    size_t sum = 0, sum_of_squares = 0;
    for (int i = 0; i < c.vertex_count(); ++i) {
      const size_t s = static_cast<size_t>(sources[static_cast<size_t>(c.vertices[i])]);
      sum += s;
      sum_of_squares += s * s;
    }
    count += (9 * sum * sum + 3 * sum_of_squares) / 2;
  }
  return count;
}

std::optional<ContactCandidates> SelfContactPotential::pairs_left_by_height_field(
    const Eigen::VectorXd& x, const Eigen::VectorXd* dx, double distance) const {
  const ContactMesh& mesh = broad_.mesh();
  const size_t max_thin =
      static_cast<size_t>(kMaxThinFraction * static_cast<double>(mesh.points.size()));
  std::vector<int> thin;
  if (!height_field_.embeds(x, dx, distance, max_thin, thin)) return std::nullopt;
  if (thin.empty()) return ContactCandidates{};
  std::vector<char> marked(static_cast<size_t>(mesh.vertex_count), 0);
  for (int v : thin) marked[static_cast<size_t>(v)] = 1;
  return box_candidates_involving(mesh, x, dx, distance, marked);
}

bool SelfContactPotential::lists_hold_by_relative_motion(const Eigen::VectorXd& x,
                                                         const Eigen::VectorXd* dx,
                                                         double distance) const {
  if (!far_certificate_ || active_ || !broad_.built() || !relative_tree_.available()) return false;
  const ContactMesh& mesh = broad_.mesh();
  if (relative_tree_build_ != broad_.builds()) {
    relative_tree_.set_reference(mesh, broad_.build_state());
    relative_tree_build_ = broad_.builds();
  }
  const double primitives = static_cast<double>(mesh.points.size() + mesh.edges.size()) +
                            static_cast<double>(mesh.faces.rows());
  const auto missed = relative_tree_.pairs_beyond(
      mesh, x, dx, broad_.radius(), distance,
      static_cast<size_t>(kRelativeMotionVisitsPerPrimitive * primitives));
  return missed.has_value() && missed->size() == 0;
}

double SelfContactPotential::max_step(const Eigen::VectorXd& x, const Eigen::VectorXd& dx) const {
  // Off (kAuto): keep pairs from crossing into d̂ unseen; on: keep them apart.
  const double xi = active_ ? 0.0 : dhat_;
  double t_mirror = mirror_.time_of_impact(x, dx, xi);
  if (t_mirror == 0.0 && xi > 0.0) t_mirror = mirror_.time_of_impact(x, dx, 0.0);
  const double mirror_step = t_mirror < 1.0 ? kStepSafety * t_mirror : 1.0;
  // Off and certified far: no pair can reach d̂ anywhere on the path (clearance of the last
  // build minus twice the motion bound, or the sheet a height field with its stars clear of
  // d̂ on the whole step), so there is nothing to search or sweep.
  if (!active_ && far_certificate_) {
    if (2.0 * broad_.path_motion_since_build(x, dx) < broad_.clearance() - dhat_)
      return mirror_step;
    // Cleared at the band (with the slack), the step also spares the next update its own check.
    if (mode_ == ContactMode::kAuto &&
        height_field_.certifies(x, dx, band_ + kStepCertificateSlack * dhat_)) {
      steps_.remember_certified_step(x, dx);
      return mirror_step;
    }
    if (const auto left = pairs_left_by_height_field(x, &dx, dhat_)) {
      return std::min(mirror_step, time_of_impact(x, dx, dhat_, *left));
    }
  }
  // The kept lists do if they hold every pair that can come within ξ = d̂ on the path (off)
  // or within 2 d̂ (on: d̂ for the line search's energies, with room for its states rounding
  // off the path); otherwise one swept search, grown by the broad phase's radius, serves
  // the CCD, the line search and the next update.
  const double needed = active_ ? 2.0 * dhat_ : dhat_;
  // Off, the lists may also hold by the relative-motion tree. Asked at the band (with the
  // slack), a step it clears spares the update at its end its own question; at d̂, only the
  // step's search.
  if (!broad_.covers_path(x, dx, needed)) {
    // A line-search trial along a curve near the last swept step (its segments bend off
    // that step's by little) is served by that step's candidates.
    if (steps_.segment_coverage(x, dx) >= needed) {
      return std::min(mirror_step, time_of_impact(x, dx, xi, steps_.path_candidates()));
    }
    const bool held_at_band =
        lists_hold_by_relative_motion(x, &dx, band_ + kStepCertificateSlack * dhat_);
    if (held_at_band) steps_.remember_held_step(x, dx, broad_.builds());
    if (held_at_band || lists_hold_by_relative_motion(x, &dx, needed)) {
      return std::min(mirror_step, time_of_impact(x, dx, xi, broad_.candidates()));
    }
  }
  const double inflation = band_ + broad_.margin();
  ContactCandidates storage;
  const SweptPairFilter keep = near_on_path(x, dx, kSweptKeepGapFactor * inflation);
  const ContactCandidates& candidates =
      broad_.swept_candidates(x, dx, needed, inflation, storage, &keep);
  const bool reused = &candidates == &broad_.candidates();
  if (!reused) {
    steps_.remember_path(x, dx, inflation, std::move(storage));
  }
  return std::min(
      mirror_step,
      time_of_impact(x, dx, xi, reused ? broad_.candidates() : steps_.path_candidates()));
}

SweptPairFilter SelfContactPotential::near_on_path(const Eigen::VectorXd& x,
                                                   const Eigen::VectorXd& dx, double gap) const {
  const ContactMesh& mesh = broad_.mesh();
  face_spheres_.reset(static_cast<size_t>(mesh.faces.rows()));
  edge_spheres_.reset(mesh.edges.size());
  SweptPairFilter keep;
  keep.point_triangle = [&mesh, &x, &dx, gap, this](const PointTriangleCandidate& pair) {
    const MovingSphere point = moving_sphere<1>(x, dx, {pair.vertex});
    const MovingSphere& face = face_spheres_.get(pair.face, x, dx, face_vertices(mesh, pair.face));
    return !path_farther_than(point, face, gap);
  };
  keep.edge_edge = [&mesh, &x, &dx, gap, this](const EdgeEdgeCandidate& pair) {
    const MovingSphere& a = edge_spheres_.get(pair.edge0, x, dx, mesh.edges[pair.edge0]);
    const MovingSphere& b = edge_spheres_.get(pair.edge1, x, dx, mesh.edges[pair.edge1]);
    return !path_farther_than(a, b, gap);
  };
  return keep;
}

double SelfContactPotential::time_of_impact(const Eigen::VectorXd& x, const Eigen::VectorXd& dx,
                                            double xi, const ContactCandidates& candidates) const {
  const ContactMesh& mesh = broad_.mesh();
  auto p = [&](int v) -> Eigen::Vector3d { return x.segment<3>(3 * v); };
  auto d = [&](int v) -> Eigen::Vector3d { return dx.segment<3>(3 * v); };
  face_spheres_.reset(static_cast<size_t>(mesh.faces.rows()));
  edge_spheres_.reset(mesh.edges.size());
  double t = 1.0;
  // A pair that two cheap bounds keep farther apart than d̂ (and ξ <= d̂) on the whole path
  // cannot reach ξ and never enters the barrier, so CCD has nothing to add for it (at ξ = 0
  // it could only stop the step short where the gap shrinks, which matters inside the
  // barrier and is kept there). The moving bounding spheres (cached per primitive) go
  // first, the axis through the centres (separating_axis.h) catches most of the rest,
  // neighbours side by side in the sheet; together they more than halve the CCD time
  // (docs/contact.md).
  // ξ is 0 (on) or d̂ (off), so the filters' gap is d̂ either way.
  const double filter_gap = dhat_;
  for (const auto& c : candidates.point_triangle) {
    const int v = c.vertex, f0 = mesh.faces(c.face, 0), f1 = mesh.faces(c.face, 1),
              f2 = mesh.faces(c.face, 2);
    // The spheres' centres are the vertex means the axis test needs.
    const MovingSphere point = moving_sphere<1>(x, dx, {v});
    const MovingSphere& face = face_spheres_.get(c.face, x, dx, {f0, f1, f2});
    if (path_farther_than(point, face, filter_gap) ||
        centre_axis_path_separation<1, 3>(x, dx, {v}, {f0, f1, f2}, point.center, face.center) >
            filter_gap) {
      continue;
    }
    double toi = point_triangle_ccd(p(v), p(f0), p(f1), p(f2), d(v), d(f0), d(f1), d(f2), xi, t);
    if (toi == 0.0 && xi > 0.0) {
      toi = point_triangle_ccd(p(v), p(f0), p(f1), p(f2), d(v), d(f0), d(f1), d(f2), 0.0, t);
    }
    t = std::min(t, toi);
  }
  for (const auto& c : candidates.edge_edge) {
    const auto& a = mesh.edges[c.edge0];
    const auto& b = mesh.edges[c.edge1];
    const MovingSphere& sphere_a = edge_spheres_.get(c.edge0, x, dx, a);
    const MovingSphere& sphere_b = edge_spheres_.get(c.edge1, x, dx, b);
    if (path_farther_than(sphere_a, sphere_b, filter_gap) ||
        centre_axis_path_separation<2, 2>(x, dx, a, b, sphere_a.center, sphere_b.center) >
            filter_gap) {
      continue;
    }
    double toi = edge_edge_ccd(p(a[0]), p(a[1]), p(b[0]), p(b[1]), d(a[0]), d(a[1]), d(b[0]),
                               d(b[1]), xi, t);
    if (toi == 0.0 && xi > 0.0) {
      toi = edge_edge_ccd(p(a[0]), p(a[1]), p(b[0]), p(b[1]), d(a[0]), d(a[1]), d(b[0]), d(b[1]),
                          0.0, t);
    }
    t = std::min(t, toi);
  }
  return t < 1.0 ? kStepSafety * t : 1.0;
}

}  // namespace modalfold
