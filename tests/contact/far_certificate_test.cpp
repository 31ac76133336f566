#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <vector>

#include "contact_test_util.h"
#include "core/contact/distance/triangle_intersection.h"
#include "core/contact/potentials/self_contact_potential.h"
#include "core/mesh/mesh_validation.h"
#include "core/model/sheet.h"
#include "support/sheets.h"

namespace modalfold {
namespace {

constexpr int kCells = 6;
constexpr double kSize = 0.2;
constexpr double kLayerGap = 0.1;  ///< initial height of the upper sheet [m]
/// Steps of the drive: contact comes on at about step 31 and the steps shrink to nothing by
/// about step 60; the rest repeat the stalled step from one state (what the pair-search
/// counts below check is spared). 400 steps gave the same searches in 8x the time.
constexpr int kDriveSteps = 100;

/// Two parallel square sheets, the upper one kLayerGap above the lower.
Sheet two_layers() {
  const TriangleMesh lower = testing::square_mesh(kCells, TriangulationPattern::kUniform, kSize);
  TriangleMesh both;
  both.vertices.resize(2 * lower.vertex_count(), 3);
  TriangleMesh upper = lower;
  upper.vertices.col(2).array() += kLayerGap;
  both.vertices << lower.vertices, upper.vertices;
  both.faces.resize(2 * lower.face_count(), 3);
  both.faces << lower.faces, (lower.faces.array() + lower.vertex_count()).matrix();
  EXPECT_TRUE(validate_mesh(both).ok());
  return testing::make_sheet(std::move(both));
}

struct Drive {
  std::vector<Eigen::VectorXd> states;
  std::vector<double> steps;
  int first_active = -1;
  bool ever_intersected = false;
  int certified = 0;  ///< steps the far certificate covered (reference: could have covered)
  int searches = 0;   ///< the broad phase's pair searches
  int searches_before_active = 0;  ///< those until contact came on
};

/// The upper sheet driven down toward the lower one, tilting and drifting sideways, in
/// steps each bounded by max_step (as the solver's line search is), with an update after
/// every step (as the next Newton iteration does).
Drive drive_down(const Sheet& sheet, bool certificate) {
  SelfContactPotential contact(sheet, ContactOptions{ContactMode::kAuto, 0.0});
  contact.set_far_certificate(certificate);
  const int n = sheet.vertex_count();
  Eigen::VectorXd x = sheet.reference_positions();
  Eigen::VectorXd dx = Eigen::VectorXd::Zero(x.size());
  const double dhat = contact.activation_distance();
  for (int v = n / 2; v < n; ++v) {
    dx[3 * v + 0] = 0.5 * dhat;                                    // drift
    dx[3 * v + 2] = -0.7 * dhat * (1.0 + 0.5 * x[3 * v] / kSize);  // descent with a tilt
  }
  Drive out;
  contact.update(x);
  for (int k = 0; k < kDriveSteps; ++k) {
    if (2.0 * contact.broad_phase().path_motion_since_build(x, dx) <
        contact.broad_phase().clearance() - dhat) {
      ++out.certified;
    }
    const double t = contact.max_step(x, dx);
    out.steps.push_back(t);
    x += t * dx;
    out.states.push_back(x);
    out.ever_intersected = out.ever_intersected || mesh_self_intersects(sheet.mesh(), x);
    if (contact.update(x) && out.first_active < 0) {
      out.first_active = k;
      out.searches_before_active = contact.broad_phase().searches();
    }
  }
  out.searches = contact.broad_phase().searches();
  return out;
}

TEST(FarCertificate, NeverMissesAnApproachAndChangesNothingAgainstAlwaysSweeping) {
  const Sheet sheet = two_layers();
  const Drive certified = drive_down(sheet, true);
  const Drive reference = drive_down(sheet, false);
  // The drive carries the upper sheet well past the lower one's plane if nothing stops it.
  ASSERT_GE(certified.first_active, 0);
  // and leaves the drive as many steps again with contact on.
  EXPECT_LT(certified.first_active, kDriveSteps / 2);
  EXPECT_EQ(certified.first_active, reference.first_active);
  EXPECT_FALSE(certified.ever_intersected);
  EXPECT_FALSE(reference.ever_intersected);
  testing::expect_same_path(certified, reference);
  // The certificates did cover the far part of the approach: the clearance skip was
  // exercised, and with the relative-motion tree keeping the lists (the upper sheet moves
  // rigidly) most pair searches of the reference were spared, before contact came on and
  // after. Once contact is on, steps shrink (the barrier's CCD holds the layers apart) and
  // then stop: the drive repeats its step from one state, which both runs bound from the
  // first one's candidates (ContactStepMemory::segment_coverage), searching no more.
  EXPECT_GT(certified.certified, 0);
  EXPECT_LT(certified.searches_before_active, reference.searches_before_active);
  EXPECT_LT(4 * certified.searches, reference.searches);
  EXPECT_LT(certified.steps.back(), 1.0);
}

}  // namespace
}  // namespace modalfold
