#include "scene/solver_settings.h"

#include <gtest/gtest.h>

#include <string>

#include "core/mesh/mesh_generators.h"
#include "core/model/sheet.h"

namespace modalfold::scene {
namespace {

struct PresetRow {
  v1::Quality quality;
  double newton_tolerance;
  int newton_max_iterations;
  double armijo;
  double backtrack;
  int line_search_steps;
  double eigen_tolerance;
  int krylov_size;
  int steps;
  double min_step_fraction;
  double contact_activation_fraction;
};

// The table of solver_settings.h, row by row (unspecified = the default, balanced).
const PresetRow kPresetRows[] = {
    {v1::QUALITY_DRAFT, 1e-5, 50, 1e-4, 0.5, 20, 1e-6, 0, 6, 1.0 / 64, 0.1},
    {v1::QUALITY_BALANCED, 1e-8, 100, 1e-4, 0.5, 40, 1e-10, 0, 20, 1.0 / 1024, 0.1},
    {v1::QUALITY_UNSPECIFIED, 1e-8, 100, 1e-4, 0.5, 40, 1e-10, 0, 20, 1.0 / 1024, 0.1},
    {v1::QUALITY_PRECISE, 1e-10, 200, 1e-4, 0.5, 60, 1e-12, 0, 40, 1.0 / 4096, 0.05},
};

QualitySettings resolved(v1::Quality quality) {
  v1::SolverSettings settings;
  settings.set_quality(quality);
  return resolve_quality(settings);
}

void expect_newton_row(const NewtonOptions& newton, const PresetRow& row) {
  const std::string name = v1::Quality_Name(row.quality);
  EXPECT_EQ(newton.tolerance, row.newton_tolerance) << name;
  EXPECT_EQ(newton.max_iterations, row.newton_max_iterations) << name;
  EXPECT_EQ(newton.armijo, row.armijo) << name;
  EXPECT_EQ(newton.backtrack, row.backtrack) << name;
  EXPECT_EQ(newton.max_line_search_steps, row.line_search_steps) << name;
}

TEST(SolverSettings, PresetTable) {
  for (const auto& row : kPresetRows) {
    const QualitySettings q = resolved(row.quality);
    const std::string name = v1::Quality_Name(row.quality);
    expect_newton_row(q.newton, row);
    EXPECT_EQ(q.modes.tolerance, row.eigen_tolerance) << name;
    EXPECT_EQ(q.modes.krylov_size, row.krylov_size) << name;
    EXPECT_EQ(q.extrapolation_steps, row.steps) << name;
    EXPECT_EQ(q.min_step_fraction, row.min_step_fraction) << name;
    EXPECT_EQ(q.contact_activation_fraction, row.contact_activation_fraction) << name;
    EXPECT_EQ(q.modes.mass, MassModel::kLumped);
    EXPECT_EQ(q.newton.projection, HessianProjection::kNone);
  }
}

TEST(SolverSettings, PresetsOrderCostAndAccuracy) {
  const QualitySettings draft = resolved(v1::QUALITY_DRAFT);
  const QualitySettings balanced = resolved(v1::QUALITY_BALANCED);
  const QualitySettings precise = resolved(v1::QUALITY_PRECISE);
  EXPECT_GT(draft.newton.tolerance, balanced.newton.tolerance);
  EXPECT_GT(balanced.newton.tolerance, precise.newton.tolerance);
  EXPECT_GT(draft.modes.tolerance, balanced.modes.tolerance);
  EXPECT_GT(balanced.modes.tolerance, precise.modes.tolerance);
  EXPECT_LT(draft.extrapolation_steps, balanced.extrapolation_steps);
  EXPECT_LT(balanced.extrapolation_steps, precise.extrapolation_steps);
  EXPECT_GT(draft.min_step_fraction, balanced.min_step_fraction);
  EXPECT_GT(balanced.min_step_fraction, precise.min_step_fraction);
}

TEST(SolverSettings, EachPresetLandsInTheExtrapolationRequest) {
  for (const auto& row : kPresetRows) {
    const QualitySettings q = resolved(row.quality);
    ExtrapolationRequest request;
    apply_quality(q, request);
    const std::string name = v1::Quality_Name(row.quality);
    expect_newton_row(request.newton, row);
    EXPECT_EQ(request.min_step_fraction, row.min_step_fraction) << name;
    EXPECT_EQ(request.steps, row.steps) << name;
  }
}

Sheet rectangle(int nx, int ny) {
  SheetSpec spec;
  spec.mesh = std::move(rectangle_sheet(0.2, 0.2, nx, ny, TriangulationPattern::kUniform)).value();
  spec.material = IsotropicMaterial{4e6, 0.2, 1e-3, 500.0};
  return std::move(Sheet::create(std::move(spec))).value();
}

TEST(SolverSettings, ContactDistanceFromPresetUnlessTheSceneSetsOne) {
  const Sheet sheet = rectangle(20, 20);  // regular: its clearance at rest leaves the preset's rule
  for (const auto& row : kPresetRows) {
    const QualitySettings q = resolved(row.quality);
    ContactOptions scene_contact;
    scene_contact.mode = ContactMode::kOn;
    const ContactOptions derived = contact_options(scene_contact, q, sheet);
    EXPECT_EQ(derived.mode, ContactMode::kOn);
    EXPECT_DOUBLE_EQ(derived.activation_distance,
                     row.contact_activation_fraction * sheet.mean_edge_length());
    scene_contact.activation_distance = 3e-4;
    EXPECT_EQ(contact_options(scene_contact, q, sheet).activation_distance, 3e-4);
  }
}

TEST(SolverSettings, DerivedContactDistanceStaysBelowTheClearanceOfSlivers) {
  // 2 x 200 cells of 100 mm x 1 mm: rows 1 mm apart, mean edge about 34 mm. The preset's
  // fraction of the edge (3.4 mm) would put every row inside the barrier at rest.
  const Sheet slivers = rectangle(2, 200);
  const double clearance = rest_clearance(slivers, slivers.mean_edge_length());
  ASSERT_LT(clearance, 1.01e-3);
  ASSERT_GT(clearance, 0.9e-3);
  ContactOptions scene_contact;
  scene_contact.mode = ContactMode::kAuto;
  for (const auto& row : kPresetRows) {
    const ContactOptions derived = contact_options(scene_contact, resolved(row.quality), slivers);
    EXPECT_DOUBLE_EQ(derived.activation_distance, kRestClearanceFraction * clearance);
  }
}

TEST(SolverSettings, NonZeroFieldsOverrideThePreset) {
  v1::SolverSettings settings;
  settings.set_quality(v1::QUALITY_DRAFT);
  settings.set_newton_tolerance(3e-7);
  settings.set_newton_max_iterations(17);
  settings.set_eigen_tolerance(2e-9);
  settings.set_krylov_size(55);
  settings.set_threads(3);
  settings.set_mass(v1::MASS_MODEL_NONE);
  settings.set_project_hessian(true);
  settings.set_straight_line_search(true);
  settings.set_armijo(0.25);
  settings.set_backtrack(0.7);
  settings.set_line_search_steps(9);
  settings.set_min_step_fraction(0.125);
  const QualitySettings q = resolve_quality(settings);
  EXPECT_FALSE(q.newton.follow_rotations);
  EXPECT_TRUE(resolve_quality(v1::SolverSettings{}).newton.follow_rotations);
  EXPECT_EQ(q.newton.armijo, 0.25);
  EXPECT_EQ(q.newton.backtrack, 0.7);
  EXPECT_EQ(q.newton.max_line_search_steps, 9);
  EXPECT_EQ(q.min_step_fraction, 0.125);
  EXPECT_EQ(q.newton.tolerance, 3e-7);
  EXPECT_EQ(q.newton.max_iterations, 17);
  EXPECT_EQ(q.modes.tolerance, 2e-9);
  EXPECT_EQ(q.modes.krylov_size, 55);
  EXPECT_EQ(q.newton.threads, 3);
  EXPECT_EQ(q.modes.threads, 3);
  EXPECT_EQ(q.modes.mass, MassModel::kNone);
  EXPECT_EQ(q.newton.projection, HessianProjection::kPerElement);
  EXPECT_EQ(q.extrapolation_steps, 6);  // no override field for steps
}

TEST(SolverSettings, ValidationNamesTheField) {
  struct Row {
    void (*mutate)(v1::SolverSettings&);
    const char* message;
  };
  const Row rows[] = {
      {[](v1::SolverSettings& s) { s.set_newton_tolerance(-1); },
       "solver.newton_tolerance: must be in [0, 1) (0 = preset), got -1"},
      {[](v1::SolverSettings& s) { s.set_eigen_tolerance(2); },
       "solver.eigen_tolerance: must be in [0, 1) (0 = preset), got 2"},
      {[](v1::SolverSettings& s) { s.set_newton_max_iterations(-3); },
       "solver.newton_max_iterations: must be in [0, 100000] (0 = preset), got -3"},
      {[](v1::SolverSettings& s) { s.set_krylov_size(-1); },
       "solver.krylov_size: must be in [0, 100000] (0 = preset), got -1"},
      {[](v1::SolverSettings& s) { s.set_armijo(1); },
       "solver.armijo: must be in [0, 1) (0 = preset), got 1"},
      {[](v1::SolverSettings& s) { s.set_backtrack(-0.5); },
       "solver.backtrack: must be in [0, 1) (0 = preset), got -0.5"},
      {[](v1::SolverSettings& s) { s.set_line_search_steps(-2); },
       "solver.line_search_steps: must be in [0, 1000] (0 = preset), got -2"},
      {[](v1::SolverSettings& s) { s.set_min_step_fraction(1.5); },
       "solver.min_step_fraction: must be in [0, 1] (0 = preset), got 1.5"},
      {[](v1::SolverSettings& s) { s.set_threads(5000); },
       "solver.threads: must be in [0, 1024] (0 = preset), got 5000"},
      {[](v1::SolverSettings& s) { s.set_quality(static_cast<v1::Quality>(9)); },
       "solver.quality: unknown value 9"},
      {[](v1::SolverSettings& s) { s.set_mass(static_cast<v1::MassModel>(7)); },
       "solver.mass: unknown value 7"},
  };
  for (const auto& row : rows) {
    v1::SolverSettings settings;
    row.mutate(settings);
    const Status status = validate_solver_settings(settings, "solver");
    EXPECT_EQ(status.code(), StatusCode::kInvalidArgument) << row.message;
    EXPECT_EQ(status.message(), row.message);
  }
  EXPECT_TRUE(validate_solver_settings(v1::SolverSettings(), "solver").ok());
}

TEST(SolverSettings, MassNames) {
  EXPECT_EQ(to_core_mass(v1::MASS_MODEL_UNSPECIFIED), MassModel::kLumped);
  EXPECT_EQ(to_core_mass(v1::MASS_MODEL_NONE), MassModel::kNone);
  EXPECT_EQ(to_proto_mass(MassModel::kLumped), v1::MASS_MODEL_LUMPED);
  EXPECT_STREQ(mass_model_name(MassModel::kLumped), "lumped");
  EXPECT_STREQ(mass_model_name(MassModel::kNone), "none");
}

}  // namespace
}  // namespace modalfold::scene
