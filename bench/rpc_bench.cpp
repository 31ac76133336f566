/// RPC overhead (issue #7): the same request called in core directly, through the embedded
/// in-process server (modalfold::Client over an in-process channel, no network) and over
/// loopback TCP to a real ModalFoldServer (modalfold::Client, plaintext). Prints one table.
/// Times are of this machine; compare the columns of one run (the machine may be loaded).
///
/// Rows: the modes of the 40×40 sheet of the target (the example scene's material on
/// a generated 40×40 square; a fresh session per repetition, since a session answers
/// repeated requests from its cache), a strain-space fold of mode 10 to 60° in 10 steps with
/// positions streamed at every step (as `modalfold run` asks), and tiny calls as p50 / p99
/// round trips: GetSession of a 2×2 sheet (core column: the session store's lookup and
/// snapshot, which is the handler's work) and Health (no core work). Contact is off: the
/// fold stays far from itself, and a contact-free fold keeps the repetitions' work equal,
/// so the columns differ by the service alone. One more row: the admission check a
/// ComputeModes passes before it runs (plan, caps, memory estimate, reservation and release),
/// per call and as a share of core's ComputeModes.
#include <fmt/format.h>
#include <sys/resource.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "client/client.h"
#include "client/core_convert.h"
#include "client/embedded_client.h"
#include "core/folding/extrapolation.h"
#include "core/model/sheet.h"
#include "core/model/sheet_assembler.h"
#include "core/modes/linear_modes.h"
#include "core/solve/sparse_cholesky.h"
#include "scene/scene_convert.h"
#include "scene/scene_json.h"
#include "server/admission.h"
#include "server/memory_estimate.h"
#include "server/modalfold_server.h"
#include "server/request_plans.h"
#include "server/session_store.h"

using namespace modalfold;

namespace {

constexpr int kModeCount = 20;
constexpr int kFoldMode = 10;  // the benchmark mode
constexpr double kFoldDegrees = 60.0;
constexpr int kSheetCells = 40;  // the target: overhead on the 40×40 sheet
constexpr int kFoldSteps = 10;
constexpr int kAdmissionGoalCells = 20;  // the admission check's goal: <= 1 % of this sheet's modes
constexpr int kHeavyRepetitions = 3;     // modes and folds: seconds each
constexpr int kTinyCalls = 2000;         // enough samples for a p99
constexpr int kTinySheetCells = 2;
constexpr double kSheetSide = 0.2;  // [m], as the example scenes

template <class T>
T must(StatusOr<T> value, const char* what) {
  if (!value.ok()) {
    std::fprintf(stderr, "rpc_bench: %s: %s\n", what, value.status().to_string().c_str());
    std::exit(1);
  }
  return std::move(value).value();
}

void must(const Status& status, const char* what) {
  if (!status.ok()) {
    std::fprintf(stderr, "rpc_bench: %s: %s\n", what, status.to_string().c_str());
    std::exit(1);
  }
}

/// Wall and process CPU time of one call. CPU time sums every thread of the process
/// (the service's workers, gRPC's threads, serialization), so it counts the service's work
/// whichever thread does it, and it hardly moves with other load on a shared machine.
struct Cost {
  double wall = 0.0;
  double cpu = 0.0;
  /// Extrapolation only: core's own time for the steps (the sum of the step records'
  /// seconds), measured inside the same call, so the share of the call's wall time outside
  /// it is the service's and hardly depends on other load.
  double steps = 0.0;
};

double process_cpu_seconds() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  const auto seconds = [](const timeval& t) { return t.tv_sec + 1e-6 * t.tv_usec; };
  return seconds(usage.ru_utime) + seconds(usage.ru_stime);
}

Cost cost_of(const std::function<void()>& f) {
  const double cpu0 = process_cpu_seconds();
  const auto start = std::chrono::steady_clock::now();
  f();
  return {std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(),
          process_cpu_seconds() - cpu0};
}

double seconds_of(const std::function<void()>& f) { return cost_of(f).wall; }

