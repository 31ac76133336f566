#include "client/client.h"

#include <grpcpp/create_channel.h>
#include <grpcpp/grpcpp.h>
#include <grpcpp/security/credentials.h>

#include <algorithm>
#include <cctype>
#include <fstream>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <thread>
#include <utility>

#include "client/array_chunks.h"
#include "client/rpc_status.h"
#include "client/session_metadata.h"
#include "client/wire_convert.h"
#include "core/common/enum_table.h"
#include "grpc/health/v1/health.grpc.pb.h"
#include "modalfold/v1/service.grpc.pb.h"
#include "server/ids.h"

namespace modalfold {
namespace {

StatusOr<std::string> read_text_file(const std::string& path, const char* what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return not_found(std::string(what) + " '" + path + "': cannot open");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) return not_found(std::string(what) + " '" + path + "': read error");
  return text.str();
}

std::string trim(std::string text) {
  const auto not_space = [](unsigned char c) { return !std::isspace(c); };
  text.erase(text.begin(), std::find_if(text.begin(), text.end(), not_space));
  text.erase(std::find_if(text.rbegin(), text.rend(), not_space).base(), text.end());
  return text;
}

/// A listing follows next_page_token only while the server makes progress: every page
/// holds records and names a token not seen before, and there are at most kMaxListPages of
/// them (the server pages by up to 1000), so a server that pages forever cannot keep a
/// listing going, nor grow it without bound.
constexpr int kMaxListPages = 10000;

/// The largest message a remote client takes: a Step or a DesignResult holding the largest
/// array it accepts as float64, plus room for the rest of the message.
constexpr std::int64_t kMessageSlackBytes = 1 << 20;
constexpr int kMaxReceiveBytes = static_cast<int>(
    kMaxArrayValues * static_cast<std::int64_t>(sizeof(double)) + kMessageSlackBytes);

class PageGuard {
 public:
  explicit PageGuard(std::string call) : call_(std::move(call)) {}
  Status next(int records, const std::string& token) {
    if (token.empty()) return Status::ok_status();
    if (records == 0) return broken("an empty page with a next_page_token");
    if (!tokens_.insert(token).second) return broken("a next_page_token it sent before");
    if (static_cast<int>(tokens_.size()) >= kMaxListPages) {
      return broken("more than " + std::to_string(kMaxListPages) + " pages");
    }
    return Status::ok_status();
  }

 private:
  Status broken(const std::string& what) const {
    return internal_error(call_ + ": the server sent " + what + "; stopped listing");
  }
  std::string call_;
  std::set<std::string> tokens_;
};

}  // namespace

const char* health_status_name(HealthStatus status) {
  static constexpr TableRow<HealthStatus, const char*> kNames[] = {
      {HealthStatus::kUnknown, "UNKNOWN"},
      {HealthStatus::kServing, "SERVING"},
      {HealthStatus::kNotServing, "NOT_SERVING"},
      {HealthStatus::kServiceUnknown, "SERVICE_UNKNOWN"}};
  return lookup_or(kNames, status, "UNKNOWN");
}

struct Client::Impl {
  std::string target;
  std::shared_ptr<void> owner;  // what the channel needs alive (an in-process server)
  bool in_process = false;
  std::shared_ptr<grpc::Channel> channel;
  std::unique_ptr<v1::ModalFold::Stub> stub;
  std::unique_ptr<grpc::health::v1::Health::Stub> health_stub;
  std::string bearer_token;
  CallDeadlines deadlines;
  RetryPolicy retry;

  /// session id -> routing key, learnt from every Session the server returns; job id ->
  /// session id, from every Job, so job calls reach the replica that runs the job. Both fall
  /// back to what the ids themselves say (ids.h: a session id is its own routing key, a job id
  /// starts with its session's id), so a fresh process routes ids it has never seen.
  std::mutex routing_mutex;
  std::map<std::string, std::string> routing_keys;
  std::map<std::string, std::string> job_sessions;

  enum class CallKind { kUnary, kStream };

