#include "server/job_runner.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <exception>
#include <optional>
#include <set>

#include "core/common/log_escape.h"
#include "modalfold/v1/storage.pb.h"
#include "server/list_paging.h"
#include "server/tenant_quotas.h"

namespace modalfold::server {

struct JobEntry {
  v1::Job job;
  std::string tenant = kDefaultTenant;
  CancelTokenPtr token = make_cancel_token();
  std::uint64_t version = 1;
  std::uint64_t persisted_version = 0;
  std::string cancel_reason;
  /// The queued task's, once submitted: cancelling the job while it is queued withdraws it.
  std::optional<WorkerPool::Ticket> ticket;
};

namespace {

/// error_code of a job stopped by --max-job-seconds (as gRPC names the code).
constexpr const char* kDeadlineExceededCode = "DEADLINE_EXCEEDED";

Status no_job(const std::string& id) {
  return not_found(fmt::format("job_id: no job \"{}\"", escape_for_log(id)));
}

bool is_done(v1::JobState state) {
  return state == v1::JOB_STATE_SUCCEEDED || state == v1::JOB_STATE_FAILED ||
         state == v1::JOB_STATE_CANCELLED;
}

void finish(v1::Job& job, v1::JobState state, std::string error, std::string error_code = "") {
  job.set_state(state);
  job.set_error(std::move(error));
  job.set_error_code(std::move(error_code));
  job.set_done(true);
}

/// What a job that ended early leaves as its result: its last reported iterate (without
/// positions, which iterations do not carry), so that a cancelled
/// design keeps the best fit found so far instead of an empty result reading "objective 0".
void keep_last_iterate(v1::Job& job, const std::string& stop_reason) {
  if (job.history_size() == 0 || job.has_result()) return;
  const v1::DesignIteration& last = job.history(job.history_size() - 1);
  v1::DesignResult& result = *job.mutable_result();
  *result.mutable_coefficients() = last.coefficients();
  *result.mutable_rigid_parameters() = last.rigid_parameters();
  result.set_objective(last.objective());
  result.set_initial_objective(job.history(0).objective());
  result.set_inside_fraction(last.inside_fraction());
  result.set_iterations(last.iteration());
  result.set_equilibrium_solves(last.equilibrium_solves());
  result.set_stop_reason(stop_reason);
}

}  // namespace

JobContext::JobContext(JobRunner& runner, std::shared_ptr<JobEntry> entry)
    : runner_(runner), entry_(std::move(entry)) {}

bool JobContext::cancelled() const { return entry_->token->cancelled(); }

void JobContext::add_iteration(v1::DesignIteration iteration) {
  std::lock_guard lock(runner_.mutex_);
  *entry_->job.add_history() = std::move(iteration);
  runner_.changed_locked(*entry_);
}

JobRunner::JobRunner(WorkerPool& pool, JobRunnerOptions options)
    : pool_(pool), options_(std::move(options)) {
  if (durable()) jobs_dir_ = std::filesystem::path(options_.data_dir) / "jobs";
}

StatusOr<std::unique_ptr<JobRunner>> JobRunner::open(WorkerPool& pool, JobRunnerOptions options) {
  std::unique_ptr<JobRunner> runner(new JobRunner(pool, std::move(options)));
  if (runner->durable()) {
    MODALFOLD_RETURN_IF_ERROR(ensure_directory(runner->jobs_dir_));
    runner->load_all();
  }
  return runner;
}

std::filesystem::path JobRunner::file_of(const std::string& id) const {
  return jobs_dir_ / (id + ".pb");
}

StatusOr<std::shared_ptr<JobEntry>> JobRunner::load_one(const std::filesystem::path& file) const {
  auto bytes = read_whole_file(file);
  if (!bytes.ok()) return bytes.status();
  // Bare 32-digit ids are jobs stored before job ids named their session; still loaded.
  const auto fits = [&](const v1::Job& job) {
    return (is_valid_job_id(job.id()) || is_valid_id(job.id())) && file.stem().string() == job.id();
  };
  auto entry = std::make_shared<JobEntry>();
  v1::StoredJob stored;
  if (stored.ParseFromString(*bytes) && fits(stored.job())) {
    entry->job = std::move(*stored.mutable_job());
    if (!stored.tenant().empty()) entry->tenant = stored.tenant();
    return entry;
  }
  // A file written before records named their tenant holds a bare Job (storage.proto).
  if (entry->job.ParseFromString(*bytes) && fits(entry->job)) return entry;
  return invalid_argument("not a job record of this name (truncated or corrupt)");
}

void JobRunner::load_all() {
  std::error_code error;
  std::vector<std::shared_ptr<JobEntry>> interrupted;
  std::vector<std::filesystem::path> expired;
  const auto now = std::filesystem::file_time_type::clock::now();
  for (const auto& item : std::filesystem::directory_iterator(jobs_dir_, error)) {
    const std::filesystem::path& file = item.path();
    if (is_temp_file(file)) {
      std::error_code removal;  // not `error`, which reports the listing
      if (!std::filesystem::remove(file, removal) && removal) {
        spdlog::error("job runner: cannot remove unfinished write {}: {}", file.string(),
                      removal.message());
      }
      continue;
    }
    if (file.extension() != ".pb") continue;
    // A file is written at every change of its job: one older than the TTL holds a job
    // that has not changed for that long (done, or interrupted by a restart that long ago).
    std::error_code time_error;
    const auto written = std::filesystem::last_write_time(file, time_error);
    if (options_.job_ttl.count() > 0 && !time_error && now - written > options_.job_ttl) {
      expired.push_back(file);
      continue;
    }
    auto loaded = load_one(file);
    if (!loaded.ok()) {
      move_aside(file, fmt::format("job runner: {}", loaded.status().message()));
      continue;
    }
    std::shared_ptr<JobEntry> entry = std::move(loaded).value();
    if (!is_done(entry->job.state())) {
      finish(entry->job, v1::JOB_STATE_FAILED, "server restarted",
             status_code_name(StatusCode::kUnavailable));
      entry->job.set_updated_unix_ms(unix_ms_now());
      entry->version = 2;
      interrupted.push_back(entry);
    }
    entry->persisted_version = 1;
    jobs_.emplace(entry->job.id(), entry);
  }
  if (error) spdlog::error("job runner: cannot list {}: {}", jobs_dir_.string(), error.message());
  for (const auto& file : expired) (void)remove_file_durably(file);
  std::vector<std::string> dropped = drop_locked("", -1);
  std::set<std::string> tenants;
  for (const auto& [id, entry] : jobs_) tenants.insert(entry->tenant);
  for (const auto& tenant : tenants) {
    const int keep = options_.max_jobs_per_tenant > 0 ? options_.max_jobs_per_tenant : -1;
    for (auto& id : drop_locked(tenant, keep)) dropped.push_back(std::move(id));
  }
  delete_files(dropped);
  for (const auto& entry : interrupted) (void)persist(*entry);
  spdlog::info("job runner: {} jobs loaded ({} interrupted by a restart, {} expired)", jobs_.size(),
               interrupted.size(), expired.size() + dropped.size());
}

std::vector<std::string> JobRunner::drop_locked(const std::string& tenant, int keep) {
  std::vector<std::string> dropped;
  const std::int64_t now = unix_ms_now();
  const std::int64_t ttl = options_.job_ttl.count();
  for (auto it = jobs_.begin(); it != jobs_.end();) {
    const v1::Job& job = it->second->job;
    if (ttl > 0 && is_done(job.state()) && now - job.updated_unix_ms() > ttl) {
      dropped.push_back(it->first);
      it = jobs_.erase(it);
    } else {
      ++it;
    }
  }
  if (tenant.empty() || keep < 0) return dropped;
  std::vector<std::map<std::string, std::shared_ptr<JobEntry>>::iterator> done;
  int held = 0;
  for (auto it = jobs_.begin(); it != jobs_.end(); ++it) {
    if (it->second->tenant != tenant) continue;
    ++held;
    if (is_done(it->second->job.state())) done.push_back(it);
  }
  // Oldest change first: the records a tenant is least likely to look at again.
  std::sort(done.begin(), done.end(), [](const auto& a, const auto& b) {
    return a->second->job.updated_unix_ms() != b->second->job.updated_unix_ms()
               ? a->second->job.updated_unix_ms() < b->second->job.updated_unix_ms()
               : a->first < b->first;
  });
  for (const auto& it : done) {
    if (held <= keep) break;
    dropped.push_back(it->first);
    jobs_.erase(it);
    --held;
  }
  return dropped;
}

void JobRunner::delete_files(const std::vector<std::string>& ids) {
  if (!durable() || ids.empty()) return;
  std::lock_guard persist_lock(persist_mutex_);
  for (const auto& id : ids) {
    if (Status status = remove_file_durably(file_of(id)); !status.ok()) {
      spdlog::error("job runner: {}", status.to_string());
    }
  }
}

int JobRunner::expire() {
  std::vector<std::string> dropped;
  {
    std::lock_guard lock(mutex_);
    dropped = drop_locked("", -1);
  }
  delete_files(dropped);
  return static_cast<int>(dropped.size());
}

void JobRunner::changed_locked(JobEntry& entry) {
  entry.job.set_updated_unix_ms(unix_ms_now());
  ++entry.version;
  changed_.notify_all();
}

Status JobRunner::persist(JobEntry& entry) {
  if (!durable()) return {};
  std::lock_guard persist_lock(persist_mutex_);
  v1::StoredJob snapshot;
  std::uint64_t version = 0;
  {
    std::lock_guard lock(mutex_);
    if (entry.version <= entry.persisted_version) return {};  // a newer state is on disk already
    const auto it = jobs_.find(entry.job.id());
    if (it == jobs_.end() || it->second.get() != &entry) return {};  // removed meanwhile
    *snapshot.mutable_job() = entry.job;
    snapshot.set_tenant(entry.tenant);
    version = entry.version;
  }
  MODALFOLD_RETURN_IF_ERROR(write_record(snapshot));
  std::lock_guard lock(mutex_);
  entry.persisted_version = std::max(entry.persisted_version, version);
  return {};
}

Status JobRunner::persist_ending(JobEntry& entry, const v1::Job& ending) {
  if (!durable()) return {};
  std::lock_guard persist_lock(persist_mutex_);
  v1::StoredJob snapshot;
  {
    std::lock_guard lock(mutex_);
    const auto it = jobs_.find(entry.job.id());
    if (it == jobs_.end() || it->second.get() != &entry) return {};  // removed meanwhile
    // Ended another way meanwhile (cancelled with its session): that state is written instead.
    if (entry.job.state() != v1::JOB_STATE_RUNNING) return {};
    *snapshot.mutable_job() = ending;
    snapshot.set_tenant(entry.tenant);
  }
  return write_record(snapshot);
}

Status JobRunner::write_record(const v1::StoredJob& record) {
  const std::filesystem::path file = file_of(record.job().id());
  if (Status status = write_message_atomically(file, record, options_.serialize); !status.ok()) {
    spdlog::error("job runner: persisting job {}: {}", record.job().id(), status.to_string());
    return status;
  }
  return {};
}

StatusOr<v1::Job> JobRunner::start(const std::string& session_id, const v1::DesignSpec& spec,
                                   JobTask task, const std::string& tenant) {
  auto entry = std::make_shared<JobEntry>();
  entry->tenant = tenant;
  entry->job.set_id(new_job_id(session_id));
  entry->job.set_session_id(session_id);
  entry->job.set_state(v1::JOB_STATE_QUEUED);
  *entry->job.mutable_spec() = spec;
  entry->job.set_created_unix_ms(unix_ms_now());
  entry->job.set_updated_unix_ms(entry->job.created_unix_ms());
  v1::Job snapshot = entry->job;
  std::vector<std::string> dropped;
  {
    std::lock_guard lock(mutex_);
    const int active =
        static_cast<int>(std::count_if(jobs_.begin(), jobs_.end(), [&](const auto& item) {
          return item.second->tenant == tenant && !is_done(item.second->job.state());
        }));
    const int cap =
        quota_of(options_.own_active_jobs_caps, tenant, options_.max_active_jobs_per_tenant);
    if (cap > 0 && active >= cap) {
      return Status(StatusCode::kResourceExhausted,
                    fmt::format("tenant {} has {} jobs queued or running, its limit ({}); wait "
                                "for one to finish or cancel one",
                                tenant, active,
                                options_.own_active_jobs_caps.contains(tenant)
                                    ? "queued-jobs= in --auth-tokens"
                                    : "--max-queued-jobs-per-tenant"));
    }
    if (options_.max_jobs_per_tenant > 0 && active >= options_.max_jobs_per_tenant) {
      return Status(
          StatusCode::kResourceExhausted,
          fmt::format("tenant {} holds {} jobs not done, as many as it may keep", tenant, active));
    }
    // Room for the new record within the tenant's cap (its oldest done jobs go).
    dropped = drop_locked(tenant,
                          options_.max_jobs_per_tenant > 0 ? options_.max_jobs_per_tenant - 1 : -1);
    jobs_.emplace(entry->job.id(), entry);
  }
  delete_files(dropped);
  // Not stored, not acknowledged: a restart must never lose a job its caller was told of.
  Status submitted = persist(*entry);
  if (!submitted.ok()) {
    submitted = {submitted.code(), fmt::format("cannot store the job: {}", submitted.message())};
  } else {
    auto ticket =
        pool_.submit_withdrawable([this, entry, task = std::move(task)] { run(entry, task); });
    submitted = ticket.status();
    if (ticket.ok()) {
      std::lock_guard lock(mutex_);
      entry->ticket = *ticket;
    }
  }
  if (!submitted.ok()) {
    {
      std::lock_guard lock(mutex_);
      jobs_.erase(snapshot.id());
    }
    if (durable()) {
      std::lock_guard persist_lock(persist_mutex_);
      (void)remove_file_durably(file_of(snapshot.id()));
    }
    return submitted;
  }
  return snapshot;
}

void JobRunner::run(const std::shared_ptr<JobEntry>& entry, const JobTask& task) {
  {
    std::lock_guard lock(mutex_);
    if (entry->job.state() != v1::JOB_STATE_QUEUED) return;  // cancelled while queued
    entry->job.set_state(v1::JOB_STATE_RUNNING);
    changed_locked(*entry);
    entry->token->set_time_limit(options_.max_duration);
  }
  (void)persist(*entry);  // logged; the job goes on
  StatusOr<v1::DesignResult> result = internal_error("job task did not run");
  try {
    JobContext context(*this, entry);
    result = task(context);
  } catch (const std::exception& e) {
    result = internal_error(fmt::format("job task threw: {}", e.what()));
  } catch (...) {
    result = internal_error("job task threw a non-std exception");
  }
  v1::Job job;
  {
    std::lock_guard lock(mutex_);
    job = entry->job;
    if (result.ok()) {
      *job.mutable_result() = std::move(result).value();
      finish(job, v1::JOB_STATE_SUCCEEDED, "");
    } else if (result.status().code() == StatusCode::kCancelled && entry->cancel_reason.empty() &&
               entry->token->deadline_passed()) {
      keep_last_iterate(job, "deadline exceeded");
      finish(job, v1::JOB_STATE_FAILED,
             fmt::format("the job ran past the server's limit of {} s (--max-job-seconds); the "
                         "result holds its last iterate",
                         std::chrono::duration<double>(options_.max_duration).count()),
             kDeadlineExceededCode);
    } else if (result.status().code() == StatusCode::kCancelled) {
      keep_last_iterate(job, "cancelled");
      finish(job, v1::JOB_STATE_CANCELLED,
             entry->cancel_reason.empty() ? result.status().message() : entry->cancel_reason);
    } else {
      keep_last_iterate(job, "failed");
      finish(job, v1::JOB_STATE_FAILED, result.status().to_string(),
             status_code_name(result.status().code()));
    }
    job.set_updated_unix_ms(unix_ms_now());
  }
  // Stored before any watcher sees it, so a client told a job is done finds it done after a
  // crash. A failed write leaves the running state on disk (a restart reports it interrupted).
  const bool stored = persist_ending(*entry, job).ok();
  {
    std::lock_guard lock(mutex_);
    if (entry->job.state() == v1::JOB_STATE_RUNNING) {  // not deleted nor ended meanwhile
      const std::int64_t stamp = job.updated_unix_ms();
      entry->job = std::move(job);
      changed_locked(*entry);
      entry->job.set_updated_unix_ms(stamp);  // as stored
      if (stored) entry->persisted_version = entry->version;
    }
  }
  spdlog::info("job {} {}", entry->job.id(), v1::JobState_Name(entry->job.state()));
}

StatusOr<v1::Job> JobRunner::get(const std::string& id, const std::string& tenant) {
  expire();
  std::lock_guard lock(mutex_);
  const auto it = jobs_.find(id);
  if (it == jobs_.end() || it->second->tenant != tenant) return no_job(id);
  return it->second->job;
}

std::vector<v1::Job> JobRunner::list(const std::string& session_id, int page_size,
                                     const std::string& page_token_in, std::string* next_page_token,
                                     const std::string& tenant) {
  const std::string page_token = page_token_in;  // may alias *next_page_token
  page_size = served_page_size(page_size);
  expire();
  std::vector<const v1::Job*> matching;
  std::lock_guard lock(mutex_);
  for (const auto& [id, entry] : jobs_) {
    if (entry->tenant != tenant) continue;
    if (session_id.empty() || entry->job.session_id() == session_id)
      matching.push_back(&entry->job);
  }
  std::sort(matching.begin(), matching.end(), [](const v1::Job* a, const v1::Job* b) {
    return a->created_unix_ms() != b->created_unix_ms()
               ? a->created_unix_ms() < b->created_unix_ms()
               : a->id() < b->id();
  });
  std::size_t begin = 0;
  if (!page_token.empty()) {
    const auto it = std::find_if(matching.begin(), matching.end(),
                                 [&](const v1::Job* job) { return job->id() == page_token; });
    begin = it == matching.end() ? matching.size()
                                 : static_cast<std::size_t>(it - matching.begin()) + 1;
  }
  std::vector<v1::Job> page;
  for (std::size_t i = begin; i < matching.size() && static_cast<int>(page.size()) < page_size;
       ++i) {
    page.push_back(*matching[i]);
  }
  next_page_token->clear();
  if (begin + page.size() < matching.size() && !page.empty()) *next_page_token = page.back().id();
  return page;
}

StatusOr<v1::Job> JobRunner::cancel(const std::string& id, const std::string& tenant) {
  std::shared_ptr<JobEntry> entry;
  v1::Job snapshot;
  std::optional<WorkerPool::Ticket> queued;
  {
    std::lock_guard lock(mutex_);
    const auto it = jobs_.find(id);
    if (it == jobs_.end() || it->second->tenant != tenant) return no_job(id);
    entry = it->second;
    if (entry->job.state() == v1::JOB_STATE_QUEUED) {
      finish(entry->job, v1::JOB_STATE_CANCELLED, "cancelled before it started");
      changed_locked(*entry);
      queued = entry->ticket;
    } else if (entry->job.state() == v1::JOB_STATE_RUNNING) {
      if (entry->cancel_reason.empty()) entry->cancel_reason = "cancelled by CancelJob";
      entry->token->cancel();
    }
    snapshot = entry->job;
  }
  withdraw(queued);
  (void)persist(*entry);  // logged; the job goes on
  return snapshot;
}

Status JobRunner::remove(const std::string& id, const std::string& tenant) {
  const auto owned = [&](const auto& it) {
    return it != jobs_.end() && it->second->tenant == tenant;
  };
  // The file goes first: a delete that cannot remove it (a read-only data dir) fails and
  // leaves the job as it was, instead of a job that comes back at the next restart.
  std::unique_lock<std::mutex> persist_lock;
  if (durable()) {
    persist_lock = std::unique_lock(persist_mutex_);
    {
      std::lock_guard lock(mutex_);
      if (!owned(jobs_.find(id))) return no_job(id);
    }
    if (Status removed = remove_file_durably(file_of(id)); !removed.ok()) {
      return {removed.code(), fmt::format("cannot delete job {}: {}", id, removed.message())};
    }
  }
  std::optional<WorkerPool::Ticket> queued;
  {
    std::lock_guard lock(mutex_);
    const auto it = jobs_.find(id);
    if (!owned(it)) return no_job(id);
    JobEntry& entry = *it->second;
    if (entry.job.state() == v1::JOB_STATE_QUEUED) queued = entry.ticket;
    if (!is_done(entry.job.state())) {
      if (entry.cancel_reason.empty()) entry.cancel_reason = "deleted by DeleteJob";
      entry.token->cancel();
      // Watchers see it end; the record is gone for every later call.
      finish(entry.job, v1::JOB_STATE_CANCELLED, entry.cancel_reason);
      changed_locked(entry);
    }
    jobs_.erase(it);
  }
  withdraw(queued);
  return {};
}

void JobRunner::cancel_all(const std::string& reason) { cancel_session("", reason); }

void JobRunner::cancel_session(const std::string& session_id, const std::string& reason) {
  std::vector<std::shared_ptr<JobEntry>> changed;
  std::vector<std::optional<WorkerPool::Ticket>> queued;
  {
    std::lock_guard lock(mutex_);
    for (const auto& [id, entry] : jobs_) {
      if (!session_id.empty() && entry->job.session_id() != session_id) continue;
      if (entry->job.state() == v1::JOB_STATE_QUEUED) {
        finish(entry->job, v1::JOB_STATE_CANCELLED, reason);
        changed_locked(*entry);
        changed.push_back(entry);
        queued.push_back(entry->ticket);
      } else if (entry->job.state() == v1::JOB_STATE_RUNNING) {
        if (entry->cancel_reason.empty()) entry->cancel_reason = reason;
        entry->token->cancel();
      }
    }
  }
  for (const auto& ticket : queued) withdraw(ticket);
  for (const auto& entry : changed) (void)persist(*entry);
}

void JobRunner::withdraw(const std::optional<WorkerPool::Ticket>& ticket) {
  // A worker that took the task first finds the job done and drops it (run()).
  if (ticket) (void)pool_.withdraw(*ticket);
}

StatusOr<JobRunner::Watch> JobRunner::wait_for_change(const std::string& id,
                                                      std::uint64_t seen_version,
                                                      std::chrono::milliseconds timeout,
                                                      const std::string& tenant) const {
  std::unique_lock lock(mutex_);
  const auto it = jobs_.find(id);
  if (it == jobs_.end() || it->second->tenant != tenant) return no_job(id);
  const std::shared_ptr<JobEntry> entry = it->second;
  changed_.wait_for(lock, timeout, [&] { return entry->version != seen_version; });
  return Watch{entry->job, entry->version};
}

int JobRunner::size() const {
  std::lock_guard lock(mutex_);
  return static_cast<int>(jobs_.size());
}

int JobRunner::active_count() const {
  std::lock_guard lock(mutex_);
  return static_cast<int>(std::count_if(jobs_.begin(), jobs_.end(), [](const auto& item) {
    return !is_done(item.second->job.state());
  }));
}

}  // namespace modalfold::server
