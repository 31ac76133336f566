// The job runner with fake tasks (no core): states, watch, cancellation, failures, restart.

#include "server/job_runner.h"

#include <gtest/gtest.h>

#include <future>
#include <stdexcept>
#include <thread>

#include "modalfold/v1/storage.pb.h"
#include "server/durable_file.h"
#include "server/ids.h"
#include "test_support.h"

namespace modalfold::server {
namespace {

using namespace std::chrono_literals;

/// Waits until the job is done; returns its final state.
v1::Job wait_until_done(JobRunner& runner, const std::string& id) {
  std::uint64_t seen = 0;
  for (int i = 0; i < 500; ++i) {
    auto watch = runner.wait_for_change(id, seen, 20ms);
    EXPECT_TRUE(watch.ok());
    if (watch->job.done()) return watch->job;
    seen = watch->version;
  }
  ADD_FAILURE() << "job " << id << " did not finish";
  return {};
}

/// A task that reports `iterations` iterations, waiting `pause` between them, and stops
/// when cancelled.
/// A rigid transform's parameters (translation, rotation vector), as design jobs report them.
constexpr int kRigidParameterCount = 6;

JobTask counting_task(int iterations, std::chrono::milliseconds pause = 0ms) {
  return [=](JobContext& job) -> StatusOr<v1::DesignResult> {
    for (int i = 1; i <= iterations; ++i) {
      if (job.cancelled()) return cancelled("design cancelled");
      v1::DesignIteration it;
      it.set_iteration(i);
      it.set_objective(1.0 / i);
      for (int k = 0; k < kRigidParameterCount; ++k) it.add_rigid_parameters(i + 0.1 * k);
      job.add_iteration(it);
      std::this_thread::sleep_for(pause);
    }
    v1::DesignResult result;
    result.set_iterations(iterations);
    result.set_stop_reason("converged");
    return result;
  };
}

TEST(JobRunner, RunsToSuccessAndWatchSeesEveryChange) {
  WorkerPool pool(1, 4);
  auto runner = JobRunner::open(pool, {});
  ASSERT_TRUE(runner.ok());
  auto job = (*runner)->start("s1", v1::DesignSpec(), counting_task(3, 5ms));
  ASSERT_TRUE(job.ok());
  EXPECT_EQ(job->state(), v1::JOB_STATE_QUEUED);
  std::vector<v1::JobState> states;
  std::uint64_t seen = 0;
  v1::Job last;
  while (!last.done()) {
    auto watch = (*runner)->wait_for_change(job->id(), seen, 1s);
    ASSERT_TRUE(watch.ok());
    if (watch->version == seen) continue;
    seen = watch->version;
    last = watch->job;
    states.push_back(last.state());
  }
  EXPECT_EQ(last.state(), v1::JOB_STATE_SUCCEEDED);
  EXPECT_EQ(last.history_size(), 3);
  EXPECT_EQ(last.result().stop_reason(), "converged");
  EXPECT_EQ(states.back(), v1::JOB_STATE_SUCCEEDED);
  EXPECT_GE(states.size(), 2u);
  pool.stop();
}

TEST(JobRunner, CancelQueuedAndRunning) {
  WorkerPool pool(1, 4);
  auto runner = std::move(JobRunner::open(pool, {})).value();
  auto running = runner->start("s1", {}, counting_task(100000, 1ms));
  auto queued = runner->start("s1", {}, counting_task(1));
  ASSERT_TRUE(running.ok() && queued.ok());
  // Running and past its first iteration: cancelling earlier would leave no iterate to keep.
  ASSERT_TRUE(testing::eventually(
      [&] {
        const auto job = runner->get(running->id());
        return job->state() == v1::JOB_STATE_RUNNING && job->history_size() > 0;
      },
      5s));

  auto cancelled_queued = runner->cancel(queued->id());
  ASSERT_TRUE(cancelled_queued.ok());
  EXPECT_EQ(cancelled_queued->state(), v1::JOB_STATE_CANCELLED);
  EXPECT_TRUE(cancelled_queued->done());

  ASSERT_TRUE(runner->cancel(running->id()).ok());
  const v1::Job done = wait_until_done(*runner, running->id());
  EXPECT_EQ(done.state(), v1::JOB_STATE_CANCELLED);
  EXPECT_EQ(done.error(), "cancelled by CancelJob");
  EXPECT_LT(done.history_size(), 100000);
  // The result is the last iterate reported (it used to be empty: "objective 0").
  ASSERT_GT(done.history_size(), 0);
  const v1::DesignIteration& last = done.history(done.history_size() - 1);
  EXPECT_EQ(done.result().objective(), last.objective());
  EXPECT_EQ(done.result().iterations(), last.iteration());
  ASSERT_EQ(done.result().rigid_parameters_size(), kRigidParameterCount);
  for (int k = 0; k < kRigidParameterCount; ++k) {
    EXPECT_EQ(done.result().rigid_parameters(k), last.rigid_parameters(k));
  }
  EXPECT_EQ(done.result().rigid_parameters(0), last.iteration());
  EXPECT_EQ(done.result().initial_objective(), 1.0);
  EXPECT_EQ(done.result().stop_reason(), "cancelled");
  EXPECT_EQ(runner->cancel("0123456789abcdef0123456789abcdef").status().code(),
            StatusCode::kNotFound);
  pool.stop();
}

TEST(JobRunner, TimeLimitEndsAJobDeadlineExceededKeepingItsLastIterate) {
  WorkerPool pool(1, 4);
  JobRunnerOptions options;
  options.max_duration = 100ms;
  auto runner = JobRunner::open(pool, options);
  ASSERT_TRUE(runner.ok());
  const auto start = std::chrono::steady_clock::now();
  auto job = (*runner)->start("s1", v1::DesignSpec(), counting_task(100000, 5ms));
  ASSERT_TRUE(job.ok());
  const v1::Job done = wait_until_done(**runner, job->id());
  EXPECT_LT(std::chrono::steady_clock::now() - start, modalfold::testing::scaled(5s));
  EXPECT_EQ(done.state(), v1::JOB_STATE_FAILED);
  EXPECT_EQ(done.error_code(), "DEADLINE_EXCEEDED");
  EXPECT_NE(done.error().find("--max-job-seconds"), std::string::npos) << done.error();
  ASSERT_GT(done.history_size(), 0);
  EXPECT_EQ(done.result().stop_reason(), "deadline exceeded");
  EXPECT_EQ(done.result().iterations(), done.history(done.history_size() - 1).iteration());
}

TEST(JobRunner, FailuresAndExceptionsBecomeFailedJobs) {
  WorkerPool pool(1, 4);
  auto runner = std::move(JobRunner::open(pool, {})).value();
  auto failing = runner->start("s1", {}, [](JobContext&) -> StatusOr<v1::DesignResult> {
    return numerical_failure("Newton diverged");
  });
  auto throwing = runner->start("s1", {}, [](JobContext&) -> StatusOr<v1::DesignResult> {
    throw std::runtime_error("out of cheese");
  });
  auto rejecting = runner->start("s1", {}, [](JobContext&) -> StatusOr<v1::DesignResult> {
    return invalid_argument("initial_coefficients: too large");
  });
  const v1::Job failed = wait_until_done(*runner, failing->id());
  EXPECT_EQ(failed.error(), "NUMERICAL_FAILURE: Newton diverged");
  EXPECT_EQ(failed.error_code(), "NUMERICAL_FAILURE");
  const v1::Job thrown = wait_until_done(*runner, throwing->id());
  EXPECT_EQ(thrown.state(), v1::JOB_STATE_FAILED);
  EXPECT_NE(thrown.error().find("out of cheese"), std::string::npos);
  EXPECT_EQ(thrown.error_code(), "INTERNAL");
  // Bad input found inside the job is told apart from a numerical failure.
  const v1::Job rejected = wait_until_done(*runner, rejecting->id());
  EXPECT_EQ(rejected.state(), v1::JOB_STATE_FAILED);
  EXPECT_EQ(rejected.error_code(), "INVALID_ARGUMENT");
  pool.stop();
}

TEST(JobRunner, FullQueueIsResourceExhausted) {
  WorkerPool pool(1, 1);
  auto runner = std::move(JobRunner::open(pool, {})).value();
  std::promise<void> release;
  std::shared_future<void> gate = release.get_future().share();
  const auto blocking = [gate](JobContext&) -> StatusOr<v1::DesignResult> {
    gate.wait();
    return v1::DesignResult();
  };
  auto first = runner->start("s", {}, blocking);
  ASSERT_TRUE(testing::eventually([&] { return pool.running() == 1; }, 5s));
  auto second = runner->start("s", {}, blocking);
  auto third = runner->start("s", {}, blocking);
  EXPECT_TRUE(first.ok() && second.ok());
  EXPECT_EQ(third.status().code(), StatusCode::kResourceExhausted);
  std::string next;
  EXPECT_EQ(runner->list("", 0, "", &next).size(), 2u);  // the rejected job is not kept
  release.set_value();
  pool.stop();
}

TEST(JobRunner, ListPagesInCreationOrder) {
  WorkerPool pool(2, 16);
  auto runner = std::move(JobRunner::open(pool, {})).value();
  std::vector<std::string> ids;
  for (int i = 0; i < 5; ++i) {
    ids.push_back(runner->start(i % 2 ? "odd" : "even", {}, counting_task(1))->id());
    std::this_thread::sleep_for(2ms);  // distinct creation stamps
  }
  std::string next;
  auto page = runner->list("", 2, "", &next);
  ASSERT_EQ(page.size(), 2u);
  EXPECT_EQ(page[0].id(), ids[0]);
  EXPECT_EQ(next, ids[1]);
  page = runner->list("", 2, next, &next);
  EXPECT_EQ(page[0].id(), ids[2]);
  page = runner->list("", 2, next, &next);
  EXPECT_EQ(page.size(), 1u);
  EXPECT_TRUE(next.empty());
  EXPECT_EQ(runner->list("odd", 0, "", &next).size(), 2u);
  pool.stop();
}

TEST(JobRunner, JobIdsStartWithTheirSessionsId) {
  WorkerPool pool(1, 4);
  auto runner = std::move(JobRunner::open(pool, {})).value();
  const std::string session = new_id();
  auto first = runner->start(session, {}, counting_task(1));
  auto second = runner->start(session, {}, counting_task(1));
  ASSERT_TRUE(first.ok() && second.ok());
  EXPECT_NE(first->id(), second->id());
  for (const v1::Job* job : {&*first, &*second}) {
    EXPECT_TRUE(is_valid_job_id(job->id())) << job->id();
    EXPECT_EQ(session_of_job_id(job->id()), session) << job->id();
  }
  // Nothing but "<32 hex>-<32 hex>" names a session.
  for (const std::string& bad : {session, session + "-", session + "-" + session + "0",
                                 std::string(32, 'A') + "-" + session, session + "_" + session}) {
    EXPECT_FALSE(is_valid_job_id(bad)) << bad;
    EXPECT_TRUE(session_of_job_id(bad).empty()) << bad;
  }
  wait_until_done(*runner, first->id());
  wait_until_done(*runner, second->id());
  pool.stop();
}

TEST(JobRunner, RestartMarksUnfinishedJobsFailed) {
  testing::TempDir dir;
  std::string finished_id, running_id;
  {
    WorkerPool pool(1, 4);
    auto runner = std::move(JobRunner::open(pool, {dir.str()})).value();
    auto finished = runner->start(new_id(), {}, counting_task(2));
    finished_id = finished->id();
    wait_until_done(*runner, finished_id);
    // Simulate a crash mid-run: a RUNNING job on disk that no process runs any more.
    v1::Job running;
    running_id = "0123456789abcdef0123456789abcdef";
    running.set_id(running_id);
    running.set_state(v1::JOB_STATE_RUNNING);
    ASSERT_TRUE(write_file_atomically(dir.path() / "jobs" / (running_id + ".pb"),
                                      running.SerializeAsString())
                    .ok());
    // And a corrupt file, which must be moved aside (JobRetention.UnreadableFilesAreMovedAside).
    ASSERT_TRUE(write_file_atomically(dir.path() / "jobs" / "fedcba9876543210fedcba9876543210.pb",
                                      "\xff\xff garbage")
                    .ok());
    pool.stop();
  }
  WorkerPool pool(1, 4);
  auto runner = std::move(JobRunner::open(pool, {dir.str()})).value();
  auto finished = runner->get(finished_id);
  ASSERT_TRUE(finished.ok());
  EXPECT_EQ(finished->state(), v1::JOB_STATE_SUCCEEDED);
  EXPECT_EQ(finished->history_size(), 2);
  auto interrupted = runner->get(running_id);
  ASSERT_TRUE(interrupted.ok());
  EXPECT_EQ(interrupted->state(), v1::JOB_STATE_FAILED);
  EXPECT_EQ(interrupted->error(), "server restarted");
  EXPECT_EQ(interrupted->error_code(), "UNAVAILABLE");
  EXPECT_TRUE(interrupted->done());
  EXPECT_EQ(runner->get("fedcba9876543210fedcba9876543210").status().code(), StatusCode::kNotFound);
  // The FAILED state was written back, as a record with its tenant (the bare Job of an
  // older build was read as the default tenant's).
  v1::StoredJob on_disk;
  ASSERT_TRUE(
      on_disk.ParseFromString(*read_whole_file(dir.path() / "jobs" / (running_id + ".pb"))));
  EXPECT_EQ(on_disk.job().state(), v1::JOB_STATE_FAILED);
  EXPECT_EQ(on_disk.tenant(), kDefaultTenant);
  pool.stop();
}

}  // namespace
}  // namespace modalfold::server
