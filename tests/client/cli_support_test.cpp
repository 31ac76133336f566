// The supported-sheet examples end to end (examples/scenes/cantilever.json: one edge clamped;
// pinned_corners.json: four corners pinned): `modes` finds no rigid mode and the cantilever's
// lowest frequency near plate theory's, and a short `extrapolate` folds each.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "client_test_support.h"

namespace modalfold {
namespace {

using client_test::lines_of;
using client_test::ProcessResult;
using client_test::TempDir;
using nlohmann::json;

std::string scene(const std::string& name) {
  return std::string(MODALFOLD_EXAMPLES_DIR) + "/scenes/" + name;
}

// cantilever.json: 0.2 m square, Y = 4 MPa, ν = 0.3, h = 1 mm, ρ = 500 kg/m³.
constexpr double kSide = 0.2, kYoungs = 4e6, kPoisson = 0.3, kThickness = 1e-3, kDensity = 500;
// Leissa's first cantilever frequency parameter ω a² √(ρh/D) (tests/modes/cantilever_plate_test.cpp
// follows all five under refinement); the example's 20 x 20 shape-operator mesh is within 2 %.
constexpr double kLeissaFirst = 3.492;
constexpr double kFirstModeTolerance = 0.02;

class CliSupport : public ::testing::Test {
 protected:
  ProcessResult modalfold(const std::vector<std::string>& args) {
    return client_test::run_program(MODALFOLD_CLI_PATH, args, dir_.path());
  }
  json modes(const std::string& name) {
    const ProcessResult result = modalfold({"modes", scene(name), "--count", "4", "--json"});
    EXPECT_EQ(result.exit_code, 0) << result.err;
    return result.exit_code == 0 ? json::parse(result.out) : json{};
  }
  /// Folds mode 0 in two steps; the steps' JSON lines.
  std::vector<json> fold(const std::string& name) {
    const ProcessResult result =
        modalfold({"extrapolate", scene(name), "--mode", "0", "--max-linearised-angle", "20",
                   "--steps", "2", "--json"});
    EXPECT_EQ(result.exit_code, 0) << result.err;
    std::vector<json> steps;
    for (const std::string& line : lines_of(result.out)) steps.push_back(json::parse(line));
    return steps;
  }
  TempDir dir_;
};

TEST_F(CliSupport, CantileverHasNoRigidModeAndPlateTheorysLowestFrequency) {
  const json result = modes("cantilever.json");
  ASSERT_EQ(result["rigid_mode_count"].get<int>(), 0);
  const double D = kYoungs * std::pow(kThickness, 3) / (12.0 * (1.0 - kPoisson * kPoisson));
  const double parameter = std::sqrt(result["eigenvalues"][0].get<double>()) * kSide * kSide *
                           std::sqrt(kDensity * kThickness / D);
  EXPECT_NEAR(parameter / kLeissaFirst, 1.0, kFirstModeTolerance) << parameter;
  const std::vector<json> steps = fold("cantilever.json");
  ASSERT_EQ(steps.size(), 2u);
  for (const json& step : steps) EXPECT_TRUE(step["converged"].get<bool>()) << step.dump();
}

TEST_F(CliSupport, PinnedCornersHoldEveryRigidMotion) {
  EXPECT_EQ(modes("pinned_corners.json")["rigid_mode_count"].get<int>(), 0);
  const std::vector<json> steps = fold("pinned_corners.json");
  ASSERT_EQ(steps.size(), 2u);
  for (const json& step : steps) EXPECT_TRUE(step["converged"].get<bool>()) << step.dump();
}

}  // namespace
}  // namespace modalfold
