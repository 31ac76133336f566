// modalfold modes SCENE [--count N] [--mass lumped|none] [--json]
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <iostream>
#include <memory>

#include "client/cli/commands.h"
#include "client/cli/scene_session.h"
#include "scene/run_defaults.h"

namespace modalfold::cli {
namespace {

struct ModesFlags {
  SceneFlags scene;
  ConnectionFlags connection;
  int count = 0;
  std::string mass = "lumped";
  bool json = false;
};

void print_table(const ModesResult& modes, const std::string& scene_name) {
  std::cout << fmt::format("scene {}: {} modes, mass {}, {} rigid, {:.3f} s{}\n", scene_name,
                           modes.eigenvalues.size(), mass_name(modes.mass), modes.rigid_mode_count,
                           modes.seconds, modes.cached ? " (cached)" : "");
  const char* unit = modes.mass == v1::MASS_MODEL_NONE ? "N/m" : "1/s^2";
  std::cout << fmt::format("{:>5} {:<8} {:>18} {:>12}\n", "mode", "kind",
                           fmt::format("eigenvalue[{}]", unit), "residual");
  for (std::size_t i = 0; i < modes.eigenvalues.size(); ++i) {
    const bool rigid = static_cast<int>(i) < modes.rigid_mode_count;
    const double residual = i < modes.residuals.size() ? modes.residuals[i] : 0.0;
    std::cout << fmt::format("{:>5} {:<8} {:>18.7g} {:>12.3g}\n", i, rigid ? "rigid" : "flexible",
                             modes.eigenvalues[i], residual);
  }
  for (const std::vector<int>& group : modes.degenerate_groups) {
    std::cout << fmt::format("degenerate group: {}\n", fmt::join(group, ", "));
  }
  std::cout.flush();
}

int run_modes(const ModesFlags& flags) {
  auto session = SceneSession::open(flags.scene, flags.connection);
  if (!session.ok()) {
    print_error(session.status().message());
    return exit_code_for(session.status());
  }
  SceneSession& s = **session;
  const int plan_count = s.scene().run().mode_count();
  // A count nobody asked for (the scene's or the default) shrinks to what a small sheet has.
  const int count = flags.count > 0
                        ? flags.count
                        : std::min(plan_count > 0 ? plan_count : scene::kDefaultModeCount,
                                   std::max(1, s.sheet().mode_count()));
  if (count > s.sheet().mode_count()) {
    const Status bad = invalid_argument(
        "--count " + std::to_string(count) + ": more than the sheet's " +
        std::to_string(s.sheet().mode_count()) + " modes (its free degrees of freedom less one)");
    print_error(bad.message());
    return exit_code_for(bad);
  }
  Progress progress(Progress::detect(flags.connection.quiet));
  StatusOr<ModesResult> modes = compute_modes(s, count, parse_mass(flags.mass), progress);
  if (!modes.ok()) {
    print_error(modes.status().message());
    return exit_code_for(modes.status());
  }
  if (flags.json) {
    std::cout << modes_json(*modes, s.scene().name()).dump() << std::endl;
  } else {
    print_table(*modes, s.scene().name());
  }
  return kExitOk;
}

}  // namespace

Command add_modes_command(CLI::App& app) {
  const auto [command, flags] = add_scene_command<ModesFlags>(
      app, "modes", "Linear vibration modes of a sheet (K u = lambda M u)");
  command
      ->add_option(
          "--count", flags->count,
          fmt::format(
              "Modes to compute, rigid ones included (default: the scene's run plan, or {})",
              scene::kDefaultModeCount))
      ->check(kPositive);
  command
      ->add_option("--mass", flags->mass,
                   "Mass model: lumped (K u = lambda M u) or none (K u = lambda u)")
      ->check(CLI::IsMember({"lumped", "none"}));
  command->add_flag("--json", flags->json, "Print one JSON object instead of a table");
  add_connection_flags(*command, flags->connection, /*scene_command=*/true);
  return {command, [shared_flags = flags] { return run_modes(*shared_flags); }};
}

}  // namespace modalfold::cli
