#include "server/modalfold_server.h"

#include <fmt/format.h>
#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/generic/async_generic_service.h>
#include <grpcpp/health_check_service_interface.h>
#include <grpcpp/impl/server_builder_option.h>
#include <grpcpp/impl/server_builder_plugin.h>
#include <grpcpp/security/server_credentials.h>
#include <grpcpp/server_builder.h>
#include <spdlog/spdlog.h>

#include <thread>

#include "server/admission.h"
#include "server/auth.h"
#include "server/durable_file.h"
#include "server/grpc_limits.h"
#include "server/job_runner.h"
#include "server/listen_policy.h"
#include "server/memory_budget.h"
#include "server/modalfold_service.h"
#include "server/plaintext_credentials.h"
#include "server/session_store.h"
#include "server/stream_watchdog.h"
#include "server/tenants.h"
#include "server/worker_pool.h"

namespace modalfold::server {
namespace {

constexpr const char* kServiceName = "modalfold.v1.ModalFold";
/// After the drain: time for cancelled calls to notice (one Newton iteration) and end.
constexpr std::chrono::seconds kCancelledCallsGrace{1};
/// How often the drain looks whether calls are still in flight.
constexpr std::chrono::milliseconds kDrainPollInterval{10};
/// The listening port's credentials. With tokens, every transport checks them on a call's
/// metadata before its message is read (auth.h): TLS through gRPC's auth processor, plaintext
/// (loopback, unix sockets, --insecure) through TokenCheckedPlaintextCredentials.
StatusOr<std::shared_ptr<grpc::ServerCredentials>> credentials(
    const ServerOptions& options, const std::shared_ptr<const TokenAuthenticator>& auth) {
  if (options.tls_cert_file.empty()) {
    if (!auth->enabled()) return grpc::InsecureServerCredentials();
    return std::shared_ptr<grpc::ServerCredentials>(
        std::make_shared<TokenCheckedPlaintextCredentials>(auth));
  }
  auto cert = read_whole_file(options.tls_cert_file);
  if (!cert.ok())
    return not_found(fmt::format("--tls-cert: cannot read '{}'", options.tls_cert_file));
  auto key = read_whole_file(options.tls_key_file);
  if (!key.ok()) return not_found(fmt::format("--tls-key: cannot read '{}'", options.tls_key_file));
  grpc::SslServerCredentialsOptions ssl;
  ssl.pem_key_cert_pairs.push_back({*key, *cert});
  auto tls = grpc::SslServerCredentials(ssl);
  if (auth->enabled())
    tls->SetAuthMetadataProcessor(std::make_shared<TokenMetadataProcessor>(auth));
  return tls;
}

void set_health(grpc::Server* server, bool serving) {
  if (server == nullptr) return;
  if (auto* health = server->GetHealthCheckService()) {
    health->SetServingStatus("", serving);
    health->SetServingStatus(kServiceName, serving);
  }
}

/// Keeps builder plugins (server reflection, which every builder gets) off a server.
class NoPluginsOption final : public grpc::ServerBuilderOption {
 public:
  void UpdateArguments(grpc::ChannelArguments*) override {}
  void UpdatePlugins(std::vector<std::unique_ptr<grpc::ServerBuilderPlugin>>* plugins) override {
    plugins->clear();
  }
};

/// The health port: the default health service alone (no reflection, no ModalFold),
/// plaintext and without a token, and limits of its own a health check fits in but no large
/// body does (grpc_limits.h). The server has no port: a HealthPortGuard listens on
/// --health-listen and relays each connection to it, closing one whose requests outgrow the guard's
/// limits before gRPC buffers them. `unmatched` answers every other method UNIMPLEMENTED without
/// reading its message; gRPC also needs a service of the builder's own to poll for calls (the
/// health service is only added when the server starts).
std::unique_ptr<grpc::Server> start_health_server(grpc::CallbackGenericService& unmatched) {
  grpc::ServerBuilder builder;
  builder.SetOption(std::make_unique<NoPluginsOption>());
  builder.RegisterCallbackGenericService(&unmatched);
  apply_grpc_limits(health_port_limits(), builder);
  return builder.BuildAndStart();
}

Status check_service_options(const ServiceOptions& s) {
  if (s.workers < 1 || s.max_sessions < 1 || s.max_vertices < 3 || s.max_queued_jobs < 1 ||
      s.max_memory_bytes < 0 || s.max_receive_bytes < 1 || s.max_concurrent_streams < 1 ||
      s.max_rpc_threads < 1 || s.max_metadata_bytes < 0 || s.max_connection_idle.count() < 0 ||
      s.max_connection_age.count() < 0 || s.max_connection_age_grace.count() < 0) {
    return invalid_argument(
        "workers, max_sessions, max_queued_jobs, max_receive_bytes, max_concurrent_streams and "
        "max_rpc_threads must be >= 1, max_vertices >= 3, max_memory_bytes, max_metadata_bytes "
        "and the connection times >= 0");
  }
  return Status::ok_status();
}

SessionStoreOptions session_store_options(const ServiceOptions& s, const TokenAuthenticator& auth) {
  SessionStoreOptions store;
  store.data_dir = s.data_dir;
  store.max_sessions = s.max_sessions;
  store.max_vertices = s.max_vertices;
  store.max_sessions_per_tenant = s.max_sessions_per_tenant;
  store.own_session_caps = own_caps(auth.tenants(), &TenantQuotaOverrides::sessions);
  store.ttl = s.session_ttl;
  store.allow_mesh_paths = s.allow_mesh_paths;
  store.mesh_base_dir = s.mesh_base_dir;
  return store;
}

JobRunnerOptions job_runner_options(const ServiceOptions& s, const TokenAuthenticator& auth) {
  JobRunnerOptions jobs;
  jobs.data_dir = s.data_dir;
  jobs.job_ttl = s.job_ttl;
  jobs.max_jobs_per_tenant = s.max_jobs_per_tenant;
  jobs.max_active_jobs_per_tenant = s.max_queued_jobs_per_tenant;
  jobs.own_active_jobs_caps = own_caps(auth.tenants(), &TenantQuotaOverrides::queued_jobs);
  jobs.max_duration = s.limits.max_job_duration;
  return jobs;
}

/// The start lines about tenants: how many, the memory share, the quotas of their own.
void log_tenants(const std::vector<TenantToken>& tenants, const MemoryBudget& budget) {
  if (tenants.size() > 1) spdlog::info("modalfoldd: {} tenants", tenants.size());
  if (budget.tenant_share() < budget.total()) {
    spdlog::info("modalfoldd: each tenant's computations may reserve {} of the memory budget",
                 format_bytes(budget.tenant_share()));
  }
  for (const TenantToken& tenant : tenants) {
    const TenantQuotaOverrides& own = tenant.quotas;
    if (!own.any()) continue;
    const auto cap = [](const std::optional<int>& n) {
      return n ? std::to_string(*n) : std::string("-");
    };
    spdlog::info(
        "modalfoldd: tenant {} has quotas of its own: sessions {}, queued jobs {}, "
        "computations {}, memory share {}",
        tenant.tenant, cap(own.sessions), cap(own.queued_jobs), cap(own.computations),
        own.memory_share ? format_bytes(budget.share_of(tenant.tenant)) : std::string("-"));
  }
}

/// What the daemon says when it has started: its ports, transport, workers, data dir and
/// budget, every --listen warning and each tenant's share (health_port: null without a health
/// port; its port is 0 on a unix socket).
void log_start(const ServerOptions& options, int port, const HealthPortGuard* health_port,
               const std::vector<TenantToken>& tenants, const MemoryBudget& budget,
               int threads_per_job) {
  const ServiceOptions& s = options.service;
  if (health_port != nullptr) {
    spdlog::info("modalfoldd: health alone on {} (health port {}; plaintext, no token)",
                 options.health_listen, health_port->port());
  }
  for (const std::string& warning : listen_warnings(options)) spdlog::warn("{}", warning);
  log_tenants(tenants, budget);
  spdlog::info(
      "modalfoldd serving on {} (port {}, {}, {} workers, data dir {}, memory budget {}, "
      "{} threads per job)",
      options.listen.empty() ? "in-process only" : options.listen, port,
      options.tls_cert_file.empty() ? "plaintext" : "TLS", s.workers,
      s.data_dir.empty() ? "none" : s.data_dir, format_bytes(budget.total()), threads_per_job);
}

}  // namespace

StatusOr<std::unique_ptr<ModalFoldServer>> ModalFoldServer::BuildAndStart(
    const ServerOptions& options) {
  const ServiceOptions& s = options.service;
  MODALFOLD_RETURN_IF_ERROR(check_service_options(s));
  std::unique_ptr<ModalFoldServer> self(new ModalFoldServer());
  self->options_ = options;

  MODALFOLD_RETURN_IF_ERROR(check_listen_policy(options));
  auto auth = TokenAuthenticator::from_files(s.auth_token_file, s.auth_tokens_file);
  if (!auth.ok()) return auth.status();
  auto creds = credentials(options, std::make_shared<const TokenAuthenticator>(*auth));
  if (!creds.ok()) return creds.status();

  const std::int64_t budget = s.max_memory_bytes > 0 ? s.max_memory_bytes : default_memory_budget();
  const std::int64_t tenant_share =
      s.tenant_memory_share_bytes > 0
          ? s.tenant_memory_share_bytes
          : static_cast<std::int64_t>(s.tenant_memory_share_fraction * static_cast<double>(budget));
  self->budget_ = std::make_unique<MemoryBudget>(budget, tenant_share,
                                                 own_memory_shares(auth->tenants(), budget));
  self->admission_ = std::make_unique<Admission>(s.limits, *self->budget_);
  self->watchdog_ = std::make_unique<StreamWatchdog>(s.stream_idle_timeout);

  auto sessions = SessionStore::open(session_store_options(s, *auth));
  if (!sessions.ok()) return sessions.status();
  self->sessions_ = std::move(sessions).value();
  self->pool_ = std::make_unique<WorkerPool>(s.workers, s.max_queued_jobs);
  auto jobs = JobRunner::open(*self->pool_, job_runner_options(s, *auth));
  if (!jobs.ok()) return jobs.status();
  self->jobs_ = std::move(jobs).value();
  const std::vector<TenantToken> tenants = auth->tenants();
  self->service_ = std::make_unique<ModalFoldService>(
      *self->sessions_, *self->jobs_, *self->pool_, std::move(auth).value(), *self->admission_,
      *self->watchdog_, s.max_computations_per_tenant);

  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  builder.SetMaxSendMessageSize(s.max_message_bytes);
  apply_grpc_limits(main_port_limits(s, self->budget_->total()), builder);
  builder.RegisterService(self->service_.get());
  if (!options.listen.empty()) builder.AddListeningPort(options.listen, *creds, &self->port_);
  self->server_ = builder.BuildAndStart();
  // Why the health port is not listening, in the guard's words (which name the address and
  // the socket call that failed) where it got that far.
  std::string health_failure = fmt::format("cannot listen on \"{}\"", options.health_listen);
  if (!options.health_listen.empty()) {
    self->health_unmatched_ = std::make_unique<grpc::CallbackGenericService>();
    self->health_server_ = start_health_server(*self->health_unmatched_);
    if (self->health_server_) {
      auto guard = HealthPortGuard::start(options.health_listen, *self->health_server_,
                                          health_guard_limits());
      if (guard.ok()) {
        self->health_guard_ = std::move(guard).value();
      } else {
        health_failure = guard.status().message();
      }
    }
  }
  const bool listening = self->server_ && (options.listen.empty() || self->port_ != 0);
  const bool health_listening = options.health_listen.empty() || self->health_guard_;
  if (!listening || !health_listening) {
    self->server_.reset();
    self->health_guard_.reset();  // before the server it hands connections to
    self->health_server_.reset();
    self->jobs_->cancel_all("the server failed to start");
    self->pool_->stop();
    return !listening
               ? invalid_argument(fmt::format("--listen: cannot listen on \"{}\"", options.listen))
               : invalid_argument("--health-listen: " + health_failure);
  }
  set_health(self->server_.get(), true);
  set_health(self->health_server_.get(), true);
  log_start(options, self->port_, self->health_guard_.get(), tenants, *self->budget_,
            self->admission_->limits().max_threads_per_job);
  return self;
}

ModalFoldServer::~ModalFoldServer() { shutdown(); }

std::shared_ptr<grpc::Channel> ModalFoldServer::in_process_channel() {
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(options_.service.max_message_bytes);
  args.SetMaxSendMessageSize(options_.service.max_message_bytes);
  return server_->InProcessChannel(args);
}

void ModalFoldServer::begin_drain() {
  std::lock_guard lock(drain_mutex_);
  if (draining_ || !server_) return;
  draining_ = true;
  spdlog::info("modalfoldd shutting down: draining {} calls in flight for up to {} ms",
               service_->calls_in_flight(), options_.service.shutdown_grace.count());
  set_health(server_.get(), false);
  set_health(health_server_.get(), false);
  service_->refuse_new_calls();
}

void ModalFoldServer::shutdown() {
  std::lock_guard lock(shutdown_mutex_);
  if (shut_down_ || !server_) return;
  shut_down_ = true;
  begin_drain();
  const auto drain_end = std::chrono::steady_clock::now() + options_.service.shutdown_grace;
  while (service_->calls_in_flight() > 0 && std::chrono::steady_clock::now() < drain_end) {
    std::this_thread::sleep_for(kDrainPollInterval);
  }
  if (const int left = service_->calls_in_flight(); left > 0) {
    spdlog::warn("modalfoldd: cancelling {} calls still in flight after the drain", left);
  }
  service_->cancel_computations();
  jobs_->cancel_all("the server shut down");
  server_->Shutdown(std::chrono::system_clock::now() + kCancelledCallsGrace);
  server_->Wait();
  if (health_server_) {
    if (health_guard_) health_guard_->stop();  // no connection reaches a server shutting down
    health_server_->Shutdown(std::chrono::system_clock::now());
    health_server_->Wait();
  }
  pool_->stop();
  sessions_->flush();
  spdlog::info("modalfoldd stopped");
}

int ModalFoldServer::running_computations() const { return service_->running_computations(); }

int ModalFoldServer::calls_in_flight() const { return service_->calls_in_flight(); }

}  // namespace modalfold::server
