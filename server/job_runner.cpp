#include "server/job_runner.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <exception>

#include "server/durable_file.h"
#include "server/ids.h"

namespace modalfold::server {

struct JobEntry {
  v1::Job job;
  CancelTokenPtr token = make_cancel_token();
  std::uint64_t version = 1;
  std::uint64_t persisted_version = 0;
  std::string cancel_reason;
};

namespace {

constexpr int kDefaultPageSize = 50;
/// error_code of a job stopped by --max-job-seconds (as gRPC names the code).
constexpr const char* kDeadlineExceededCode = "DEADLINE_EXCEEDED";
constexpr int kMaxPageSize = 1000;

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

void JobRunner::load_all() {
  std::error_code error;
  std::vector<std::shared_ptr<JobEntry>> interrupted;
  for (const auto& item : std::filesystem::directory_iterator(jobs_dir_, error)) {
    const std::filesystem::path& file = item.path();
    if (is_temp_file(file)) {
      std::filesystem::remove(file, error);
      continue;
    }
    if (file.extension() != ".pb") continue;
    auto bytes = read_whole_file(file);
    auto entry = std::make_shared<JobEntry>();
    // Bare 32-digit ids are jobs stored before job ids named their session; still loaded.
    if (!bytes.ok() || !entry->job.ParseFromString(*bytes) ||
        !(is_valid_job_id(entry->job.id()) || is_valid_id(entry->job.id())) ||
        file.stem().string() != entry->job.id()) {
      spdlog::error("job runner: skipping unreadable job file {}", file.string());
      continue;
    }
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
  for (const auto& entry : interrupted) persist(*entry);
  spdlog::info("job runner: {} jobs loaded ({} interrupted by a restart)", jobs_.size(),
               interrupted.size());
}

void JobRunner::changed_locked(JobEntry& entry) {
  entry.job.set_updated_unix_ms(unix_ms_now());
  ++entry.version;
  changed_.notify_all();
}

void JobRunner::persist(JobEntry& entry) {
  if (!durable()) return;
  std::lock_guard persist_lock(persist_mutex_);
  v1::Job snapshot;
  std::uint64_t version = 0;
  {
    std::lock_guard lock(mutex_);
    if (entry.version <= entry.persisted_version) return;  // a newer state is on disk already
    snapshot = entry.job;
    version = entry.version;
  }
  std::string bytes;
  snapshot.SerializeToString(&bytes);
  if (Status status = write_file_atomically(file_of(snapshot.id()), bytes); !status.ok()) {
    spdlog::error("job runner: persisting job {}: {}", snapshot.id(), status.to_string());
    return;
  }
  std::lock_guard lock(mutex_);
  entry.persisted_version = std::max(entry.persisted_version, version);
}

StatusOr<v1::Job> JobRunner::start(const std::string& session_id, const v1::DesignSpec& spec,
                                   JobTask task) {
  auto entry = std::make_shared<JobEntry>();
  entry->job.set_id(new_job_id(session_id));
  entry->job.set_session_id(session_id);
  entry->job.set_state(v1::JOB_STATE_QUEUED);
  *entry->job.mutable_spec() = spec;
  entry->job.set_created_unix_ms(unix_ms_now());
  entry->job.set_updated_unix_ms(entry->job.created_unix_ms());
  v1::Job snapshot = entry->job;
  {
    std::lock_guard lock(mutex_);
    jobs_.emplace(entry->job.id(), entry);
  }
  persist(*entry);
  Status submitted = pool_.submit([this, entry, task = std::move(task)] { run(entry, task); });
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
  persist(*entry);
  StatusOr<v1::DesignResult> result = internal_error("job task did not run");
  try {
    JobContext context(*this, entry);
    result = task(context);
  } catch (const std::exception& e) {
    result = internal_error(fmt::format("job task threw: {}", e.what()));
  } catch (...) {
    result = internal_error("job task threw a non-std exception");
  }
  {
    std::lock_guard lock(mutex_);
    v1::Job& job = entry->job;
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
    changed_locked(*entry);
  }
  persist(*entry);
  spdlog::info("job {} {}", entry->job.id(), v1::JobState_Name(entry->job.state()));
}

StatusOr<v1::Job> JobRunner::get(const std::string& id) const {
  std::lock_guard lock(mutex_);
  const auto it = jobs_.find(id);
  if (it == jobs_.end()) return not_found(fmt::format("job_id: no job \"{}\"", id));
  return it->second->job;
}

std::vector<v1::Job> JobRunner::list(const std::string& session_id, int page_size,
                                     const std::string& page_token_in,
                                     std::string* next_page_token) const {
  const std::string page_token = page_token_in;  // may alias *next_page_token
  page_size = page_size <= 0 ? kDefaultPageSize : std::min(page_size, kMaxPageSize);
  std::vector<const v1::Job*> matching;
  std::lock_guard lock(mutex_);
  for (const auto& [id, entry] : jobs_) {
    if (session_id.empty() || entry->job.session_id() == session_id) matching.push_back(&entry->job);
  }
  std::sort(matching.begin(), matching.end(), [](const v1::Job* a, const v1::Job* b) {
    return a->created_unix_ms() != b->created_unix_ms() ? a->created_unix_ms() < b->created_unix_ms()
                                                        : a->id() < b->id();
  });
  std::size_t begin = 0;
  if (!page_token.empty()) {
    const auto it = std::find_if(matching.begin(), matching.end(),
                                 [&](const v1::Job* job) { return job->id() == page_token; });
    begin = it == matching.end() ? matching.size() : static_cast<std::size_t>(it - matching.begin()) + 1;
  }
  std::vector<v1::Job> page;
  for (std::size_t i = begin; i < matching.size() && static_cast<int>(page.size()) < page_size; ++i) {
    page.push_back(*matching[i]);
  }
  next_page_token->clear();
  if (begin + page.size() < matching.size() && !page.empty()) *next_page_token = page.back().id();
  return page;
}

StatusOr<v1::Job> JobRunner::cancel(const std::string& id) {
  std::shared_ptr<JobEntry> entry;
  v1::Job snapshot;
  {
    std::lock_guard lock(mutex_);
    const auto it = jobs_.find(id);
    if (it == jobs_.end()) return not_found(fmt::format("job_id: no job \"{}\"", id));
    entry = it->second;
    if (entry->job.state() == v1::JOB_STATE_QUEUED) {
      finish(entry->job, v1::JOB_STATE_CANCELLED, "cancelled before it started");
      changed_locked(*entry);
    } else if (entry->job.state() == v1::JOB_STATE_RUNNING) {
      if (entry->cancel_reason.empty()) entry->cancel_reason = "cancelled by CancelJob";
      entry->token->cancel();
    }
    snapshot = entry->job;
  }
  persist(*entry);
  return snapshot;
}

void JobRunner::cancel_all(const std::string& reason) { cancel_session("", reason); }

void JobRunner::cancel_session(const std::string& session_id, const std::string& reason) {
  std::vector<std::shared_ptr<JobEntry>> changed;
  {
    std::lock_guard lock(mutex_);
    for (const auto& [id, entry] : jobs_) {
      if (!session_id.empty() && entry->job.session_id() != session_id) continue;
      if (entry->job.state() == v1::JOB_STATE_QUEUED) {
        finish(entry->job, v1::JOB_STATE_CANCELLED, reason);
        changed_locked(*entry);
        changed.push_back(entry);
      } else if (entry->job.state() == v1::JOB_STATE_RUNNING) {
        if (entry->cancel_reason.empty()) entry->cancel_reason = reason;
        entry->token->cancel();
      }
    }
  }
  for (const auto& entry : changed) persist(*entry);
}

StatusOr<JobRunner::Watch> JobRunner::wait_for_change(const std::string& id,
                                                      std::uint64_t seen_version,
                                                      std::chrono::milliseconds timeout) const {
  std::unique_lock lock(mutex_);
  const auto it = jobs_.find(id);
  if (it == jobs_.end()) return not_found(fmt::format("job_id: no job \"{}\"", id));
  const std::shared_ptr<JobEntry> entry = it->second;
  changed_.wait_for(lock, timeout, [&] { return entry->version != seen_version; });
  return Watch{entry->job, entry->version};
}

int JobRunner::active_count() const {
  std::lock_guard lock(mutex_);
  return static_cast<int>(std::count_if(jobs_.begin(), jobs_.end(), [](const auto& item) {
    return !is_done(item.second->job.state());
  }));
}

}  // namespace modalfold::server
