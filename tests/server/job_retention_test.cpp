// Job records: owned by tenants, expiring, capped per tenant, deletable; durable writes
// that fail keep the previous file; unreadable files are moved aside.

#include <gtest/gtest.h>

#include <fstream>
#include <future>
#include <thread>

#include "modalfold/v1/storage.pb.h"
#include "server/durable_file.h"
#include "server/ids.h"
#include "server/job_runner.h"
#include "test_support.h"

namespace modalfold::server {
namespace {

using namespace std::chrono_literals;

JobTask quick_task() {
  return [](JobContext&) -> StatusOr<v1::DesignResult> { return v1::DesignResult(); };
}

/// A task that runs until cancelled.
JobTask endless_task() {
  return [](JobContext& job) -> StatusOr<v1::DesignResult> {
    while (!job.cancelled()) std::this_thread::sleep_for(1ms);
    return cancelled("design cancelled");
  };
}

v1::Job wait_done(JobRunner& runner, const std::string& id, const std::string& tenant) {
  std::uint64_t seen = 0;
  for (int i = 0; i < 500; ++i) {
    auto watch = runner.wait_for_change(id, seen, 20ms, tenant);
    EXPECT_TRUE(watch.ok()) << watch.status().to_string();
    if (!watch.ok() || watch->job.done()) return watch.ok() ? watch->job : v1::Job();
    seen = watch->version;
  }
  ADD_FAILURE() << "job " << id << " did not finish";
  return {};
}

/// Job records in `dir` (not the temp file of a write in progress).
std::size_t files_in(const std::filesystem::path& dir) {
  std::size_t n = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir))
    n += entry.path().extension() == ".pb";
  return n;
}

TEST(JobRetention, TenantsSeeOnlyTheirJobs) {
  WorkerPool pool(1, 8);
  auto runner = std::move(JobRunner::open(pool, {})).value();
  auto mine = runner->start(new_id(), {}, endless_task(), "alice");
  ASSERT_TRUE(mine.ok());
  const std::string id = mine->id();
  EXPECT_EQ(runner->get(id, "bob").status().code(), StatusCode::kNotFound);
  EXPECT_EQ(runner->cancel(id, "bob").status().code(), StatusCode::kNotFound);
  EXPECT_EQ(runner->remove(id, "bob").code(), StatusCode::kNotFound);
  EXPECT_EQ(runner->wait_for_change(id, 0, 1ms, "bob").status().code(), StatusCode::kNotFound);
  std::string next;
  EXPECT_TRUE(runner->list("", 0, "", &next, "bob").empty());
  EXPECT_EQ(runner->list("", 0, "", &next, "alice").size(), 1u);
  // Untouched by all of the above.
  EXPECT_FALSE(runner->get(id, "alice")->done());
  ASSERT_TRUE(runner->cancel(id, "alice").ok());
  EXPECT_EQ(wait_done(*runner, id, "alice").state(), v1::JOB_STATE_CANCELLED);
  pool.stop();
}

TEST(JobRetention, ActiveJobsPerTenantAreCapped) {
  WorkerPool pool(1, 8);
  JobRunnerOptions options;
  options.max_active_jobs_per_tenant = 2;
  auto runner = std::move(JobRunner::open(pool, options)).value();
  auto first = runner->start(new_id(), {}, endless_task(), "alice");
  auto second = runner->start(new_id(), {}, endless_task(), "alice");
  auto third = runner->start(new_id(), {}, endless_task(), "alice");
  ASSERT_TRUE(first.ok() && second.ok());
  EXPECT_EQ(third.status().code(), StatusCode::kResourceExhausted);
  EXPECT_NE(third.status().message().find("alice"), std::string::npos);
  // Another tenant has a quota of its own.
  auto bobs = runner->start(new_id(), {}, endless_task(), "bob");
  EXPECT_TRUE(bobs.ok());
  runner->cancel_all("test over");
  pool.stop();
}