  void remember(const v1::Session& session) {
    if (session.routing_key().empty()) return;
    std::lock_guard lock(routing_mutex);
    routing_keys[session.id()] = session.routing_key();
  }
  void remember(const v1::Job& job) {
    if (job.id().empty() || job.session_id().empty()) return;
    std::lock_guard lock(routing_mutex);
    job_sessions[job.id()] = job.session_id();
  }
  /// The session a job belongs to ("" if neither known nor readable from the id).
  std::string session_of_job(const std::string& job_id) {
    std::lock_guard lock(routing_mutex);
    auto found = job_sessions.find(job_id);
    return found == job_sessions.end() ? std::string(server::session_of_job_id(job_id))
                                       : found->second;
  }
  void forget(const std::string& session_id) {
    std::lock_guard lock(routing_mutex);
    routing_keys.erase(session_id);
  }
  std::string routing_key(const std::string& session_id) {
    std::lock_guard lock(routing_mutex);
    auto found = routing_keys.find(session_id);
    return found == routing_keys.end() ? session_id : found->second;
  }

  /// A fresh context per attempt: deadline, bearer token, session routing metadata.
  void prepare(grpc::ClientContext& context, CallKind kind, const std::string& session_id) {
    const auto timeout = kind == CallKind::kUnary ? deadlines.unary : deadlines.stream;
    context.set_deadline(std::chrono::system_clock::now() + timeout);
    if (!bearer_token.empty()) context.AddMetadata("authorization", "Bearer " + bearer_token);
    if (!session_id.empty()) attach_session_metadata(context, routing_key(session_id));
  }

  std::chrono::milliseconds backoff(int attempt) const {
    double delay = static_cast<double>(retry.initial_backoff.count());
    for (int i = 1; i < attempt; ++i) delay *= retry.multiplier;
    delay = std::min(delay, static_cast<double>(retry.max_backoff.count()));
    return std::chrono::milliseconds(static_cast<long long>(delay));
  }

  /// Runs an idempotent unary call, retrying on UNAVAILABLE with exponential backoff.
  template <class Call>
  Status unary_with_retry(const std::string& session_id, Call&& call) {
    grpc::Status status;
    const int attempts = std::max(1, retry.max_attempts);
    for (int attempt = 1; attempt <= attempts; ++attempt) {
      grpc::ClientContext context;
      prepare(context, CallKind::kUnary, session_id);
      status = call(context);
      if (status.error_code() != grpc::StatusCode::UNAVAILABLE || attempt == attempts) break;
      std::this_thread::sleep_for(backoff(attempt));
    }
    return from_grpc_status(status, target);
  }

  /// A unary call that is not safe to repeat (it creates something): one attempt.
  template <class Call>
  Status unary_once(const std::string& session_id, Call&& call) {
    grpc::ClientContext context;
    prepare(context, CallKind::kUnary, session_id);
    return from_grpc_status(call(context), target);
  }

  /// Whether a unary call may be repeated after UNAVAILABLE (idempotent) or not (it creates).
  enum class Repeat { kIdempotent, kOnce };

  /// A unary call whose reply is a record the routing learns from (a Session or a Job):
  /// `method` is the stub's method, e.g. &v1::ModalFold::Stub::GetJob.
  template <class Reply, class Request, class Method>
  StatusOr<Reply> record_call(Repeat repeat, const std::string& session_id, const Request& request,
                              Method method) {
    Reply reply;
    const auto call = [&](grpc::ClientContext& context) {
      return (stub.get()->*method)(&context, request, &reply);
    };
    MODALFOLD_RETURN_IF_ERROR(repeat == Repeat::kIdempotent ? unary_with_retry(session_id, call)
                                                            : unary_once(session_id, call));
    remember(reply);
    return reply;
  }

  /// Every page of a List call, each item remembered for routing. `call(context, request,
  /// response)` fetches one page; `items(response)` is that page's repeated field.
  template <class Item, class Response, class Request, class Call, class Items>
  StatusOr<std::vector<Item>> all_pages(const std::string& rpc, const std::string& session_id,
                                        Request request, Call&& call, Items&& items) {
    std::vector<Item> all;
    PageGuard pages(rpc);
    do {
      Response response;
      MODALFOLD_RETURN_IF_ERROR(unary_with_retry(session_id, [&](grpc::ClientContext& context) {
        return call(context, request, response);
      }));
      auto& page = *items(response);
      for (Item& item : page) {
        remember(item);
        all.push_back(std::move(item));
      }
      MODALFOLD_RETURN_IF_ERROR(pages.next(page.size(), response.next_page_token()));
      request.set_page_token(response.next_page_token());
    } while (!request.page_token().empty());
    return all;
  }

  /// How a server stream ended: the call's status, and whether `on_event` stopped it.
  struct StreamEnd {
    grpc::Status status;
    bool stopped = false;
  };