double median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  return values[values.size() / 2];
}

/// Medians over repetitions (of the times, and of the share outside the steps).
struct Costs {
  std::vector<double> wall, cpu, steps, outside;
  void add(const Cost& cost) {
    wall.push_back(cost.wall);
    cpu.push_back(cost.cpu);
    steps.push_back(cost.steps);
    outside.push_back(cost.steps > 0.0 ? 1.0 - cost.steps / cost.wall : 0.0);
  }
  Cost median_cost() const { return {median(wall), median(cpu), median(steps)}; }
  double median_outside() const { return median(outside); }
};

struct Percentiles {
  double p50 = 0.0;
  double p99 = 0.0;
};

Percentiles round_trips(const std::function<void()>& call) {
  std::vector<double> times;
  for (int i = 0; i < kTinyCalls; ++i) times.push_back(seconds_of(call));
  std::sort(times.begin(), times.end());
  const auto at = [&](double q) { return times[static_cast<std::size_t>(q * (times.size() - 1))]; };
  return {at(0.50), at(0.99)};
}

v1::Scene square_scene(int cells) {
  const std::string examples = MODALFOLD_EXAMPLES_DIR;
  v1::Scene scene = must(scene::read_scene_file(examples + "/scenes/square20x20.json"), "scene");
  v1::RectangleGenerator* rectangle = scene.mutable_mesh()->mutable_rectangle();
  rectangle->set_width(kSheetSide);
  rectangle->set_height(kSheetSide);
  rectangle->set_nx(cells);
  rectangle->set_ny(cells);
  scene.mutable_contact()->set_mode(v1::CONTACT_MODE_OFF);
  return scene;
}

v1::Scene tiny_scene() { return square_scene(kTinySheetCells); }

v1::ExtrapolateRequest fold_request(const std::string& session_id) {
  v1::ExtrapolateRequest request;
  request.set_session_id(session_id);
  v1::ModeWeight* weight = request.add_modes();
  weight->set_mode(kFoldMode);
  weight->set_weight(1.0);
  request.mutable_schedule()->set_max_linearised_fold_angle_deg(kFoldDegrees);
  request.mutable_schedule()->set_steps(kFoldSteps);
  request.set_positions_every(1);
  request.set_positions_precision(v1::PRECISION_DOUBLE);
  return request;
}

v1::ComputeModesRequest modes_request() {
  v1::ComputeModesRequest request;
  request.set_count(kModeCount);
  request.set_mass(v1::MASS_MODEL_LUMPED);
  return request;
}

/// One way of calling: core directly, or a Client (embedded or remote). The heavy calls run
/// in interleaved rounds (core, in-process, TCP, core, ...) so that load drifting over the
/// run falls on every column alike.
class Caller {
 public:
  virtual ~Caller() = default;
  virtual Cost modes() = 0;
  virtual Cost fold() = 0;
  virtual Percentiles get_session() = 0;
  virtual Percentiles health() = 0;
};

class CoreCaller : public Caller {
 public:
  explicit CoreCaller(const v1::Scene& scene)
      : scene_(scene),
        converted_(must(scene::to_sheet_spec(scene, ""), "scene conversion")),
        sheet_(must(Sheet::create(converted_.spec), "sheet")),
        modes_plan_(
            must(server::plan_compute_modes(modes_request(), scene, server::mode_limit(sheet_)),
                 "modes plan")),
        fold_plan_(
            must(server::plan_extrapolation(fold_request("core"), scene, sheet_), "fold plan")) {}