TEST(JobRetention, StartCancelCyclesStayWithinTheCapOnDiskAndAfterARestart) {
  testing::TempDir dir;
  JobRunnerOptions options;
  options.data_dir = dir.str();
  options.max_jobs_per_tenant = 5;
  constexpr int kCycles = 40;
  {
    WorkerPool pool(1, 4);
    auto runner = std::move(JobRunner::open(pool, options)).value();
    for (int i = 0; i < kCycles; ++i) {
      auto job = runner->start(new_id(), {}, endless_task(), "alice");
      ASSERT_TRUE(job.ok()) << i << ": " << job.status().to_string();
      ASSERT_TRUE(runner->cancel(job->id(), "alice").ok());
      wait_done(*runner, job->id(), "alice");
      ASSERT_LE(runner->size(), 5);
      ASSERT_LE(files_in(dir.path() / "jobs"), 5u);
    }
    // Each tenant keeps its own records: bob's are not dropped for alice's.
    auto bobs = runner->start(new_id(), {}, quick_task(), "bob");
    wait_done(*runner, bobs->id(), "bob");
    std::string next;
    EXPECT_EQ(runner->list("", 0, "", &next, "alice").size(), 5u);
    EXPECT_EQ(runner->list("", 0, "", &next, "bob").size(), 1u);
    pool.stop();
  }
  // More files than the cap (e.g. written by a build with a larger one): the restart keeps
  // the cap and removes the rest.
  for (int i = 0; i < 10; ++i) {
    v1::StoredJob stored;
    stored.mutable_job()->set_id(new_job_id(new_id()));
    stored.mutable_job()->set_state(v1::JOB_STATE_CANCELLED);
    stored.mutable_job()->set_done(true);
    stored.mutable_job()->set_updated_unix_ms(unix_ms_now() - 1000 + i);
    stored.set_tenant("alice");
    ASSERT_TRUE(
        write_message_atomically(dir.path() / "jobs" / (stored.job().id() + ".pb"), stored).ok());
  }
  WorkerPool pool(1, 4);
  auto runner = std::move(JobRunner::open(pool, options)).value();
  EXPECT_EQ(runner->size(), 6);  // alice's 5 newest and bob's one
  EXPECT_EQ(files_in(dir.path() / "jobs"), 6u);
  pool.stop();
}

TEST(JobRetention, CancellingAQueuedJobFreesItsQueuePlaceAndWhatItsTaskHoldsAtOnce) {
  // One worker, busy for the whole test, and a queue of two: without the withdrawal every
  // cancelled job would keep its place until the worker took it, and the third start would
  // be RESOURCE_EXHAUSTED.
  constexpr int kQueuePlaces = 2;
  constexpr int kCycles = 50;
  WorkerPool pool(1, kQueuePlaces);
  auto runner = std::move(JobRunner::open(pool, {})).value();
  auto busy = runner->start(new_id(), {}, endless_task(), "bob");
  ASSERT_TRUE(busy.ok());
  ASSERT_TRUE(testing::eventually([&] { return pool.running() == 1; }, 5s));
  auto held = std::make_shared<int>(0);  // stands for the tenant's computation slot
  const auto holding_task = [&] {
    return [task = endless_task(), held](JobContext& job) { return task(job); };
  };
  for (int i = 0; i < kCycles; ++i) {
    auto job = runner->start(new_id(), {}, holding_task(), "alice");
    ASSERT_TRUE(job.ok()) << i << ": " << job.status().to_string();
    EXPECT_EQ(pool.queued(), 1);
    EXPECT_EQ(held.use_count(), 2);
    // Cancel, delete and the session's end each take the task out of the queue.
    switch (i % 3) {
      case 0:
        ASSERT_TRUE(runner->cancel(job->id(), "alice").ok());
        EXPECT_EQ(runner->get(job->id(), "alice")->state(), v1::JOB_STATE_CANCELLED);
        break;
      case 1:
        ASSERT_TRUE(runner->remove(job->id(), "alice").ok());
        break;
      default:
        runner->cancel_session(job->session_id(), "session deleted");
        break;
    }
    ASSERT_EQ(pool.queued(), 0) << i;
    ASSERT_EQ(held.use_count(), 1) << i << ": the cancelled job's task still holds its captures";
  }
  EXPECT_EQ(pool.running(), 1);  // bob's job, untouched
  runner->cancel_all("test over");
  pool.stop();
}

TEST(JobRetention, DoneJobsExpireInMemoryAndOnDisk) {
  testing::TempDir dir;
  JobRunnerOptions options;
  options.data_dir = dir.str();
  options.job_ttl = 300ms;
  WorkerPool pool(1, 4);
  auto runner = std::move(JobRunner::open(pool, options)).value();
  auto done = runner->start(new_id(), {}, quick_task());
  auto running = runner->start(new_id(), {}, endless_task());
  wait_done(*runner, done->id(), kDefaultTenant);
  std::this_thread::sleep_for(400ms);
  EXPECT_EQ(runner->get(done->id()).status().code(), StatusCode::kNotFound);
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "jobs" / (done->id() + ".pb")));
  EXPECT_TRUE(runner->get(running->id()).ok());  // not done: never expires
  ASSERT_TRUE(runner->cancel(running->id()).ok());
  wait_done(*runner, running->id(), kDefaultTenant);
  pool.stop();

  // On open, files older than the TTL are removed unread.
  WorkerPool second_pool(1, 4);
  std::this_thread::sleep_for(400ms);
  auto reopened = std::move(JobRunner::open(second_pool, options)).value();
  EXPECT_EQ(reopened->size(), 0);
  EXPECT_EQ(files_in(dir.path() / "jobs"), 0u);
  second_pool.stop();
}

