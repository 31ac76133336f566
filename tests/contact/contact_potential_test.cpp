#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <Eigen/SparseCore>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>

#include "contact_test_util.h"
#include "core/contact/distance/edge_edge_mollifier.h"
#include "core/contact/distance/triangle_intersection.h"
#include "core/contact/potentials/barrier.h"
#include "core/contact/potentials/self_contact_potential.h"
#include "core/mesh/mesh_generators.h"
#include "core/mesh/mesh_validation.h"
#include "core/model/sheet.h"
#include "core/solve/upper_hessian_entries.h"
#include "support/sheets.h"

namespace modalfold {
namespace {

std::mt19937& potential_rng() {
  static std::mt19937 generator(31337u);
  return generator;
}

/// A sheet of several components (paper material; the tests below use only its mesh, rest
/// state and characteristic force through the contact potential).
Sheet sheet_of(TriangleMesh mesh) {
  auto report = validate_mesh(mesh);
  EXPECT_TRUE(report.ok()) << report.status().to_string();
  return testing::make_sheet(std::move(mesh));
}

TriangleMesh merge(const TriangleMesh& a, const TriangleMesh& b) {
  TriangleMesh m;
  m.vertices.resize(a.vertex_count() + b.vertex_count(), 3);
  m.vertices << a.vertices, b.vertices;
  m.faces.resize(a.face_count() + b.face_count(), 3);
  m.faces << a.faces, (b.faces.array() + a.vertex_count()).matrix();
  return m;
}

/// `top` turned by `rotation_deg` about z, then moved by `offset`: a small sheet placed over a
/// plane, at any angle to its grid.
void place_over(TriangleMesh& top, double rotation_deg, const Eigen::RowVector3d& offset) {
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(rotation_deg * std::acos(-1.0) / 180.0, Eigen::Vector3d::UnitZ())
          .toRotationMatrix();
  for (int v = 0; v < top.vertex_count(); ++v) {
    top.vertices.row(v) = (R * top.vertices.row(v).transpose()).transpose() + offset;
  }
}

/// The potential emits the upper triangle (extra_potential.h): every entry has row <= col,
/// and the Hessian is the symmetric matrix they stand for.
Eigen::MatrixXd dense_hessian(const std::vector<Eigen::Triplet<double>>& entries, int n) {
  for (const auto& t : entries) EXPECT_LE(t.row(), t.col());
  return Eigen::MatrixXd(symmetric_from_upper(entries, n));
}

/// Minimises −fᵀx + ½ k Σ (lateral free DOFs − start)² + contact(x) over the free DOFs by
/// damped Newton with the potential's max_step and Armijo backtracking, as the static solver
/// does (k anchors sheets that have no elasticity here against sliding). Returns the final x.
struct TinySolve {
  Eigen::VectorXd x;
  int iterations = 0;
  bool converged = false;
  bool ever_intersected = false;
};
TinySolve tiny_newton(ExtraPotential& contact, const TriangleMesh& mesh, Eigen::VectorXd x,
                      const Eigen::VectorXd& force, const std::vector<bool>& free, double tolerance,
                      double lateral_stiffness = 0.0) {
  const int n = static_cast<int>(x.size());
  const Eigen::VectorXd x0 = x;
  Eigen::VectorXd spring = Eigen::VectorXd::Zero(n);
  for (int i = 0; i < n; ++i) spring[i] = free[i] && i % 3 != 2 ? lateral_stiffness : 0.0;
  TinySolve out;
  auto total = [&](const Eigen::VectorXd& y) {
    return -force.dot(y) + 0.5 * (y - x0).cwiseAbs2().dot(spring) + contact.energy(y);
  };
  for (int it = 0; it < 200; ++it) {
    contact.update(x);
    Eigen::VectorXd g = -force + spring.cwiseProduct(x - x0);
    std::vector<Eigen::Triplet<double>> entries;
    contact.add_derivatives(x, g, entries);
    Eigen::MatrixXd H = dense_hessian(entries, n);
    H.diagonal() += spring;
    for (int i = 0; i < n; ++i) {
      if (!free[i]) {
        g[i] = 0.0;
        H.row(i).setZero();
        H.col(i).setZero();
        H(i, i) = 1.0;
      }
    }
    out.iterations = it;
    if (g.cwiseAbs().maxCoeff() <= tolerance) {
      out.converged = true;
      break;
    }
    const double damping = 1e-9 * H.diagonal().cwiseAbs().maxCoeff() + 1e-300;
    H.diagonal().array() += damping;
    const Eigen::VectorXd step = -H.ldlt().solve(g);
    double alpha = contact.max_step(x, step);
    const double e0 = total(x), slope = g.dot(step);
    bool accepted = false;
    for (int k = 0; k < 60; ++k, alpha *= 0.5) {
      const Eigen::VectorXd trial = x + alpha * step;
      const double e = total(trial);
      if (std::isfinite(e) && e <= e0 + 1e-4 * alpha * slope) {
        x = trial;
        accepted = true;
        break;
      }
    }
    out.ever_intersected = out.ever_intersected || mesh_self_intersects(mesh, x);
    if (std::getenv("TINY_VERBOSE")) {
      std::printf("it %d |g| %.3e alpha %.3e x9 %.9f x11 %.9e\n", it, g.cwiseAbs().maxCoeff(),
                  alpha, x[9], x[11]);
    }
    if (!accepted) break;
  }
  out.x = x;
  return out;
}

/// d* in (0, d̂) with κ · 2d · (−b′(d²)) = f (bisection: the barrier force decreases in d).
double balance_distance(double kappa, double dhat, double f) {
  double lo = 1e-12 * dhat, hi = dhat;
  for (int k = 0; k < 200; ++k) {
    const double mid = 0.5 * (lo + hi);
    const double push = -kappa * 2.0 * mid * barrier_first_derivative(mid * mid, dhat * dhat);
    (push > f ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

TriangleMesh two_triangles(const Eigen::Matrix3d& lower, const Eigen::Matrix3d& upper) {
  TriangleMesh m;
  m.vertices.resize(6, 3);
  m.vertices << lower, upper;
  m.faces.resize(2, 3);
  m.faces << 0, 1, 2, 3, 4, 5;
  return m;
}

Eigen::Matrix3d rows(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  Eigen::Matrix3d m;
  m.row(0) = a.transpose(), m.row(1) = b.transpose(), m.row(2) = c.transpose();
  return m;
}

const Eigen::Matrix3d kGround = rows({0, 0, 0}, {0.2, 0, 0}, {0, 0.2, 0});

TEST(ContactPotential, PointPushedOntoATriangleStopsWhereTheBarrierBalancesTheForce) {
  const Sheet sheet = sheet_of(
      two_triangles(kGround, rows({0.05, 0.05, 0.02}, {0.05, 0.15, 0.1}, {0.15, 0.05, 0.1})));
  ContactOptions options{ContactMode::kOn, 0.005};
  SelfContactPotential contact(sheet, options);
  const double f = 20.0 * sheet.force_scale();
  Eigen::VectorXd force = Eigen::VectorXd::Zero(18);
  force[3 * 3 + 2] = -f;
  std::vector<bool> free(18, false);
  for (int a = 0; a < 3; ++a) free[9 + a] = true;
  const TinySolve solved =
      tiny_newton(contact, sheet.mesh(), sheet.reference_positions(), force, free, 1e-10 * f);
  ASSERT_TRUE(solved.converged);
  EXPECT_FALSE(solved.ever_intersected);
  const double expected = balance_distance(contact.stiffness(), 0.005, f);
  ASSERT_GT(expected, 0.0);
  ASSERT_LT(expected, 0.005);
  EXPECT_NEAR(solved.x[11], expected, 1e-9 * expected);
  // No lateral force over the face region: the point may drift (a neutral direction of the
  // projected Newton steps) but stays over the face.
  EXPECT_NEAR(solved.x[9], 0.05, 0.005);
  EXPECT_NEAR(solved.x[10], 0.05, 0.005);
  EXPECT_EQ(contact.constraints().size(), 1u);
  EXPECT_EQ(contact.constraints()[0].kind, ContactKind::kFaceVertex);
  EXPECT_NEAR(contact.min_distance(), expected, 1e-9 * expected);
}

TEST(ContactPotential, RestoringAnAdaptationUndoesTheStiffnessRaisedSince) {
  // A point closing on a triangle within kStiffnessGrowthGap d̂: each closer update doubles κ.
  const double dhat = 0.005;
  const Sheet sheet = sheet_of(
      two_triangles(kGround, rows({0.05, 0.05, 0.02}, {0.05, 0.15, 0.1}, {0.15, 0.05, 0.1})));
  SelfContactPotential contact(sheet, ContactOptions{ContactMode::kOn, dhat});
  const auto at_height = [&](double fraction_of_gap) {
    Eigen::VectorXd x = sheet.reference_positions();
    x[3 * 3 + 2] = fraction_of_gap * kStiffnessGrowthGap * dhat;
    return x;
  };
  const Eigen::VectorXd accepted_state = at_height(0.8);
  contact.update(accepted_state);
  const PotentialAdaptation accepted = contact.adaptation();
  const double energy = contact.energy(accepted_state);
  contact.update(at_height(0.6));
  contact.update(at_height(0.4));
  ASSERT_EQ(contact.stiffness(), 4.0 * accepted.stiffness);

  contact.restore(accepted);
  EXPECT_EQ(contact.stiffness(), accepted.stiffness);
  // Back at the accepted state, the update raises nothing: the problem is the one it was.
  contact.update(accepted_state);
  EXPECT_EQ(contact.stiffness(), accepted.stiffness);
  EXPECT_EQ(contact.energy(accepted_state), energy);
}

TEST(ContactPotential, TrianglePushedFlatOntoAnotherRestsAtTheBalanceDistanceEverywhere) {
  const double h0 = 0.02;
  const Sheet sheet =
      sheet_of(two_triangles(kGround, rows({0.05, 0.05, h0}, {0.1, 0.05, h0}, {0.05, 0.1, h0})));
  SelfContactPotential contact(sheet, ContactOptions{ContactMode::kOn, 0.005});
  const double f = 5.0 * sheet.force_scale();
  Eigen::VectorXd force = Eigen::VectorXd::Zero(18);
  std::vector<bool> free(18, false);
  for (int v = 3; v < 6; ++v) {
    force[3 * v + 2] = -f;
    for (int a = 0; a < 3; ++a) free[3 * v + a] = true;
  }
  const TinySolve solved =
      tiny_newton(contact, sheet.mesh(), sheet.reference_positions(), force, free, 1e-10 * f);
  ASSERT_TRUE(solved.converged);
  EXPECT_FALSE(solved.ever_intersected);
  const double expected = balance_distance(contact.stiffness(), 0.005, f);
  for (int v = 3; v < 6; ++v) EXPECT_NEAR(solved.x[3 * v + 2], expected, 1e-9 * expected) << v;
}

/// A small sheet over a larger plane (two components of one mesh), each free vertex pushed
/// down: it settles inside (0, d̂) without intersecting, and the contact forces are internal
/// (they sum to zero), so the fixed plane carries exactly the applied load.
void sheet_on_plane(double rotation_deg) {
  TriangleMesh plane = testing::square_mesh(6, TriangulationPattern::kUniform, 0.2);
  TriangleMesh top = testing::square_mesh(3, TriangulationPattern::kUniform, 0.08);
  const double dhat = 0.004;
  place_over(top, rotation_deg, Eigen::RowVector3d(0.003, 0.002, 3.0 * dhat));
  const Sheet sheet = sheet_of(merge(plane, top));
  SelfContactPotential contact(sheet, ContactOptions{ContactMode::kOn, dhat});
  const int n = sheet.dof_count(), first = 3 * plane.vertex_count();
  const double f = 2.0 * sheet.force_scale();
  Eigen::VectorXd force = Eigen::VectorXd::Zero(n);
  std::vector<bool> free(n, false);
  for (int i = first; i < n; ++i) {
    free[i] = true;
    if (i % 3 == 2) force[i] = -f;
  }
  const TinySolve solved = tiny_newton(contact, sheet.mesh(), sheet.reference_positions(), force,
                                       free, 1e-8 * f, f / dhat);
  ASSERT_TRUE(solved.converged) << rotation_deg;
  EXPECT_FALSE(solved.ever_intersected);
  for (int i = first + 2; i < n; i += 3) {
    EXPECT_GT(solved.x[i], 0.0);
    EXPECT_LT(solved.x[i], dhat);
  }
  contact.update(solved.x);
  Eigen::VectorXd g = Eigen::VectorXd::Zero(n);
  std::vector<Eigen::Triplet<double>> unused;
  contact.add_derivatives(solved.x, g, unused);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero(), plane_sum = Eigen::Vector3d::Zero();
  for (int v = 0; v < n / 3; ++v) {
    sum += g.segment<3>(3 * v);
    if (3 * v < first) plane_sum += g.segment<3>(3 * v);
  }
  const double load = f * top.vertex_count();
  EXPECT_LT(sum.norm(), 1e-9 * load);
  // The plane is pushed down by the load: force −∇E = (0, 0, −load) on it.
  EXPECT_NEAR(plane_sum.z(), load, 1e-7 * load);
}

TEST(ContactPotential, SheetOnPlaneAligned) { sheet_on_plane(0.0); }
TEST(ContactPotential, SheetOnPlaneRotated) { sheet_on_plane(17.0); }

/// A crowded two-component scene: a sheet hovering over a plane within d̂ with random noise, so
/// that point–face, point–edge, point–point, edge–edge and mollified edge–edge terms occur.
struct Crowded {
  Sheet sheet;
  Eigen::VectorXd x;
  double dhat;
};
Crowded crowded_scene(double rotation_deg) {
  TriangleMesh plane = testing::square_mesh(4, TriangulationPattern::kUniform, 0.1);
  TriangleMesh top = testing::square_mesh(3, TriangulationPattern::kUniform, 0.06);
  const double dhat = 0.01;
  place_over(top, rotation_deg, Eigen::RowVector3d(0.004, 0.0, 0.5 * dhat));
  Sheet sheet = sheet_of(merge(plane, top));
  Eigen::VectorXd x = sheet.reference_positions();
  for (int v = plane.vertex_count(); v < sheet.vertex_count(); ++v) {
    x.segment<3>(3 * v) += testing::random_vector(3, 0.2 * dhat, potential_rng());
  }
  return {std::move(sheet), x, dhat};
}

TEST(ContactPotential, GradientMatchesFiniteDifferencesOfTheEnergyAcrossConstraintKinds) {
  for (double rotation : {0.0, 0.5, 23.0}) {
    const Crowded scene = crowded_scene(rotation);
    SelfContactPotential contact(scene.sheet, ContactOptions{ContactMode::kOn, scene.dhat},
                                 ContactHessian::kExact);
    ASSERT_TRUE(contact.update(scene.x));
    bool kinds[4] = {false, false, false, false};
    for (const auto& c : contact.constraints()) kinds[static_cast<int>(c.kind)] = true;
    EXPECT_TRUE(kinds[0] || kinds[1]);
    EXPECT_TRUE(kinds[2] && kinds[3]) << rotation;
    const int n = static_cast<int>(scene.x.size());
    Eigen::VectorXd g = Eigen::VectorXd::Zero(n);
    std::vector<Eigen::Triplet<double>> entries;
    contact.add_derivatives(scene.x, g, entries);
    // What the solver holds against its memory limit before the entries exist.
    EXPECT_EQ(contact.hessian_entry_count(scene.x), entries.size()) << rotation;
    // The line search's gradient alone is the same, bit for bit.
    Eigen::VectorXd g_alone = Eigen::VectorXd::Zero(n);
    contact.add_gradient(scene.x, g_alone);
    EXPECT_EQ(g_alone, g) << rotation;
    auto energy = [&](const Eigen::VectorXd& y) { return contact.energy(y); };
    EXPECT_LE(testing::gradient_error(energy, scene.x, g, 1e-9), 1e-6) << rotation;
    // The exact Hessian (upper triangle, symmetric pairs once) against differences of the
    // gradient; constraint cases do not change within the step here.
    auto gradient = [&](const Eigen::VectorXd& y) -> Eigen::VectorXd {
      Eigen::VectorXd gy = Eigen::VectorXd::Zero(n);
      std::vector<Eigen::Triplet<double>> unused;
      contact.add_derivatives(y, gy, unused);
      return gy;
    };
    EXPECT_LE(testing::hessian_error(gradient, scene.x, dense_hessian(entries, n), 1e-9), 1e-6)
        << rotation;
    // The projected Hessian is PSD and has the same gradient.
    SelfContactPotential projected(scene.sheet, ContactOptions{ContactMode::kOn, scene.dhat},
                                   ContactHessian::kProjected);
    projected.update(scene.x);
    Eigen::VectorXd gp = Eigen::VectorXd::Zero(n);
    std::vector<Eigen::Triplet<double>> entries_p;
    projected.add_derivatives(scene.x, gp, entries_p);
    EXPECT_EQ(gp, g);
    const Eigen::MatrixXd Hp = dense_hessian(entries_p, n);
    EXPECT_GE(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(Hp).eigenvalues().minCoeff(),
              -1e-9 * Hp.norm());
    // Adaptive: projected after a move, exact once the state stops moving.
    SelfContactPotential adaptive(scene.sheet, ContactOptions{ContactMode::kOn, scene.dhat});
    auto hessian_of = [&](const Eigen::VectorXd& y) {
      adaptive.update(y);
      Eigen::VectorXd unused = Eigen::VectorXd::Zero(n);
      std::vector<Eigen::Triplet<double>> e;
      adaptive.add_derivatives(y, unused, e);
      return dense_hessian(e, n);
    };
    // A rigid shift of every vertex by more than kExactHessianMotion d̂.
    hessian_of(scene.x + Eigen::VectorXd::Constant(n, 2.0 * kExactHessianMotion * scene.dhat));
    const Eigen::MatrixXd moved = hessian_of(scene.x);
    const Eigen::MatrixXd settled = hessian_of(scene.x);
    EXPECT_LT((moved - Hp).norm(), 1e-12 * Hp.norm());
    EXPECT_LT((settled - dense_hessian(entries, n)).norm(), 1e-12 * Hp.norm());
    EXPECT_GT((settled - moved).norm(),
              1e-6 * Hp.norm());  // the scene really has indefinite blocks
  }
}

TEST(ContactPotential, UpdateAtALineSearchTrialTakesOverTheTrialsConstraints) {
  const Crowded scene = crowded_scene(23.0);
  const Eigen::VectorXd trial = scene.x + testing::random_vector(static_cast<int>(scene.x.size()),
                                                                 0.1 * scene.dhat, potential_rng());
  // The line search's way: the energy at the trial builds its constraints, the update there
  // takes them over; against an update at the trial that builds its own.
  SelfContactPotential searched(scene.sheet, ContactOptions{ContactMode::kOn, scene.dhat});
  SelfContactPotential fresh(scene.sheet, ContactOptions{ContactMode::kOn, scene.dhat});
  ASSERT_TRUE(searched.update(scene.x));
  ASSERT_TRUE(fresh.update(scene.x));
  const double trial_energy = searched.energy(trial);
  ASSERT_TRUE(searched.update(trial));
  ASSERT_TRUE(fresh.update(trial));
  ASSERT_LT(fresh.min_distance(), scene.dhat);
  EXPECT_EQ(searched.min_distance(), fresh.min_distance());
  ASSERT_EQ(searched.constraints().size(), fresh.constraints().size());
  for (size_t k = 0; k < fresh.constraints().size(); ++k) {
    EXPECT_EQ(searched.constraints()[k].kind, fresh.constraints()[k].kind);
    EXPECT_EQ(searched.constraints()[k].vertices, fresh.constraints()[k].vertices);
    EXPECT_EQ(searched.constraints()[k].multiplicity, fresh.constraints()[k].multiplicity);
  }
  EXPECT_EQ(searched.energy(trial), fresh.energy(trial));
  EXPECT_EQ(trial_energy, fresh.energy(trial));
}

/// Bounds `trial` from x after the step `dx` was bounded (as the line search along a curve
/// does), and checks the bound keeps every pair of the sheet apart, as a fresh search's does:
/// at the CCD's safety fraction of a time of impact a tenth of the starting gap remains.
void expect_safe_trial_bound(const Sheet& sheet, double dhat, const Eigen::VectorXd& x,
                             const Eigen::VectorXd& dx, const Eigen::VectorXd& trial) {
  SelfContactPotential searched(sheet, ContactOptions{ContactMode::kOn, dhat});
  SelfContactPotential fresh(sheet, ContactOptions{ContactMode::kOn, dhat});
  searched.update(x);
  fresh.update(x);
  searched.max_step(x, dx);
  const double fresh_bound = fresh.max_step(x, trial);
  const double bound = searched.max_step(x, trial);
  ASSERT_LT(fresh_bound, 1.0);  // the trial runs into the other sheet or the plane
  // CCD's conservative stop depends on the order it meets the pairs in: not bit for bit.
  EXPECT_GT(bound, 0.5 * fresh_bound);
  EXPECT_LT(bound, 2.0 * fresh_bound);
  const ContactMesh mesh = sheet_contact_body(sheet).mesh;
  const ContactCandidates all_pairs = box_candidates(mesh, x, 1.0);  // the sheets are smaller
  auto closest_on_trial = [&](double t_end) {
    constexpr int kSamples = 100;
    double closest2 = std::numeric_limits<double>::infinity();
    for (int k = 0; k <= kSamples; ++k) {
      closest2 = std::min(
          closest2, smallest_squared_distance(mesh, x + (t_end * k / kSamples) * trial, all_pairs));
    }
    return std::sqrt(closest2);
  };
  const double start_gap = std::sqrt(smallest_squared_distance(mesh, x, all_pairs));
  EXPECT_GT(closest_on_trial(bound), 0.1 * start_gap);
  EXPECT_GT(closest_on_trial(fresh_bound), 0.1 * start_gap);
}

TEST(ContactPotential, ATrialNearTheBoundedStepIsBoundedSafelyByThatStepsCandidates) {
  // The line search along a curve bounds each trial's straight segment; a trial near the
  // first one's path takes that path's candidates (ContactStepMemory::segment_coverage)
  // instead of searching again. Trials off the half step by random offsets of up to 0.1,
  // 0.5 and 2 d̂ (the last one searched afresh).
  const Crowded scene = crowded_scene(23.0);
  const int n = static_cast<int>(scene.x.size());
  const int first_top = testing::square_mesh(4, TriangulationPattern::kUniform, 0.1).vertex_count();
  Eigen::VectorXd dx = Eigen::VectorXd::Zero(n);
  for (int v = first_top; v < n / 3; ++v) dx[3 * v + 2] = -8.0 * scene.dhat;  // through the plane
  for (const double offset : {0.1, 0.5, 2.0}) {
    SCOPED_TRACE(offset);
    const Eigen::VectorXd trial =
        0.5 * dx + testing::random_vector(n, offset * scene.dhat, potential_rng());
    expect_safe_trial_bound(scene.sheet, scene.dhat, scene.x, dx, trial);
  }
  // Far off the path: of two sheets side by side, 14 d̂ apart, one rises by 8 d̂ on the path
  // and slides into the other on the trial, whose pairs the path's candidates do not hold.
  TriangleMesh left = testing::square_mesh(3, TriangulationPattern::kUniform, 0.06);
  TriangleMesh right = left;
  const double dhat = 0.01;
  place_over(right, 0.0, Eigen::RowVector3d(0.2, 0.0, 0.0));
  const Sheet sheet = sheet_of(merge(left, right));
  const Eigen::VectorXd x = sheet.reference_positions();
  Eigen::VectorXd rise = Eigen::VectorXd::Zero(x.size()), slide = rise;
  for (int v = 0; v < left.vertex_count(); ++v) {
    rise[3 * v + 2] = 8.0 * dhat;
    slide[3 * v] = 0.2;
  }
  expect_safe_trial_bound(sheet, dhat, x, rise, slide);
}

TEST(ContactPotential, EnergyIsC1WhileEdgesTurnThroughParallel) {
  // Two edges crossing at a fixed gap, the upper one turned through parallel: the edge–edge
  // term is mollified within ~1.8° of parallel (its distance switches cases at parallel), and
  // the total energy, with the endpoint terms of the other pairs, has a continuous derivative
  // in the angle across both the mollifier threshold and parallel.
  const double gap = 0.002, dhat = 0.005, step = 1e-3;
  std::vector<double> energies, slopes;
  for (int k = -60; k <= 60; ++k) {
    const double angle = step * k;
    const Eigen::Vector3d dir(std::cos(angle), std::sin(angle), 0.0),
        turn(-std::sin(angle), std::cos(angle), 0.0);
    const Eigen::Matrix3d lower = rows({-0.05, 0, 0}, {0.05, 0, 0}, {0, -0.05, -0.1});
    const Eigen::Matrix3d upper =
        rows(Eigen::Vector3d(0, 0, gap) - 0.04 * dir, Eigen::Vector3d(0, 0, gap) + 0.04 * dir,
             Eigen::Vector3d(0, 0.05, 0.1));
    const Sheet sheet = sheet_of(two_triangles(lower, upper));
    SelfContactPotential contact(sheet, ContactOptions{ContactMode::kOn, dhat});
    const Eigen::VectorXd x = sheet.reference_positions();
    contact.update(x);
    bool mollified = false;
    for (const auto& c : contact.constraints())
      mollified = mollified || c.mollifier_threshold > 0.0;
    EXPECT_EQ(mollified, std::abs(std::sin(angle)) < std::sqrt(kMollifierFraction)) << k;
    energies.push_back(contact.energy(x));
    Eigen::VectorXd g = Eigen::VectorXd::Zero(x.size());
    std::vector<Eigen::Triplet<double>> unused;
    contact.add_derivatives(x, g, unused);
    slopes.push_back(g.segment<3>(9).dot(-0.04 * turn) +
                     g.segment<3>(12).dot(0.04 * turn));  // dE/dangle
  }
  const double scale =
      Eigen::Map<Eigen::VectorXd>(slopes.data(), slopes.size()).cwiseAbs().maxCoeff();
  ASSERT_GT(scale, 0.0);
  for (size_t k = 1; k + 1 < energies.size(); ++k) {
    EXPECT_GT(energies[k], 0.0);
    EXPECT_NEAR((energies[k + 1] - energies[k - 1]) / (2 * step), slopes[k], 0.02 * scale) << k;
    // No jump in the slope (a kink would also fail the difference check above by half its size).
    EXPECT_LT(std::abs(slopes[k + 1] - slopes[k]), 0.3 * scale) << k;
  }
  EXPECT_NEAR(slopes[60], 0.0, 1e-9 * scale);  // symmetric about parallel
}

TEST(ContactPotential, AutoModeStaysOffAndCheapFarAwayButStillGuardsTunnelling) {
  const double dhat = 0.005;
  const Sheet sheet =
      sheet_of(two_triangles(kGround, rows({0.05, 0.05, 0.1}, {0.1, 0.05, 0.1}, {0.05, 0.1, 0.1})));
  SelfContactPotential contact(sheet, ContactOptions{ContactMode::kAuto, dhat});
  const Eigen::VectorXd x = sheet.reference_positions();
  EXPECT_FALSE(contact.update(x));
  EXPECT_FALSE(contact.active());
  EXPECT_EQ(contact.energy(x), 0.0);
  EXPECT_EQ(contact.min_distance(), std::numeric_limits<double>::infinity());
  Eigen::VectorXd dx = Eigen::VectorXd::Zero(18);
  for (int v = 3; v < 6; ++v) dx[3 * v + 2] = -0.01;  // small step down: far from anything
  EXPECT_EQ(contact.max_step(x, dx), 1.0);
  // A step that carries the triangle through the ground (crossing at t = 0.5): stopped
  // before it reaches d̂ (inactive: the barrier must see the pair arrive).
  for (int v = 3; v < 6; ++v) dx[3 * v + 2] = -0.2;
  const double t = contact.max_step(x, dx);
  EXPECT_LT(t, (0.1 - dhat) / 0.2);
  EXPECT_GT(t, 0.0);
  const Eigen::VectorXd y = x + t * dx;
  EXPECT_FALSE(mesh_self_intersects(sheet.mesh(), y));
  EXPECT_TRUE(contact.update(y) || y[11] >= kActivationBand * dhat);
  // kOn: the same step is stopped before contact, not before d̂.
  SelfContactPotential on(sheet, ContactOptions{ContactMode::kOn, dhat});
  on.update(x);
  const double t_on = on.max_step(x, dx);
  EXPECT_GT(t_on, t);
  EXPECT_LT(t_on, 0.5);
}

TEST(ContactPotential, VertexNoFaceUsesIsNoObstacle) {
  // A stray vertex (no face uses it) just above a triangle: the sheet holds it in place and
  // contact leaves it out, so nothing is near and a step through it is not stopped.
  TriangleMesh mesh =
      two_triangles(kGround, rows({0.05, 0.05, 0.5}, {0.1, 0.05, 0.5}, {0.05, 0.1, 0.5}));
  const int stray = mesh.vertex_count();
  mesh.vertices.conservativeResize(stray + 1, 3);
  mesh.vertices.row(stray) << 0.05, 0.05, 1e-4;
  const Sheet sheet = sheet_of(mesh);
  for (const ContactMode mode : {ContactMode::kAuto, ContactMode::kOn}) {
    SelfContactPotential contact(sheet, ContactOptions{mode, 0.005});
    const Eigen::VectorXd x = sheet.reference_positions();
    contact.update(x);
    EXPECT_GT(contact.min_distance(), 0.1);
    Eigen::VectorXd dx = Eigen::VectorXd::Zero(x.size());
    dx[3 * stray + 2] = -0.01;  // through the ground triangle
    EXPECT_EQ(contact.max_step(x, dx), 1.0);
  }
}

TEST(ContactPotential, OffModeMakesNoPotentialAndDefaultDistanceIsAFractionOfTheEdge) {
  const Sheet sheet = testing::make_sheet(testing::square_mesh(8));
  EXPECT_EQ(make_contact_potential(sheet, ContactOptions{ContactMode::kOff, 0.0}), nullptr);
  auto potential = make_contact_potential(sheet, ContactOptions{ContactMode::kAuto, 0.0});
  ASSERT_NE(potential, nullptr);
  const auto* contact = dynamic_cast<const SelfContactPotential*>(potential.get());
  ASSERT_NE(contact, nullptr);
  EXPECT_DOUBLE_EQ(contact->activation_distance(), kActivationFraction * sheet.mean_edge_length());
  // A flat sheet is far from itself.
  EXPECT_FALSE(potential->update(sheet.reference_positions()));
}

}  // namespace
}  // namespace modalfold
