// A restart's cost is bounded by the retained job records, not by history, measured as
// memory: many start+cancel (and some delete) cycles of design jobs whose records are large
// (a target mesh each), then a restart on the same data dir; the restarted daemon's peak RSS
// stays under a bound derived from the retention cap (--max-jobs-per-tenant), far below what
// loading every record of the history would take.

#include <gtest/gtest.h>

#include <csignal>
#include <fstream>
#include <string>

#include "daemon_process.h"
#include "test_server.h"

namespace modalfold::server {
namespace {

using namespace std::chrono_literals;

constexpr int kCycles = 40;
constexpr int kDeleteEvery = 4;
constexpr int kJobCap = 4;   ///< --max-jobs-per-tenant
constexpr int kCells = 150;  ///< the session's sheet: its target mesh is ~0.55 MB a record
/// A record held in memory costs at most this many times its file (the parsed message, the
/// Job copy served to callers, the allocator's slack).
constexpr int kMemoryPerRecordByte = 4;
/// What a restart's peak may exceed a fresh daemon's by besides the records: the allocator's
/// noise and the touch log.
constexpr std::int64_t kSlack = 16 << 20;

std::int64_t bytes_in(const std::filesystem::path& dir) {
  std::int64_t bytes = 0;
  if (!std::filesystem::exists(dir)) return 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) bytes += entry.file_size();
  return bytes;
}

/// A design job on `session` whose spec carries the session's mesh as its target.
v1::StartDesignJobRequest big_job(const v1::Session& session, const v1::InlineMesh& target) {
  v1::StartDesignJobRequest request;
  request.set_session_id(session.id());
  request.mutable_spec()->add_modes(6);
  *request.mutable_spec()->mutable_objective()->mutable_target_mesh() = target;
  return request;
}

TEST(RestartMemory, StartCancelCyclesLeaveARestartBoundedByTheRetentionCap) {
  testing::TempDir dir;
  const std::string data = (dir.path() / "data").string();
  const std::vector<std::string> args = {"--listen",
                                         "127.0.0.1:0",
                                         "--data-dir",
                                         data,
                                         "--workers",
                                         "1",
                                         "--max-jobs-per-tenant",
                                         std::to_string(kJobCap),
                                         "--max-vertices",
                                         "30000"};
  std::int64_t fresh_peak = 0;
  std::int64_t history_bytes = 0;
  {
    testing::Daemon daemon(args, dir.path() / "first.log");
    ASSERT_NE(daemon.port(), 0) << testing::text_of(dir.path() / "first.log");
    fresh_peak = testing::peak_rss_bytes(daemon.pid());
    auto stub = daemon.stub();
    v1::CreateSessionRequest create;
    *create.mutable_scene() = testing::small_scene(kCells);
    v1::Session session;
    ASSERT_TRUE(stub->CreateSession(testing::context(30s).get(), create, &session).ok());
    // The target: the session's own vertices, lifted (same connectivity).
    v1::InlineMesh target;
    for (int j = 0; j <= kCells; ++j) {
      for (int i = 0; i <= kCells; ++i) {
        for (double value : {0.002 * i, 0.002 * j, 0.01}) target.add_vertices(value);
      }
    }
    // Its modes cached first: each job then starts with its first solve, which it stops in.
    v1::ComputeModesRequest modes;
    modes.set_session_id(session.id());
    modes.set_count(8);
    auto modes_ctx = testing::context(120s);
    ASSERT_TRUE(testing::read_all(*stub->ComputeModes(modes_ctx.get(), modes)).status.ok());
    const v1::StartDesignJobRequest request = big_job(session, target);
    for (int cycle = 0; cycle < kCycles; ++cycle) {
      v1::Job job;
      const grpc::Status started = stub->StartDesignJob(testing::context(30s).get(), request, &job);
      ASSERT_TRUE(started.ok()) << cycle << ": " << started.error_message();
      history_bytes += static_cast<std::int64_t>(request.ByteSizeLong());
      v1::CancelJobRequest cancel;
      cancel.set_job_id(job.id());
      v1::Job cancelled;
      ASSERT_TRUE(stub->CancelJob(testing::context(30s).get(), cancel, &cancelled).ok()) << cycle;
      // Wait for its end, so that the cap may drop it once it is done.
      v1::GetJobRequest get;
      get.set_job_id(job.id());
      ASSERT_TRUE(testing::eventually(
          [&] {
            v1::Job seen;
            return stub->GetJob(testing::context(10s).get(), get, &seen).ok() && seen.done();
          },
          30s))
          << cycle;
      if (cycle % kDeleteEvery == 0) {
        v1::DeleteJobRequest remove;
        remove.set_job_id(job.id());
        v1::DeleteJobResponse removed;
        EXPECT_TRUE(stub->DeleteJob(testing::context(10s).get(), remove, &removed).ok()) << cycle;
      }
      ASSERT_LE(
          std::distance(std::filesystem::directory_iterator(std::filesystem::path(data) / "jobs"),
                        std::filesystem::directory_iterator()),
          kJobCap + 1)
          << cycle;  // + 1: a temp file of a write in progress
    }
    // The restart then loads the job records alone (the session's Sheet would outweigh them).
    v1::DeleteSessionRequest remove_session;
    remove_session.set_session_id(session.id());
    v1::DeleteSessionResponse removed_session;
    ASSERT_TRUE(
        stub->DeleteSession(testing::context(10s).get(), remove_session, &removed_session).ok());
    daemon.kill(SIGKILL);
  }
  const std::int64_t retained_bytes = bytes_in(std::filesystem::path(data) / "jobs");
  const std::int64_t record_bytes = history_bytes / kCycles;
  ASSERT_LE(retained_bytes, kJobCap * record_bytes * 11 / 10);  // on disk: the cap, not history

  testing::Daemon restarted(args, dir.path() / "restart.log");
  ASSERT_NE(restarted.port(), 0) << testing::text_of(dir.path() / "restart.log");
  v1::ListJobsRequest list;
  v1::ListJobsResponse jobs;
  ASSERT_TRUE(restarted.stub()->ListJobs(testing::context(30s).get(), list, &jobs).ok());
  EXPECT_LE(jobs.jobs_size(), kJobCap);
  const std::int64_t restart_peak = testing::peak_rss_bytes(restarted.pid());
  const std::int64_t bound = fresh_peak + kMemoryPerRecordByte * kJobCap * record_bytes + kSlack;
  RecordProperty("fresh_peak_bytes", std::to_string(fresh_peak));
  RecordProperty("restart_peak_bytes", std::to_string(restart_peak));
  RecordProperty("bound_bytes", std::to_string(bound));
  RecordProperty("history_bytes", std::to_string(history_bytes));
  std::printf("fresh peak %lld, restart peak %lld, bound %lld, history %lld, retained %lld bytes\n",
              static_cast<long long>(fresh_peak), static_cast<long long>(restart_peak),
              static_cast<long long>(bound), static_cast<long long>(history_bytes),
              static_cast<long long>(retained_bytes));
  EXPECT_LT(restart_peak, bound);
  // The bound tells: loading the whole history would cost more than it allows.
  EXPECT_GT(fresh_peak + kMemoryPerRecordByte * history_bytes / 2, bound);
}

}  // namespace
}  // namespace modalfold::server
