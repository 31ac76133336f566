// Bad inputs, one row per rule: each RPC answers with the right code and a message naming
// the field and the value.

#include <gtest/gtest.h>
#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>

#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <sstream>

#include "test_server.h"

namespace modalfold::server {
namespace {

using testing::context;
using testing::read_all;

struct Row {
  const char* name;
  std::function<grpc::Status(v1::ModalFold::Stub&, const std::string& session_id)> call;
  grpc::StatusCode code;
  std::string message;  ///< expected substring
};

grpc::Status create(v1::ModalFold::Stub& stub, const v1::CreateSessionRequest& request) {
  v1::Session out;
  return stub.CreateSession(context().get(), request, &out);
}

grpc::Status create_with(std::function<void(v1::Scene&)> mutate, v1::ModalFold::Stub& stub) {
  v1::CreateSessionRequest request;
  *request.mutable_scene() = testing::small_scene();
  mutate(*request.mutable_scene());
  return create(stub, request);
}

grpc::Status compute_modes_status(v1::ModalFold::Stub& stub, v1::ComputeModesRequest request) {
  auto ctx = context();
  return read_all(*stub.ComputeModes(ctx.get(), request)).status;
}

grpc::Status mode(v1::ModalFold::Stub& stub, v1::GetModeRequest request) {
  auto ctx = context();
  return read_all(*stub.GetMode(ctx.get(), request)).status;
}

grpc::Status extrapolate(v1::ModalFold::Stub& stub, const std::string& id,
                         std::function<void(v1::ExtrapolateRequest&)> mutate) {
  v1::ExtrapolateRequest request = testing::extrapolate_request(id);
  mutate(request);
  auto ctx = context();
  return read_all(*stub.Extrapolate(ctx.get(), request)).status;
}

grpc::Status design(v1::ModalFold::Stub& stub, const std::string& id,
                    std::function<void(v1::DesignSpec&)> mutate) {
  v1::StartDesignJobRequest request;
  request.set_session_id(id);
  v1::DesignSpec& spec = *request.mutable_spec();
  spec.add_modes(6);
  v1::SphereTarget* sphere = spec.mutable_objective()->mutable_sphere();
  for (int a = 0; a < 3; ++a) sphere->add_center(0);
  sphere->set_radius(0.1);
  mutate(spec);
  v1::Job job;
  return stub.StartDesignJob(context().get(), request, &job);
}

const double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr auto INVALID = grpc::StatusCode::INVALID_ARGUMENT;
constexpr auto NOT_FOUND = grpc::StatusCode::NOT_FOUND;
const std::string kUnknownId = "0123456789abcdef0123456789abcdef";

std::vector<Row> rows() {
  using Stub = v1::ModalFold::Stub;
  using Id = const std::string&;
  return {
      // ---- sessions ----
      {"no scene", [](Stub& s, Id) { return create(s, {}); }, INVALID, "scene: must be given"},
      {"scene rule",
       [](Stub& s, Id) {
         return create_with([](v1::Scene& c) { c.mutable_mesh()->mutable_rectangle()->set_nx(0); },
                            s);
       },
       INVALID, "mesh.rectangle.nx: must be >= 1, got 0"},
      {"material rule",
       [](Stub& s, Id) {
         return create_with(
             [](v1::Scene& c) {
               auto* m = c.mutable_material()->mutable_isotropic();
               m->set_youngs_modulus(4e6);
               m->set_poisson_ratio(0.7);
               m->set_thickness(1e-3);
               m->set_density(500);
             },
             s);
       },
       INVALID, "material.isotropic.poisson_ratio: must satisfy -1 < nu < 0.5, got 0.7"},
      {"pin rule",
       [](Stub& s, Id) {
         return create_with([](v1::Scene& c) { c.mutable_boundary()->add_pins()->set_vertex(900); },
                            s);
       },
       INVALID, "boundary.pins[0].vertex: 900 out of range (49 vertices)"},
      {"contact d-hat beyond half an edge",
       [](Stub& s, Id) {
         return create_with([](v1::Scene& c) { c.mutable_contact()->set_activation_distance(1.0); },
                            s);
       },
       INVALID, "contact.activation_distance: must be below 0.5 x the mean edge length"},
      {"mesh path refused",
       [](Stub& s, Id) {
         return create_with([](v1::Scene& c) { c.mutable_mesh()->set_path("/etc/passwd"); }, s);
       },
       INVALID, "mesh.path: this server does not read mesh files"},
      {"vertex limit",
       [](Stub& s, Id) {
         return create_with(
             [](v1::Scene& c) {
               c.mutable_mesh()->mutable_rectangle()->set_nx(100);
               c.mutable_mesh()->mutable_rectangle()->set_ny(100);
             },
             s);
       },
       INVALID, "mesh.rectangle: 10201 vertices exceed the limit of 5000"},
      {"get empty id",
       [](Stub& s, Id) {
         v1::Session o;
         return s.GetSession(context().get(), {}, &o);
       },
       INVALID, "session_id: must not be empty"},
      {"get unknown id",
       [](Stub& s, Id) {
         v1::GetSessionRequest r;
         r.set_session_id(kUnknownId);
         v1::Session o;
         return s.GetSession(context().get(), r, &o);
       },
       NOT_FOUND, "session_id: no session \"" + kUnknownId + "\""},
      {"list page size",
       [](Stub& s, Id) {
         v1::ListSessionsRequest r;
         r.set_page_size(-1);
         v1::ListSessionsResponse o;
         return s.ListSessions(context().get(), r, &o);
       },
       INVALID, "page_size: must be in [0, 1000] (0 = 50), got -1"},
      {"delete empty id",
       [](Stub& s, Id) {
         v1::DeleteSessionResponse o;
         return s.DeleteSession(context().get(), {}, &o);
       },
       INVALID, "session_id: must not be empty"},
      // ---- modes ----
      {"count zero",
       [](Stub& s, Id id) {
         v1::ComputeModesRequest r;
         r.set_session_id(id);
         return compute_modes_status(s, r);
       },
       INVALID, "count: must be in [1, 146] (147 free degrees of freedom), got 0"},
      {"count too big",
       [](Stub& s, Id id) {
         v1::ComputeModesRequest r;
         r.set_session_id(id);
         r.set_count(1000);
         return compute_modes_status(s, r);
       },
       INVALID, "count: must be in [1, 146] (147 free degrees of freedom), got 1000"},
      {"modes mass",
       [](Stub& s, Id id) {
         v1::ComputeModesRequest r;
         r.set_session_id(id);
         r.set_count(5);
         r.set_mass(static_cast<v1::MassModel>(9));
         return compute_modes_status(s, r);
       },
       INVALID, "mass: unknown value 9"},
      {"modes solver",
       [](Stub& s, Id id) {
         v1::ComputeModesRequest r;
         r.set_session_id(id);
         r.set_count(5);
         r.mutable_solver()->set_eigen_tolerance(-1);
         return compute_modes_status(s, r);
       },
       INVALID, "solver.eigen_tolerance: must be in [0, 1) (0 = preset), got -1"},
      {"modes unknown session",
       [](Stub& s, Id) {
         v1::ComputeModesRequest r;
         r.set_session_id(kUnknownId);
         r.set_count(5);
         return compute_modes_status(s, r);
       },
       NOT_FOUND, "no session"},
      {"get mode index",
       [](Stub& s, Id id) {
         v1::GetModeRequest r;
         r.set_session_id(id);
         r.set_mode(500);
         return mode(s, r);
       },
       INVALID, "mode: 500 out of range: modes 0 to 145 (147 free degrees of freedom)"},
      {"get mode not computed",
       [](Stub& s, Id id) {
         v1::GetModeRequest r;
         r.set_session_id(id);
         r.set_mode(30);
         return mode(s, r);
       },
       grpc::StatusCode::FAILED_PRECONDITION,
       "mode: 30 not computed (20 cached for mass model lumped); call ComputeModes with count >= "
       "31"},
      {"get mode other mass",
       [](Stub& s, Id id) {
         v1::GetModeRequest r;
         r.set_session_id(id);
         r.set_mode(3);
         r.set_mass(v1::MASS_MODEL_NONE);
         return mode(s, r);
       },
       grpc::StatusCode::FAILED_PRECONDITION,
       "mode: 3 not computed (0 cached for mass model none)"},
      {"get mode chunk",
       [](Stub& s, Id id) {
         v1::GetModeRequest r;
         r.set_session_id(id);
         r.set_chunk_values(-1);
         return mode(s, r);
       },
       INVALID, "chunk_values: must be in [0, 4194304] (0 = 65536), got -1"},
      {"get mode precision",
       [](Stub& s, Id id) {
         v1::GetModeRequest r;
         r.set_session_id(id);
         r.set_precision(static_cast<v1::Precision>(5));
         return mode(s, r);
       },
       INVALID, "precision: unknown value 5"},
      {"get mode space",
       [](Stub& s, Id id) {
         v1::GetModeRequest r;
         r.set_session_id(id);
         r.set_space(static_cast<v1::ModeSpace>(4));
         return mode(s, r);
       },
       INVALID, "space: unknown value 4"},
      // ---- extrapolation ----
      {"no modes",
       [](Stub& s, Id id) { return extrapolate(s, id, [](auto& r) { r.clear_modes(); }); }, INVALID,
       "modes: must list at least one mode"},
      {"mode out of range",
       [](Stub& s, Id id) {
         return extrapolate(s, id, [](auto& r) { r.add_modes()->set_mode(500); });
       },
       INVALID, "modes[1].mode: 500 out of range: modes 0 to 145 (147 free degrees of freedom)"},
      {"mode twice",
       [](Stub& s, Id id) {
         return extrapolate(s, id, [](auto& r) { r.add_modes()->set_mode(6); });
       },
       INVALID, "modes[1].mode: 6 listed twice"},
      {"weight",
       [](Stub& s, Id id) {
         return extrapolate(s, id, [](auto& r) { r.mutable_modes(0)->set_weight(kNan); });
       },
       INVALID, "modes[0].weight: must be finite, got nan"},
      {"rigid mode (core)",
       [](Stub& s, Id id) {
         return extrapolate(s, id, [](auto& r) { r.mutable_modes(0)->set_mode(2); });
       },
       INVALID, "is a rigid mode"},
      {"method",
       [](Stub& s, Id id) {
         return extrapolate(s, id,
                            [](auto& r) { r.set_method(static_cast<v1::ExtrapolationMethod>(9)); });
       },
       INVALID, "method: unknown value 9"},
      {"coefficient",
       [](Stub& s, Id id) {
         return extrapolate(s, id, [](auto& r) { r.mutable_schedule()->set_max_coefficient(0); });
       },
       INVALID, "schedule.max_coefficient: must be finite and non-zero, got 0"},
      {"fold angle",
       [](Stub& s, Id id) {
         return extrapolate(
             s, id, [](auto& r) { r.mutable_schedule()->set_max_linearised_fold_angle_deg(400); });
       },
       INVALID, "schedule.max_linearised_fold_angle_deg: must be in (0, 360), got 400"},
      {"measured fold angle",
       [](Stub& s, Id id) {
         return extrapolate(s, id,
                            [](auto& r) { r.mutable_schedule()->set_max_fold_angle_deg(180); });
       },
       INVALID,
       "schedule.max_fold_angle_deg: must be in (0, 180) (a measured fold angle), got 180"},
      {"fold angle tolerance",
       [](Stub& s, Id id) {
         return extrapolate(
             s, id, [](auto& r) { r.mutable_schedule()->set_fold_angle_tolerance_deg(-1); });
       },
       INVALID, "schedule.fold_angle_tolerance_deg: must be finite and >= 0 (0 = 0.5), got -1"},
      {"steps",
       [](Stub& s, Id id) {
         return extrapolate(s, id, [](auto& r) { r.mutable_schedule()->set_steps(-1); });
       },
       INVALID, "schedule.steps: must be in [0, 10000] (0 = preset), got -1"},
      {"positions every",
       [](Stub& s, Id id) {
         return extrapolate(s, id, [](auto& r) { r.set_positions_every(-2); });
       },
       INVALID, "positions_every: must be >= 0 (0 = never), got -2"},
      {"positions precision",
       [](Stub& s, Id id) {
         return extrapolate(
             s, id, [](auto& r) { r.set_positions_precision(static_cast<v1::Precision>(3)); });
       },
       INVALID, "positions_precision: unknown value 3"},
      {"extrapolate solver",
       [](Stub& s, Id id) {
         return extrapolate(s, id,
                            [](auto& r) { r.mutable_solver()->set_newton_max_iterations(-1); });
       },
       INVALID, "solver.newton_max_iterations: must be in [0, 100000] (0 = preset), got -1"},
      // ---- design jobs ----
      {"design no modes",
       [](Stub& s, Id id) { return design(s, id, [](auto& d) { d.clear_modes(); }); }, INVALID,
       "spec.modes: must list at least one mode"},
      {"design mode range",
       [](Stub& s, Id id) { return design(s, id, [](auto& d) { d.add_modes(500); }); }, INVALID,
       "spec.modes[1]: 500 out of range: modes 0 to 145 (147 free degrees of freedom)"},
      {"design no objective",
       [](Stub& s, Id id) { return design(s, id, [](auto& d) { d.clear_objective(); }); }, INVALID,
       "spec.objective: set at least one of sphere, box or target_mesh"},
      {"design sphere radius",
       [](Stub& s, Id id) {
         return design(s, id,
                       [](auto& d) { d.mutable_objective()->mutable_sphere()->set_radius(0); });
       },
       INVALID, "spec.objective.sphere.radius: must be > 0 [m], got 0"},
      {"design sphere center",
       [](Stub& s, Id id) {
         return design(s, id, [](auto& d) {
           d.mutable_objective()->mutable_sphere()->mutable_center()->RemoveLast();
         });
       },
       INVALID, "spec.objective.sphere.center: must have 3 numbers, got 2"},
      {"design box",
       [](Stub& s, Id id) {
         return design(s, id, [](auto& d) {
           auto* box = d.mutable_objective()->mutable_box();
           for (double v : {0., 0., 0.}) box->add_min(v);
           for (double v : {1., 0., 1.}) box->add_max(v);
         });
       },
       INVALID, "spec.objective.box.max[1]: must exceed box.min[1] = 0, got 0"},
      {"design target mesh",
       [](Stub& s, Id id) {
         return design(
             s, id, [](auto& d) { d.mutable_objective()->mutable_target_mesh()->add_vertices(1); });
       },
       INVALID,
       "spec.objective.target_mesh.vertices: must have 147 numbers (3 per session vertex), got 1"},
      {"design weight",
       [](Stub& s, Id id) {
         return design(s, id, [](auto& d) { d.mutable_objective()->set_sphere_weight(-1); });
       },
       INVALID, "spec.objective.sphere_weight: must be >= 0 (0 = 1), got -1"},
      {"design iterations",
       [](Stub& s, Id id) { return design(s, id, [](auto& d) { d.set_max_iterations(-5); }); },
       INVALID, "spec.max_iterations: must be in [0, 100000] (0 = 100), got -5"},
      {"design initial coefficients",
       [](Stub& s, Id id) {
         return design(s, id, [](auto& d) {
           d.add_initial_coefficients(1);
           d.add_initial_coefficients(2);
         });
       },
       INVALID, "spec.initial_coefficients: must be empty or have one value per mode (1), got 2"},
      {"design solver",
       [](Stub& s, Id id) {
         return design(s, id, [](auto& d) { d.mutable_solver()->set_threads(-1); });
       },
       INVALID, "spec.solver.threads: must be in [0, 1024] (0 = preset), got -1"},
      {"design unknown session", [](Stub& s, Id) { return design(s, kUnknownId, [](auto&) {}); },
       NOT_FOUND, "no session"},
      // ---- jobs ----
      {"get job empty",
       [](Stub& s, Id) {
         v1::Job o;
         return s.GetJob(context().get(), {}, &o);
       },
       INVALID, "job_id: must not be empty"},
      {"get job unknown",
       [](Stub& s, Id) {
         v1::GetJobRequest r;
         r.set_job_id(kUnknownId);
         v1::Job o;
         return s.GetJob(context().get(), r, &o);
       },
       NOT_FOUND, "job_id: no job"},
      {"cancel job unknown",
       [](Stub& s, Id) {
         v1::CancelJobRequest r;
         r.set_job_id(kUnknownId);
         v1::Job o;
         return s.CancelJob(context().get(), r, &o);
       },
       NOT_FOUND, "job_id: no job"},
      {"watch job unknown",
       [](Stub& s, Id) {
         v1::WatchJobRequest r;
         r.set_job_id(kUnknownId);
         auto ctx = context();
         return read_all(*s.WatchJob(ctx.get(), r)).status;
       },
       NOT_FOUND, "job_id: no job"},
      {"list jobs page size",
       [](Stub& s, Id) {
         v1::ListJobsRequest r;
         r.set_page_size(5000);
         v1::ListJobsResponse o;
         return s.ListJobs(context().get(), r, &o);
       },
       INVALID, "page_size: must be in [0, 1000] (0 = 50), got 5000"},
  };
}

TEST(ServiceValidation, EveryRuleGivesItsCodeAndMessage) {
  auto server = testing::TestServer::start();
  ASSERT_NE(server, nullptr);
  auto stub = server->stub();
  const v1::Session session = testing::create_session(*stub);
  ASSERT_TRUE(testing::compute_modes(*stub, session.id(), 20).status.ok());
  for (const Row& row : rows()) {
    const grpc::Status status = row.call(*stub, session.id());
    EXPECT_EQ(status.error_code(), row.code) << row.name << ": " << status.error_message();
    EXPECT_NE(status.error_message().find(row.message), std::string::npos)
        << row.name << ": got \"" << status.error_message() << "\"";
  }
}

TEST(ServiceValidation, WireIdsReachLogsAndMessagesEscapedAndCut) {
  // Every log line of the server, as written.
  auto lines = std::make_shared<std::ostringstream>();
  auto sink = std::make_shared<spdlog::sinks::ostream_sink_mt>(*lines);
  spdlog::default_logger()->sinks().push_back(sink);
  const ServerOptions options = testing::test_options();  // sets the level to warn
  const auto previous_level = spdlog::get_level();
  spdlog::set_level(spdlog::level::info);  // every call's line
  {
    auto server = testing::TestServer::start(options);
    ASSERT_NE(server, nullptr);
    auto stub = server->stub();
    // A forged log line and a terminal escape, then 64 KiB of padding.
    const std::string hostile =
        "abc\n[2026-01-01 00:00:00.000] [error] forged\x1b[31m" + std::string(64 << 10, 'x');
    v1::GetSessionRequest request;
    request.set_session_id(hostile);
    v1::Session out;
    const grpc::Status status = stub->GetSession(context().get(), request, &out);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::NOT_FOUND);
    EXPECT_EQ(status.error_message().find('\n'), std::string::npos) << status.error_message();
    EXPECT_EQ(status.error_message().find('\x1b'), std::string::npos) << status.error_message();
    EXPECT_LT(status.error_message().size(), 1024u);
  }
  spdlog::default_logger()->sinks().pop_back();
  spdlog::set_level(previous_level);
  const std::string logged = lines->str();
  const auto at = logged.find("rpc GetSession");
  ASSERT_NE(at, std::string::npos) << logged;
  const std::string line = logged.substr(at, logged.find('\n', at) - at);
  EXPECT_NE(line.find("abc\\n[2026"), std::string::npos) << line;  // the newline shown as \n
  EXPECT_NE(line.find("\\x1b"), std::string::npos) << line;
  EXPECT_LT(line.size(), 1024u) << "the id was not cut";
  EXPECT_EQ(logged.find("forged\x1b"), std::string::npos);
  // No line starts with the forged prefix.
  EXPECT_EQ(logged.find("\n[2026-01-01 00:00:00.000] [error] forged"), std::string::npos);
}

}  // namespace
}  // namespace modalfold::server
