// Fuzz target: the requests that make the daemon compute, in binary protobuf as gRPC hands
// them to the service, through what the service does before it computes: validation, the
// request plan, the server's caps and the memory estimate against the budget
// (modalfold_service.cpp). Nothing is solved: a plan that passes is where the worker would
// start. CreateSession goes on through the store (in memory), which builds the Sheet.
//
// Input: byte 0 picks the request (low 3 bits) and the session it names (bit 3: a free
// hinge sheet or a clamped shape-operator one); the rest is the message.
#include <string>

#include "core/model/sheet.h"
#include "scene/scene_convert.h"
#include "scene/scene_json.h"
#include "server/admission.h"
#include "server/memory_budget.h"
#include "server/memory_estimate.h"
#include "server/request_plans.h"
#include "server/session_store.h"
#include "server/streaming_call.h"
#include "tests/fuzz/fuzz_support.h"

namespace {

namespace server = modalfold::server;
namespace v1 = modalfold::v1;

/// The daemon's caps, but meshes small enough that CreateSession builds in about a
/// millisecond under ASan (a 9×9-vertex grid; the store refuses larger ones before building,
/// so a larger sheet would only run the same code longer).
constexpr int kMaxVertices = 100;
/// A budget of the order of a small daemon's: the estimates are compared with it, never
/// allocated.
constexpr std::int64_t kBudgetBytes = std::int64_t{4} << 30;

constexpr char kFreeSheet[] = R"({
  "name": "free", "mesh": {"rectangle": {"width": 0.2, "height": 0.2, "nx": 6, "ny": 6}},
  "material": {"isotropic": {"youngsModulus": 4e6, "poissonRatio": 0.2, "thickness": 0.001, "density": 500}},
  "contact": {"mode": "CONTACT_MODE_AUTO"},
  "run": {"modeCount": 12, "foldModes": [6, 7], "maxLinearisedFoldAngleDeg": 90, "steps": 4}})";
constexpr char kClampedSheet[] = R"({
  "name": "clamped", "mesh": {"rectangle": {"width": 0.2, "height": 0.2, "nx": 6, "ny": 6}},
  "material": {"isotropic": {"youngsModulus": 4e6, "poissonRatio": 0.3, "thickness": 0.001, "density": 500}},
  "bending": "BENDING_MODEL_SHAPE_OPERATOR",
  "boundary": {"clampedEdgeFrom": [-0.1, -0.1, 0], "clampedEdgeTo": [-0.1, 0.1, 0]},
  "run": {"modeCount": 8, "foldModes": [0, 1], "maxLinearisedFoldAngleDeg": 60, "steps": 4}})";

struct Session {
  v1::Scene scene;
  std::shared_ptr<const modalfold::Sheet> sheet;
};

struct Daemon {
  modalfold::server::MemoryBudget budget{kBudgetBytes};
  server::Admission admission{server::AdmissionLimits{}, budget};
  std::unique_ptr<server::SessionStore> store;
  Session sessions[2];
};

Daemon& daemon() {
  static Daemon instance;
  return instance;
}

Session make_session(const char* json) {
  auto scene = modalfold::scene::parse_scene_json(json);
  modalfold::fuzz::require(scene.ok(), "fixed scene parses");
  auto converted = modalfold::scene::to_sheet_spec(*scene, "");
  modalfold::fuzz::require(converted.ok(), "fixed scene converts");
  auto sheet = modalfold::Sheet::create(std::move(converted->spec));
  modalfold::fuzz::require(sheet.ok(), "fixed scene builds");
  return {*scene, std::make_shared<const modalfold::Sheet>(std::move(sheet).value())};
}

template <typename Message>
bool parse(const std::uint8_t* data, std::size_t size, Message& message) {
  return message.ParseFromArray(data, static_cast<int>(size));
}

void create_session(const v1::CreateSessionRequest& request) {
  if (!request.has_scene()) return;
  Daemon& d = daemon();
  if (!d.admission.check_scene(request.scene()).ok()) return;
  auto session = d.store->create(request.scene());
  if (session.ok()) (void)d.store->remove((*session)->id());
}

void compute_modes(const v1::ComputeModesRequest& request, const Session& session) {
  auto plan =
      server::plan_compute_modes(request, session.scene, server::mode_limit(*session.sheet));
  if (!plan.ok() || !daemon().admission.cap(*plan).ok()) return;
  const auto bytes = server::mode_solve_bytes(server::sheet_size(*session.sheet), plan->options);
  (void)daemon().budget.fits(bytes, "ComputeModes");
}

void get_mode(const v1::GetModeRequest& request, const Session& session) {
  (void)server::plan_get_mode(request, session.scene, server::mode_limit(*session.sheet));
}

void extrapolate(const v1::ExtrapolateRequest& request, const Session& session) {
  auto plan = server::plan_extrapolation(request, session.scene, *session.sheet);
  if (!plan.ok() || !daemon().admission.cap(*plan).ok()) return;
  // As the service claims it: the computation and the stream's buffer of events.
  const server::SheetSize size = server::sheet_size(*session.sheet);
  const auto bytes =
      server::extrapolation_bytes(size, *plan, /*modes_cached=*/false) +
      server::extrapolation_stream_bytes(size, *plan, server::kStreamPayloadCapacity);
  (void)daemon().budget.fits(bytes, "Extrapolate");
}

void start_design_job(const v1::StartDesignJobRequest& request, const Session& session) {
  auto plan = server::plan_design(request.spec(), session.scene, *session.sheet);
  if (!plan.ok() || !daemon().admission.cap(*plan).ok()) return;
  const auto bytes =
      server::design_bytes(server::sheet_size(*session.sheet), *plan, /*modes_cached=*/false);
  (void)daemon().budget.fits(bytes, "StartDesignJob");
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  modalfold::fuzz::quiet_logs();
  modalfold::fuzz::quiet_protobuf_logs();
  Daemon& d = daemon();
  server::SessionStoreOptions options;
  options.max_vertices = kMaxVertices;
  auto store = server::SessionStore::open(options);
  modalfold::fuzz::require(store.ok(), "memory store opens");
  d.store = std::move(store).value();
  d.sessions[0] = make_session(kFreeSheet);
  d.sessions[1] = make_session(kClampedSheet);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  constexpr int kRequestBits = 0x7;
  constexpr int kSessionBit = 0x8;
  const Session& session = daemon().sessions[(data[0] & kSessionBit) ? 1 : 0];
  const std::uint8_t* message = data + 1;
  const std::size_t length = size - 1;
  switch (data[0] & kRequestBits) {
    case 0: {
      v1::CreateSessionRequest request;
      if (parse(message, length, request)) create_session(request);
      break;
    }
    case 1: {
      v1::ComputeModesRequest request;
      if (parse(message, length, request)) compute_modes(request, session);
      break;
    }
    case 2: {
      v1::GetModeRequest request;
      if (parse(message, length, request)) get_mode(request, session);
      break;
    }
    case 3: {
      v1::ExtrapolateRequest request;
      if (parse(message, length, request)) extrapolate(request, session);
      break;
    }
    case 4: {
      v1::StartDesignJobRequest request;
      if (parse(message, length, request)) start_design_job(request, session);
      break;
    }
    default:
      break;
  }
  return 0;
}