  Cost modes() override {
    return cost_of(
        [&] { modes_ = must(compute_linear_modes(sheet_, modes_plan_.options), "modes"); });
  }
  Cost fold() override {
    double steps = 0.0;
    Cost cost = cost_of([&] {
      const ExtrapolationResult result =
          must(extrapolate(sheet_, modes_, fold_plan_.request), "fold");
      if (!result.completed) must(result.failure, "fold");
      for (const StepRecord& step : result.steps) steps += step.seconds;
    });
    cost.steps = steps;
    return cost;
  }
  Percentiles get_session() override {
    std::unique_ptr<server::SessionStore> store =
        must(server::SessionStore::open(server::SessionStoreOptions{}), "session store");
    const std::string id = must(store->create(tiny_scene()), "tiny session")->id();
    return round_trips([&] {
      const v1::Session session = must(store->get(id), "lookup")->snapshot();
      if (session.id() != id) std::exit(1);
    });
  }
  Percentiles health() override { return {}; }  // no health check without a server

 private:
  v1::Scene scene_;
  scene::ConvertedScene converted_;
  Sheet sheet_;
  server::ModesPlan modes_plan_;
  server::ExtrapolationPlan fold_plan_;
  LinearModes modes_;
};

class ClientCaller : public Caller {
 public:
  ClientCaller(Client& client, const v1::Scene& scene) : client_(client), scene_(scene) {}
  ~ClientCaller() override {
    if (!session_id_.empty()) (void)client_.delete_session(session_id_);
  }

  /// A fresh session each time: a session answers repeated requests from its cache.
  Cost modes() override {
    if (!session_id_.empty()) must(client_.delete_session(session_id_), "delete session");
    session_id_ = must(client_.create_session(scene_), "create session").id();
    return cost_of([&] {
      (void)must(client_.compute_modes(session_id_, kModeCount, v1::MASS_MODEL_LUMPED), "modes");
    });
  }
  Cost fold() override {
    double steps = 0.0;
    Cost cost = cost_of([&] {
      const ExtrapolationSummary summary =
          must(client_.extrapolate(fold_request(session_id_),
                                   [&](const v1::Step& wire) {
                                     // Decoded as the CLI does, so the column keeps the cost of the
                                     // positions.
                                     steps += must(to_step_record(wire), "step").seconds;
                                     return true;
                                   }),
               "fold");
      if (!summary.completed) {
        std::fprintf(stderr, "rpc_bench: fold stopped: %s\n", summary.failure.c_str());
        std::exit(1);
      }
    });
    cost.steps = steps;
    return cost;
  }
  Percentiles get_session() override {
    const std::string tiny = must(client_.create_session(tiny_scene()), "tiny session").id();
    return round_trips([&] { (void)must(client_.get_session(tiny), "GetSession"); });
  }
  Percentiles health() override {
    return round_trips([&] { (void)must(client_.health(), "Health"); });
  }

 private:
  Client& client_;
  v1::Scene scene_;
  std::string session_id_;
};

std::string ms(double seconds) { return fmt::format("{:.3f}", seconds * 1e3); }

std::string overhead(double seconds, double core_seconds) {
  return fmt::format("{:+.1f}%", 100.0 * (seconds - core_seconds) / core_seconds);
}

constexpr int kColumns = 3;  // core, in-process, loopback TCP

void print_row(const char* name, const std::array<Cost, kColumns>& cost, double Cost::*field) {
  std::printf("| %s | %s | %s | %s | %s | %s |\n", name, ms(cost[0].*field).c_str(),
              ms(cost[1].*field).c_str(), ms(cost[2].*field).c_str(),
              overhead(cost[1].*field, cost[0].*field).c_str(),
              overhead(cost[2].*field, cost[0].*field).c_str());
}

}  // namespace

/// Admission's cost per ComputeModes on `scene`'s sheet: its plan, the caps, the memory
/// estimate and a reservation taken and released, averaged over many checks.
double admission_check_seconds(const v1::Scene& scene) {
  constexpr int kChecks = 20000;
  const auto converted = must(scene::to_sheet_spec(scene, ""), "scene conversion");
  const Sheet sheet = must(Sheet::create(converted.spec), "sheet");
  server::MemoryBudget budget(std::int64_t{1} << 40);
  const server::Admission admission(server::AdmissionLimits{}, budget);
  v1::ComputeModesRequest request;
  request.set_count(kModeCount);
  std::int64_t total = 0;  // keeps the work observable
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < kChecks; ++i) {
    auto plan = must(server::plan_compute_modes(request, scene, server::mode_limit(sheet)), "plan");
    (void)must(admission.cap(plan), "caps");
    const std::int64_t bytes = server::mode_solve_bytes(server::sheet_size(sheet), plan.options);
    auto reservation =
        must(budget.reserve(bytes, "ComputeModes", std::chrono::steady_clock::now()), "reserve");
    total += reservation->bytes();
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (total <= 0) std::fprintf(stderr, "rpc_bench: admission estimated nothing\n");
  return seconds / kChecks;
}