  /// Reads one server stream to its end. `on_event` returning false stops it: the call is
  /// cancelled at once and no further event is read.
  template <class Event, class Open, class OnEvent>
  StreamEnd read_stream(const std::string& session_id, Open&& open, OnEvent&& on_event) {
    grpc::ClientContext context;
    prepare(context, CallKind::kStream, session_id);
    std::unique_ptr<grpc::ClientReader<Event>> reader = open(context);
    Event event;
    bool stopped = false;
    while (!stopped && reader->Read(&event)) {
      if (!on_event(event)) {
        stopped = true;
        context.TryCancel();
      }
    }
    return StreamEnd{reader->Finish(), stopped};
  }
};

Client::Client(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Client::Client(Client&&) noexcept = default;
Client& Client::operator=(Client&&) noexcept = default;
Client::~Client() = default;

StatusOr<Client> Client::connect_remote(const RemoteOptions& options) {
  if (options.address.empty()) return invalid_argument("server address is empty");
  auto impl = std::make_unique<Impl>();
  impl->target = options.address;
  impl->deadlines = options.deadlines;
  impl->retry = options.retry;

  std::shared_ptr<grpc::ChannelCredentials> credentials;
  if (options.tls_ca_file.empty()) {
    credentials = grpc::InsecureChannelCredentials();
  } else {
    StatusOr<std::string> roots = read_text_file(options.tls_ca_file, "TLS CA file");
    if (!roots.ok()) return roots.status();
    if (roots->empty())
      return invalid_argument("TLS CA file '" + options.tls_ca_file + "' is empty");
    grpc::SslCredentialsOptions ssl;
    ssl.pem_root_certs = *roots;
    credentials = grpc::SslCredentials(ssl);
  }
  if (!options.token_file.empty()) {
    StatusOr<std::string> token = read_text_file(options.token_file, "token file");
    if (!token.ok()) return token.status();
    impl->bearer_token = trim(*token);
    if (impl->bearer_token.empty()) {
      return invalid_argument("token file '" + options.token_file + "' is empty");
    }
  }

  grpc::ChannelArguments arguments;
  // Positions of big sheets exceed gRPC's 4 MB default; a server cannot make this client
  // buffer more than the largest real message needs (mode vectors come in chunks).
  arguments.SetMaxReceiveMessageSize(kMaxReceiveBytes);
  impl->channel = grpc::CreateCustomChannel(options.address, credentials, arguments);
  impl->stub = v1::ModalFold::NewStub(impl->channel);
  impl->health_stub = grpc::health::v1::Health::NewStub(impl->channel);
  return Client(std::move(impl));
}

StatusOr<Client> Client::over_channel(ChannelOptions options) {
  if (!options.channel) return invalid_argument("no channel to call over");
  auto impl = std::make_unique<Impl>();
  impl->target = std::move(options.target);
  impl->owner = std::move(options.owner);
  impl->in_process = options.in_process;
  impl->deadlines = options.deadlines;
  impl->retry = options.retry;
  impl->channel = std::move(options.channel);
  impl->stub = v1::ModalFold::NewStub(impl->channel);
  impl->health_stub = grpc::health::v1::Health::NewStub(impl->channel);
  return Client(std::move(impl));
}

const std::string& Client::target() const { return impl_->target; }
bool Client::is_embedded() const { return impl_->in_process; }

// ---- sessions ----

StatusOr<v1::Session> Client::create_session(const v1::Scene& scene) {
  v1::CreateSessionRequest request;
  *request.mutable_scene() = scene;
  // The id is chosen here and sent as the routing key, so a proxy hashing on that key places
  // the session on the replica that every later call of it reaches (server/ids.h).
  return impl_->record_call<v1::Session>(Impl::Repeat::kOnce, server::new_id(), request,
                                         &v1::ModalFold::Stub::CreateSession);
}

StatusOr<v1::Session> Client::get_session(const std::string& session_id) {
  v1::GetSessionRequest request;
  request.set_session_id(session_id);
  return impl_->record_call<v1::Session>(Impl::Repeat::kIdempotent, session_id, request,
                                         &v1::ModalFold::Stub::GetSession);
}

StatusOr<std::vector<v1::Session>> Client::list_sessions() {
  return impl_->all_pages<v1::Session, v1::ListSessionsResponse>(
      "ListSessions", "", v1::ListSessionsRequest{},
      [&](grpc::ClientContext& context, const v1::ListSessionsRequest& request,
          v1::ListSessionsResponse& response) {
        return impl_->stub->ListSessions(&context, request, &response);
      },
      [](v1::ListSessionsResponse& response) { return response.mutable_sessions(); });
}

Status Client::delete_session(const std::string& session_id) {
  v1::DeleteSessionRequest request;
  request.set_session_id(session_id);
  v1::DeleteSessionResponse response;
  // Not retried: a repeat after a lost reply would report NOT_FOUND for a delete that worked.
  Status status = impl_->unary_once(session_id, [&](grpc::ClientContext& context) {
    return impl_->stub->DeleteSession(&context, request, &response);
  });
  if (status.ok()) impl_->forget(session_id);
  return status;
}

// ---- modes ----

StatusOr<ModesResult> Client::compute_modes(const std::string& session_id, int count,
                                            v1::MassModel mass, const v1::SolverSettings& settings,
                                            const ModesProgressCallback& on_progress) {
  v1::ComputeModesRequest request;
  request.set_session_id(session_id);
  request.set_count(count);
  request.set_mass(mass);
  *request.mutable_solver() = settings;

  std::optional<ModesResult> result;
  const Impl::StreamEnd end = impl_->read_stream<v1::ComputeModesEvent>(
      session_id,
      [&](grpc::ClientContext& context) { return impl_->stub->ComputeModes(&context, request); },
      [&](const v1::ComputeModesEvent& event) {
        if (event.has_result()) {
          result = to_modes_result(event.result());
          return true;
        }
        return !on_progress || on_progress(ModesProgress{event.phase(), event.iterations()});
      });
  if (end.stopped) return cancelled("mode computation cancelled by the caller");
  MODALFOLD_RETURN_IF_ERROR(from_grpc_status(end.status, impl_->target));
  if (!result) return internal_error("ComputeModes ended without a result");
  return *result;
}

StatusOr<std::vector<double>> Client::get_mode(const std::string& session_id, int mode,
                                               v1::ModeSpace space, v1::MassModel mass) {
  v1::GetModeRequest request;
  request.set_session_id(session_id);
  request.set_mode(mode);
  request.set_space(space);
  request.set_mass(mass);
  request.set_precision(v1::PRECISION_DOUBLE);

  ArrayAssembly assembly;
  Status assembled;
  const Impl::StreamEnd end = impl_->read_stream<v1::ArrayChunk>(
      session_id,
      [&](grpc::ClientContext& context) { return impl_->stub->GetMode(&context, request); },
      [&](const v1::ArrayChunk& chunk) {
        assembled = assembly.add(chunk);
        return assembled.ok();  // a broken array: stop receiving it
      });
  MODALFOLD_RETURN_IF_ERROR(assembled);
  MODALFOLD_RETURN_IF_ERROR(from_grpc_status(end.status, impl_->target));
  return std::move(assembly).finish("mode " + std::to_string(mode));
}

// ---- extrapolation ----

StatusOr<ExtrapolationSummary> Client::extrapolate(
    const v1::ExtrapolateRequest& request, const StepCallback& on_step,
    const ExtrapolationProgressCallback& on_progress) {
  std::optional<ExtrapolationSummary> summary;
  const Impl::StreamEnd end = impl_->read_stream<v1::ExtrapolateEvent>(
      request.session_id(),
      [&](grpc::ClientContext& context) { return impl_->stub->Extrapolate(&context, request); },
      [&](const v1::ExtrapolateEvent& event) {
        switch (event.event_case()) {
          case v1::ExtrapolateEvent::kStep:
            return !on_step || on_step(event.step());
          case v1::ExtrapolateEvent::kProgress: {
            const v1::NewtonProgress& wire = event.progress();
            return !on_progress ||
                   on_progress(ExtrapolationProgress{wire.step(), wire.iteration(), wire.energy(),
                                                     wire.residual(), wire.coarse_level()});
          }
          case v1::ExtrapolateEvent::kSummary:
            summary = to_extrapolation_summary(event.summary());
            return true;
          case v1::ExtrapolateEvent::EVENT_NOT_SET:
            return true;
        }
        return true;
      });
  if (end.stopped) return cancelled("extrapolation cancelled by the caller");
  MODALFOLD_RETURN_IF_ERROR(from_grpc_status(end.status, impl_->target));
  if (!summary) return internal_error("Extrapolate ended without a summary");
  return *summary;
}

// ---- inverse design jobs ----

StatusOr<v1::Job> Client::start_design_job(const std::string& session_id,
                                           const v1::DesignSpec& spec) {
  v1::StartDesignJobRequest request;
  request.set_session_id(session_id);
  *request.mutable_spec() = spec;
  return impl_->record_call<v1::Job>(Impl::Repeat::kOnce, session_id, request,
                                     &v1::ModalFold::Stub::StartDesignJob);
}

StatusOr<v1::Job> Client::get_job(const std::string& job_id) {
  v1::GetJobRequest request;
  request.set_job_id(job_id);
  return impl_->record_call<v1::Job>(Impl::Repeat::kIdempotent, impl_->session_of_job(job_id),
                                     request, &v1::ModalFold::Stub::GetJob);
}

StatusOr<std::vector<v1::Job>> Client::list_jobs(const std::string& session_id) {
  v1::ListJobsRequest request;
  request.set_session_id(session_id);
  return impl_->all_pages<v1::Job, v1::ListJobsResponse>(
      "ListJobs", session_id, std::move(request),
      [&](grpc::ClientContext& context, const v1::ListJobsRequest& page_request,
          v1::ListJobsResponse& response) {
        return impl_->stub->ListJobs(&context, page_request, &response);
      },
      [](v1::ListJobsResponse& response) { return response.mutable_jobs(); });
}

StatusOr<v1::Job> Client::cancel_job(const std::string& job_id) {
  v1::CancelJobRequest request;
  request.set_job_id(job_id);
  // Idempotent: cancelling a cancelled (or finished) job returns it unchanged.
  return impl_->record_call<v1::Job>(Impl::Repeat::kIdempotent, impl_->session_of_job(job_id),
                                     request, &v1::ModalFold::Stub::CancelJob);
}

Status Client::delete_job(const std::string& job_id) {
  v1::DeleteJobRequest request;
  request.set_job_id(job_id);
  v1::DeleteJobResponse response;
  // Not retried: a retry after a lost reply would answer NOT_FOUND for a deleted job.
  return impl_->unary_once(impl_->session_of_job(job_id), [&](grpc::ClientContext& context) {
    return impl_->stub->DeleteJob(&context, request, &response);
  });
}

StatusOr<v1::Job> Client::watch_job(const std::string& job_id, const JobCallback& on_update) {
  v1::WatchJobRequest request;
  request.set_job_id(job_id);
  int failed_connections = 0;
  const int max_failures = std::max(1, impl_->retry.max_attempts);
  while (true) {
    grpc::ClientContext context;
    impl_->prepare(context, Impl::CallKind::kStream, impl_->session_of_job(job_id));
    std::unique_ptr<grpc::ClientReader<v1::Job>> reader = impl_->stub->WatchJob(&context, request);
    v1::Job job;
    std::optional<v1::Job> last;
    bool stopped_by_caller = false;
    while (reader->Read(&job)) {
      failed_connections = 0;  // the stream works: count failures afresh
      if (!stopped_by_caller && on_update && !on_update(job)) {
        stopped_by_caller = true;
        context.TryCancel();
      }
      last = job;
      if (job.done()) break;
    }
    if (last && last->done() && !stopped_by_caller) {
      context.TryCancel();  // the server ends the stream itself; do not wait for it
      reader->Finish();
      return *last;
    }
    const grpc::Status status = reader->Finish();
    if (stopped_by_caller) return cancelled("stopped watching job " + job_id);
    const bool resumable = status.error_code() == grpc::StatusCode::UNAVAILABLE ||
                           status.error_code() == grpc::StatusCode::DEADLINE_EXCEEDED ||
                           status.ok();  // ended before the job was done: resume
    if (!resumable) return from_grpc_status(status, impl_->target);
    if (!last) ++failed_connections;
    if (failed_connections >= max_failures) return from_grpc_status(status, impl_->target);
    std::this_thread::sleep_for(impl_->backoff(std::max(1, failed_connections)));
  }
}

// ---- health ----

StatusOr<HealthStatus> Client::health(const std::string& service) {
  grpc::health::v1::HealthCheckRequest request;
  request.set_service(service);
  grpc::health::v1::HealthCheckResponse response;
  MODALFOLD_RETURN_IF_ERROR(impl_->unary_with_retry("", [&](grpc::ClientContext& context) {
    return impl_->health_stub->Check(&context, request, &response);
  }));
  switch (response.status()) {
    case grpc::health::v1::HealthCheckResponse::SERVING:
      return HealthStatus::kServing;
    case grpc::health::v1::HealthCheckResponse::NOT_SERVING:
      return HealthStatus::kNotServing;
    case grpc::health::v1::HealthCheckResponse::SERVICE_UNKNOWN:
      return HealthStatus::kServiceUnknown;
    default:
      return HealthStatus::kUnknown;
  }
}

}  // namespace modalfold
