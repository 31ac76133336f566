#pragma once
/// Long-running jobs (inverse design, AIP-151 style) on the shared WorkerPool.
///
/// A job is QUEUED, then RUNNING, then SUCCEEDED, FAILED or CANCELLED (done). Every change
/// bumps the job's version and wakes watchers (wait_for_change), which is all WatchJob
/// needs: latest state first, then each change until done; a reconnecting client just
/// watches again. Cancellation sets the job's CancelToken, which the task polls from
/// core's callbacks (so a running job stops within one iteration).
/// Exceptions never cross threads: a task that throws becomes a FAILED job with the message.
///
/// Durability (with a data dir): DIR/jobs/<id>.pb holds a v1::StoredJob (the job and its
/// tenant), written atomically on every state transition (not on every iteration; the final
/// write has the whole history); a write whose serialization fails leaves the previous file.
/// On open, jobs found QUEUED or RUNNING are marked FAILED with error "server restarted";
/// a file that cannot be read is moved aside (`.corrupt`) and logged.
///
/// Tenants: every job belongs to the tenant that started it; every call names the caller's
/// tenant, and another tenant's job is NOT_FOUND (and absent from lists). At most
/// `max_active_jobs_per_tenant` of a tenant's jobs are not done at once.
///
/// Retention: a done job expires `job_ttl` after its last change, and a tenant keeps at most
/// `max_jobs_per_tenant` records (starting one more drops its oldest done job). Expired and
/// dropped records lose their file too; on open, files older than the TTL are removed
/// unread, so a restart reads at most what is retained, however long the history.

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "core/common/status.h"
#include "modalfold/v1/service.pb.h"
#include "modalfold/v1/storage.pb.h"
#include "server/cancel_token.h"
#include "server/durable_file.h"
#include "server/ids.h"
#include "server/worker_pool.h"

namespace modalfold::server {

class JobRunner;
struct JobEntry;

/// What a running task sees: its cancellation flag and a way to report iterations.
class JobContext {
 public:
  JobContext(JobRunner& runner, std::shared_ptr<JobEntry> entry);
  bool cancelled() const;
  /// Appends to the job's history and wakes watchers.
  void add_iteration(v1::DesignIteration iteration);

 private:
  JobRunner& runner_;
  std::shared_ptr<JobEntry> entry_;
};

/// Runs on a worker; returns the result, or why there is none (kCancelled → CANCELLED).
using JobTask = std::function<StatusOr<v1::DesignResult>(JobContext&)>;

struct JobRunnerOptions {
  std::string data_dir;                                           ///< "" = memory only
  std::chrono::milliseconds job_ttl{std::chrono::hours(7 * 24)};  ///< 0 = never expire
  int max_jobs_per_tenant = 100;       ///< records kept per tenant; 0 = no cap
  int max_active_jobs_per_tenant = 0;  ///< queued or running per tenant; 0 = no cap
  /// Tenants with a cap of their own in place of max_active_jobs_per_tenant (tenant_quotas.h).
  std::map<std::string, int> own_active_jobs_caps{};
  /// How records become bytes (tests inject a failure here).
  MessageSerializer serialize = serialize_message;
  /// A job running longer is stopped and ends FAILED with error_code DEADLINE_EXCEEDED,
  /// keeping its last iterate as its result (--max-job-seconds); 0 = no limit.
  std::chrono::milliseconds max_duration{0};
};

class JobRunner {
 public:
  static StatusOr<std::unique_ptr<JobRunner>> open(WorkerPool& pool, JobRunnerOptions options);