/// The symbolic analysis admission could use for the factor's size instead of its fill
/// model: the modes' Hessian pattern built and analysed by CHOLMOD, once per session. Not
/// used (its cost is a large share of a ComputeModes; docs/operations.md); measured here with
/// the factor values it finds, against the fill model's.
struct SymbolicAnalysis {
  double seconds = 0;
  std::int64_t factor_values = 0;
  std::int64_t model_values = 0;  ///< the whole pattern's fill model (memory_estimate.h)
};
SymbolicAnalysis symbolic_analysis(const v1::Scene& scene) {
  constexpr int kAnalyses = 5;
  const auto converted = must(scene::to_sheet_spec(scene, ""), "scene conversion");
  const Sheet sheet = must(Sheet::create(converted.spec), "sheet");
  SymbolicAnalysis out;
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < kAnalyses; ++i) {
    const SheetAssembler assembler(sheet, sheet.mode_dofs());
    SparseCholesky cholesky;
    cholesky.analyze(assembler.pattern());
    out.factor_values = cholesky.factor_values();
  }
  out.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() / kAnalyses;
  out.model_values = server::equilibrium_factor_nonzeros(server::sheet_size(sheet));
  return out;
}

int main() {
  const v1::Scene scene = square_scene(kSheetCells);
  CoreCaller core(scene);
  Client embedded = must(start_embedded_client(), "embedded server");
  ClientCaller in_process(embedded, scene);
  server::ServerOptions options;
  options.listen = "127.0.0.1:0";
  std::unique_ptr<server::ModalFoldServer> server =
      must(server::ModalFoldServer::BuildAndStart(options), "server");
  RemoteOptions remote_options;
  remote_options.address = "127.0.0.1:" + std::to_string(server->port());
  Client remote = must(Client::connect_remote(remote_options), "remote client");
  ClientCaller tcp(remote, scene);
  const std::array<Caller*, kColumns> callers = {&core, &in_process, &tcp};

  std::array<Costs, kColumns> modes, folds;
  for (int round = 0; round < kHeavyRepetitions; ++round) {
    std::printf("round %d of %d ...\n", round + 1, kHeavyRepetitions);
    for (int c = 0; c < kColumns; ++c) {
      modes[c].add(callers[c]->modes());
      folds[c].add(callers[c]->fold());
    }
  }
  std::array<Cost, kColumns> mode_cost, fold_cost;
  std::array<double, kColumns> fold_outside{};
  std::array<Percentiles, kColumns> get_session, health;
  for (int c = 0; c < kColumns; ++c) {
    mode_cost[c] = modes[c].median_cost();
    fold_cost[c] = folds[c].median_cost();
    fold_outside[c] = folds[c].median_outside();
    get_session[c] = callers[c]->get_session();
    health[c] = callers[c]->health();
  }

  std::printf(
      "\nRPC overhead, %dx%d sheet (%d modes; fold of mode %d to %.0f deg in %d steps,\n"
      "positions streamed every step, contact off; median of %d interleaved rounds).\n"
      "CPU = process CPU time of the call, all threads; wall = elapsed time. The share\n"
      "outside core's steps is paired within each call (the service's cost: the\n"
      "request plan, streaming, serialization, transport), so it hardly moves with\n"
      "other load. Tiny calls: %d round trips.\n\n",
      kSheetCells, kSheetCells, kModeCount, kFoldMode, kFoldDegrees, kFoldSteps, kHeavyRepetitions,
      kTinyCalls);
  std::printf(
      "| request | core [ms] | in-process [ms] | loopback TCP [ms] | in-process overhead | TCP "
      "overhead |\n");
  std::printf("|---|---|---|---|---|---|\n");
  print_row("ComputeModes, CPU", mode_cost, &Cost::cpu);
  print_row("ComputeModes, wall", mode_cost, &Cost::wall);
  const std::string fold_name = fmt::format("Extrapolate ({} steps)", kFoldSteps);
  print_row((fold_name + ", CPU").c_str(), fold_cost, &Cost::cpu);
  print_row((fold_name + ", wall").c_str(), fold_cost, &Cost::wall);
  print_row((fold_name + ", core's steps inside the call").c_str(), fold_cost, &Cost::steps);
  std::printf(
      "| Extrapolate, share of the call's wall time outside core's steps | %.2f%% | %.2f%% | "
      "%.2f%% | %+.2f points | %+.2f points |\n",
      100.0 * fold_outside[0], 100.0 * fold_outside[1], 100.0 * fold_outside[2],
      100.0 * (fold_outside[1] - fold_outside[0]), 100.0 * (fold_outside[2] - fold_outside[0]));
  std::printf("| Extrapolate steps/s (wall) | %.1f | %.1f | %.1f | | |\n",
              kFoldSteps / fold_cost[0].wall, kFoldSteps / fold_cost[1].wall,
              kFoldSteps / fold_cost[2].wall);
  std::printf("| GetSession p50 / p99 | %s / %s | %s / %s | %s / %s | | |\n",
              ms(get_session[0].p50).c_str(), ms(get_session[0].p99).c_str(),
              ms(get_session[1].p50).c_str(), ms(get_session[1].p99).c_str(),
              ms(get_session[2].p50).c_str(), ms(get_session[2].p99).c_str());
  std::printf("| Health p50 / p99 | — | %s / %s | %s / %s | | |\n", ms(health[1].p50).c_str(),
              ms(health[1].p99).c_str(), ms(health[2].p50).c_str(), ms(health[2].p99).c_str());
  const double admission = admission_check_seconds(scene);
  std::printf(
      "| Admission check per ComputeModes (plan, caps, estimate, reservation) | %s | "
      "%.4f%% of core's ComputeModes | | | |\n",
      fmt::format("{:.1f} us", 1e6 * admission).c_str(), 100.0 * admission / mode_cost[0].wall);
  // The goal is stated against the 20×20 sheet's ComputeModes: a smaller solve, so
  // the admission check weighs more there.
  const v1::Scene small = square_scene(kAdmissionGoalCells);
  CoreCaller small_core(small);
  Costs small_modes;
  for (int round = 0; round < kHeavyRepetitions; ++round) small_modes.add(small_core.modes());
  const double small_admission = admission_check_seconds(small);
  const double small_wall = small_modes.median_cost().wall;
  std::printf(
      "| Admission check per ComputeModes, %dx%d sheet | %s | %.4f%% of core's %dx%d "
      "ComputeModes (%s) | | | |\n",
      kAdmissionGoalCells, kAdmissionGoalCells,
      fmt::format("{:.1f} us", 1e6 * small_admission).c_str(), 100.0 * small_admission / small_wall,
      kAdmissionGoalCells, kAdmissionGoalCells, fmt::format("{:.1f} ms", 1e3 * small_wall).c_str());
  const SymbolicAnalysis analysis = symbolic_analysis(scene);
  std::printf(
      "| Symbolic analysis per session (pattern + CHOLMOD analyze; not used: %lld factor "
      "values, the whole pattern's model %lld) | %s | %.1f%% of core's ComputeModes | | | |\n",
      static_cast<long long>(analysis.factor_values), static_cast<long long>(analysis.model_values),
      fmt::format("{:.1f} ms", 1e3 * analysis.seconds).c_str(),
      100.0 * analysis.seconds / mode_cost[0].wall);
  server->shutdown();
  return 0;
}