TEST(JobRetention, DeleteRemovesTheRecordAndStopsARunningJob) {
  testing::TempDir dir;
  WorkerPool pool(1, 4);
  auto runner = std::move(JobRunner::open(pool, {dir.str()})).value();
  auto job = runner->start(new_id(), {}, endless_task());
  ASSERT_TRUE(testing::eventually([&] { return pool.running() == 1; }, 5s));
  ASSERT_TRUE(runner->remove(job->id()).ok());
  EXPECT_EQ(runner->get(job->id()).status().code(), StatusCode::kNotFound);
  EXPECT_EQ(runner->remove(job->id()).code(), StatusCode::kNotFound);
  // The task stops, and its end does not bring the file back.
  ASSERT_TRUE(testing::eventually([&] { return pool.running() == 0; }, 5s));
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "jobs" / (job->id() + ".pb")));
  pool.stop();
}

TEST(JobRetention, AFailedSerializationKeepsThePreviousFile) {
  testing::TempDir dir;
  JobRunnerOptions options;
  options.data_dir = dir.str();
  auto fail_after_first = std::make_shared<std::atomic<int>>(0);
  options.serialize =
      [fail_after_first](const google::protobuf::MessageLite& message) -> StatusOr<std::string> {
    if (fail_after_first->fetch_add(1) >= 1)
      return internal_error("injected serialization failure");
    return serialize_message(message);
  };
  WorkerPool pool(1, 4);
  auto runner = std::move(JobRunner::open(pool, options)).value();
  std::promise<void> release;
  std::shared_future<void> gate = release.get_future().share();
  auto job = runner->start(new_id(), {}, [gate](JobContext&) -> StatusOr<v1::DesignResult> {
    gate.wait();
    return v1::DesignResult();
  });
  ASSERT_TRUE(job.ok());
  const auto file = dir.path() / "jobs" / (job->id() + ".pb");
  const std::string first = *read_whole_file(file);  // the QUEUED record
  ASSERT_FALSE(first.empty());
  release.set_value();
  wait_done(*runner, job->id(), kDefaultTenant);
  pool.stop();
  // RUNNING and SUCCEEDED could not be serialized: the QUEUED record is still there, whole.
  EXPECT_EQ(*read_whole_file(file), first);
  v1::StoredJob stored;
  ASSERT_TRUE(stored.ParseFromString(first));
  EXPECT_EQ(stored.job().state(), v1::JOB_STATE_QUEUED);
}

TEST(JobRetention, AJobIsStoredDoneBeforeAWatcherSeesItDone) {
  // The final write is slowed down: a watcher told "done" before it landed would find the
  // RUNNING record on disk (and a crash then would turn the reported success into
  // "server restarted").
  testing::TempDir dir;
  JobRunnerOptions options;
  options.data_dir = dir.str();
  options.serialize = [](const google::protobuf::MessageLite& message) -> StatusOr<std::string> {
    const auto& stored = static_cast<const v1::StoredJob&>(message);
    if (stored.job().done()) std::this_thread::sleep_for(200ms);
    return serialize_message(message);
  };
  WorkerPool pool(1, 4);
  auto runner = std::move(JobRunner::open(pool, options)).value();
  auto job = runner->start(new_id(), {}, quick_task());
  ASSERT_TRUE(job.ok());
  const v1::Job done = wait_done(*runner, job->id(), kDefaultTenant);
  ASSERT_EQ(done.state(), v1::JOB_STATE_SUCCEEDED);
  v1::StoredJob stored;
  ASSERT_TRUE(stored.ParseFromString(*read_whole_file(dir.path() / "jobs" / (job->id() + ".pb"))));
  EXPECT_EQ(stored.job().state(), v1::JOB_STATE_SUCCEEDED);
  EXPECT_EQ(stored.job().updated_unix_ms(), done.updated_unix_ms());
  pool.stop();
}

TEST(JobRetention, UnreadableFilesAreMovedAside) {
  testing::TempDir dir;
  std::filesystem::create_directories(dir.path() / "jobs");
  const std::string bad = new_job_id(new_id());
  ASSERT_TRUE(write_file_atomically(dir.path() / "jobs" / (bad + ".pb"), "\xff\xff garbage").ok());
  // A good record under another job's name is not that job either.
  v1::StoredJob stored;
  stored.mutable_job()->set_id(new_job_id(new_id()));
  const std::string misnamed = new_job_id(new_id());
  ASSERT_TRUE(write_message_atomically(dir.path() / "jobs" / (misnamed + ".pb"), stored).ok());
  WorkerPool pool(1, 4);
  auto runner = std::move(JobRunner::open(pool, {dir.str()})).value();
  EXPECT_EQ(runner->size(), 0);
  for (const std::string& id : {bad, misnamed}) {
    EXPECT_FALSE(std::filesystem::exists(dir.path() / "jobs" / (id + ".pb"))) << id;
    EXPECT_TRUE(std::filesystem::exists(dir.path() / "jobs" / (id + ".pb.corrupt"))) << id;
  }
  pool.stop();
}

}  // namespace
}  // namespace modalfold::server