  /// Creates a QUEUED job of `tenant` and queues `task`; RESOURCE_EXHAUSTED if the pool's
  /// queue is full or the tenant has its cap of jobs not done.
  StatusOr<v1::Job> start(const std::string& session_id, const v1::DesignSpec& spec, JobTask task,
                          const std::string& tenant = kDefaultTenant);
  StatusOr<v1::Job> get(const std::string& id, const std::string& tenant = kDefaultTenant);
  /// `tenant`'s jobs (of `session_id`, or all when empty) in creation order, after `page_token`.
  std::vector<v1::Job> list(const std::string& session_id, int page_size,
                            const std::string& page_token, std::string* next_page_token,
                            const std::string& tenant = kDefaultTenant);
  /// A queued job is CANCELLED at once and its task leaves the pool's queue, which frees its
  /// place and what the task holds (its tenant's computation slot); a running one is asked
  /// to stop (its state changes when the task returns). Done jobs are returned unchanged.
  StatusOr<v1::Job> cancel(const std::string& id, const std::string& tenant = kDefaultTenant);
  /// Removes the record and its file at once; a job not done is cancelled (a running task
  /// stops within one iteration, and its end is no longer recorded).
  Status remove(const std::string& id, const std::string& tenant = kDefaultTenant);
  /// Removes the done jobs older than job_ttl; returns how many.
  int expire();
  /// Cancels every job not done (shutdown, or a deleted session), with `reason` as error.
  void cancel_all(const std::string& reason);
  void cancel_session(const std::string& session_id, const std::string& reason);

  struct Watch {
    v1::Job job;
    std::uint64_t version = 0;
  };
  /// Returns as soon as the job's version differs from `seen_version` (0: at once), or after
  /// `timeout` with the unchanged state. NOT_FOUND for unknown ids.
  StatusOr<Watch> wait_for_change(const std::string& id, std::uint64_t seen_version,
                                  std::chrono::milliseconds timeout,
                                  const std::string& tenant = kDefaultTenant) const;

  int active_count() const;  ///< jobs not done
  int size() const;          ///< records held

 private:
  friend class JobContext;
  JobRunner(WorkerPool& pool, JobRunnerOptions options);
  void load_all();
  /// The stored record in `file`, or why it cannot be used.
  StatusOr<std::shared_ptr<JobEntry>> load_one(const std::filesystem::path& file) const;
  /// Caller holds mutex_: takes out of jobs_ the done jobs past the TTL and, for `tenant`
  /// (unless empty or `keep` < 0), the oldest done ones beyond `keep` records; returns
  /// their ids.
  std::vector<std::string> drop_locked(const std::string& tenant, int keep);
  /// Removes the files of dropped jobs (takes persist_mutex_).
  void delete_files(const std::vector<std::string>& ids);
  void run(const std::shared_ptr<JobEntry>& entry, const JobTask& task);
  /// Takes a cancelled job's task out of the pool's queue, freeing its place and what the task
  /// holds (its tenant's computation slot) at once. Called without mutex_.
  void withdraw(const std::optional<WorkerPool::Ticket>& ticket);
  /// Caller holds mutex_: stamps, bumps the version, wakes watchers.
  void changed_locked(JobEntry& entry);
  /// Writes the entry's state unless a newer one is on disk; a failure is logged and returned
  /// (only start() refuses on it: a job is acknowledged only once its record is stored).
  Status persist(JobEntry& entry);
  /// Writes `ending`, the state a finished task is about to give the entry, unless the entry
  /// was removed or ended otherwise meanwhile (then its own state is written by its change).
  Status persist_ending(JobEntry& entry, const v1::Job& ending);
  Status write_record(const v1::StoredJob& record);  ///< logs a failure
  std::filesystem::path file_of(const std::string& id) const;
  bool durable() const { return !options_.data_dir.empty(); }

  WorkerPool& pool_;
  const JobRunnerOptions options_;
  std::filesystem::path jobs_dir_;
  mutable std::mutex mutex_;
  mutable std::condition_variable changed_;
  std::map<std::string, std::shared_ptr<JobEntry>> jobs_;
  std::mutex persist_mutex_;  ///< serializes file writes (lock order: persist_mutex_, mutex_)
};

}  // namespace modalfold::server
