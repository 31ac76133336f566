// kill -9 under load: modalfoldd serves several clients (sessions created and deleted, modes,
// streamed extrapolations, design jobs watched or cancelled) and is killed with SIGKILL at
// seeded random moments, then restarted on the same data dir. After every restart everything
// the daemon acknowledged before a kill must be there: each session answers (with the modes
// it reported computed), each deleted session stays deleted, each job is done — with its
// result, or failed "server restarted" with its last stored state; one a client was told is
// done, in that state — and nothing in the data dir is a temp file or a file moved aside as
// corrupt.
//
// Bounded: kKills rounds of at most kMaxRoundMs of load each, every call under a deadline.
// With MODALFOLD_RELIABILITY_DOC=FILE the figures go into FILE's "faults" section.

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <mutex>
#include <random>
#include <set>
#include <thread>

#include "bench/doc_section.h"
#include "daemon_process.h"
#include "server/durable_file.h"
#include "test_server.h"

namespace modalfold::server {
namespace {

using namespace std::chrono_literals;

constexpr int kKills = 20;
constexpr int kClients = 3;
constexpr unsigned kSeed = 26;
/// The load runs this long (uniformly drawn, seeded) before each kill.
constexpr int kMinRoundMs = 30;
constexpr int kMaxRoundMs = 300;
/// Per-call deadline: a call to a killed daemon fails at once, this only bounds a stuck one.
constexpr auto kCallDeadline = 10s;
/// Sessions a client keeps besides its home session before it deletes one.
constexpr std::size_t kSpareSessions = 2;
constexpr int kModes = 8;

/// What the daemon acknowledged, over all its lives.
struct Ledger {
  std::mutex mutex;
  std::map<std::string, int> sessions;  ///< id -> modes reported computed (0: none yet)
  std::set<std::string> deleted_sessions;
  std::set<std::string> jobs;
  /// Jobs a client was told are done (by WatchJob or CancelJob): id -> that state.
  std::map<std::string, v1::JobState> jobs_seen_done;
};

/// Totals of what the checks after the restarts covered.
struct Checked {
  int starts = 0;
  int sessions = 0;
  int sessions_with_modes = 0;
  int deleted_sessions = 0;
  std::map<std::string, int> jobs_by_outcome;  ///< "SUCCEEDED", "CANCELLED", "interrupted", ...
  int jobs_seen_done = 0;  ///< of the jobs, those a client was told are done: found as told
  int files = 0;
  int calls_in_flight_at_kills = 0;
};

/// One client's load on the daemon of this round: random calls until `stop`.
class LoadClient {
 public:
  LoadClient(Ledger& ledger, std::string home, unsigned seed)
      : ledger_(ledger), home_(std::move(home)), random_(seed) {}

  void run(const std::string& target, const std::atomic<bool>& stop, std::atomic<int>& in_flight) {
    auto stub =
        v1::ModalFold::NewStub(grpc::CreateChannel(target, grpc::InsecureChannelCredentials()));
    while (!stop.load()) {
      ++in_flight;
      one_call(*stub);
      --in_flight;
    }
  }

 private:
  void one_call(v1::ModalFold::Stub& stub) {
    switch (std::uniform_int_distribution<int>(0, 5)(random_)) {
      case 0:
        create(stub);
        break;
      case 1:
        modes(stub);
        break;
      case 2:
        extrapolate(stub);
        break;
      case 3:
        design(stub, /*watch=*/true);
        break;
      case 4:
        design(stub, /*watch=*/false);
        break;
      default:
        delete_spare(stub);
        break;
    }
  }

  void create(v1::ModalFold::Stub& stub) {
    v1::CreateSessionRequest request;
    *request.mutable_scene() = testing::small_scene(3);
    v1::Session session;
    if (!stub.CreateSession(testing::context(kCallDeadline).get(), request, &session).ok()) return;
    spares_.push_back(session.id());
    std::lock_guard lock(ledger_.mutex);
    ledger_.sessions[session.id()] = 0;
  }

  void modes(v1::ModalFold::Stub& stub) {
    v1::ComputeModesRequest request;
    request.set_session_id(home_);
    request.set_count(kModes);
    auto ctx = testing::context(kCallDeadline);
    auto result = testing::read_all(*stub.ComputeModes(ctx.get(), request));
    if (!result.status.ok() || result.events.empty() || !result.events.back().has_result()) return;
    std::lock_guard lock(ledger_.mutex);
    ledger_.sessions[home_] = std::max(ledger_.sessions[home_], kModes);
  }

  void extrapolate(v1::ModalFold::Stub& stub) {
    auto ctx = testing::context(kCallDeadline);
    (void)testing::read_all(*stub.Extrapolate(ctx.get(), testing::extrapolate_request(home_)));
  }

  void design(v1::ModalFold::Stub& stub, bool watch) {
    const v1::StartDesignJobRequest request = testing::design_request(home_);
    v1::Job job;
    if (!stub.StartDesignJob(testing::context(kCallDeadline).get(), request, &job).ok()) return;
    {
      std::lock_guard lock(ledger_.mutex);
      ledger_.jobs.insert(job.id());
    }
    if (watch) {
      v1::WatchJobRequest watch_request;
      watch_request.set_job_id(job.id());
      auto ctx = testing::context(kCallDeadline);
      const auto updates = testing::read_all(*stub.WatchJob(ctx.get(), watch_request));
      if (!updates.events.empty() && updates.events.back().done()) seen_done(updates.events.back());
    } else {
      v1::CancelJobRequest cancel;
      cancel.set_job_id(job.id());
      v1::Job cancelled;
      if (stub.CancelJob(testing::context(kCallDeadline).get(), cancel, &cancelled).ok() &&
          cancelled.done()) {
        seen_done(cancelled);
      }
    }
  }

  void seen_done(const v1::Job& job) {
    std::lock_guard lock(ledger_.mutex);
    ledger_.jobs_seen_done[job.id()] = job.state();
  }

  void delete_spare(v1::ModalFold::Stub& stub) {
    if (spares_.size() <= kSpareSessions) return create(stub);
    v1::DeleteSessionRequest request;
    request.set_session_id(spares_.front());
    v1::DeleteSessionResponse response;
    const grpc::Status status =
        stub.DeleteSession(testing::context(kCallDeadline).get(), request, &response);
    std::lock_guard lock(ledger_.mutex);
    // Cut off by the kill, the delete may or may not have happened: neither is asserted.
    ledger_.sessions.erase(request.session_id());
    if (status.ok()) ledger_.deleted_sessions.insert(request.session_id());
    spares_.erase(spares_.begin());
  }

  Ledger& ledger_;
  const std::string home_;
  std::mt19937 random_;
  std::vector<std::string> spares_;
};

/// Every file under the data dir: none unfinished, none moved aside.
void check_files(const std::filesystem::path& dir, Checked& checked) {
  for (const auto& entry : std::filesystem::recursive_directory_iterator(dir)) {
    if (!entry.is_regular_file()) continue;
    const std::string name = entry.path().filename().string();
    if (name.ends_with(".log")) continue;  // the daemons' stderr, and the touch log
    ++checked.files;
    EXPECT_FALSE(is_temp_file(entry.path())) << entry.path();
    EXPECT_EQ(name.find(".corrupt"), std::string::npos) << entry.path();
  }
}

void check_acknowledged(v1::ModalFold::Stub& stub, Ledger& ledger, Checked& checked) {
  std::lock_guard lock(ledger.mutex);
  for (const auto& [id, modes] : ledger.sessions) {
    v1::GetSessionRequest request;
    request.set_session_id(id);
    v1::Session session;
    const grpc::Status status = stub.GetSession(testing::context().get(), request, &session);
    ASSERT_TRUE(status.ok()) << "session " << id << " lost: " << status.error_message();
    ++checked.sessions;
    if (modes == 0) continue;
    ASSERT_GE(session.cached_modes().count("lumped") ? session.cached_modes().at("lumped") : 0,
              modes)
        << "session " << id << " lost its modes";
    const std::string mode = testing::get_mode_bytes(stub, id, kModes - 1);
    EXPECT_FALSE(mode.empty()) << id;
    ++checked.sessions_with_modes;
  }
  for (const auto& id : ledger.deleted_sessions) {
    v1::GetSessionRequest request;
    request.set_session_id(id);
    v1::Session session;
    EXPECT_EQ(stub.GetSession(testing::context().get(), request, &session).error_code(),
              grpc::StatusCode::NOT_FOUND)
        << "deleted session " << id << " came back";
    ++checked.deleted_sessions;
  }
  for (const auto& id : ledger.jobs) {
    v1::GetJobRequest request;
    request.set_job_id(id);
    v1::Job job;
    const grpc::Status status = stub.GetJob(testing::context().get(), request, &job);
    ASSERT_TRUE(status.ok()) << "job " << id << " lost: " << status.error_message();
    ASSERT_TRUE(job.done()) << "job " << id << " not done after a restart: " << job.state();
    if (const auto seen = ledger.jobs_seen_done.find(id); seen != ledger.jobs_seen_done.end()) {
      EXPECT_EQ(job.state(), seen->second)
          << "job " << id << " was reported done as " << v1::JobState_Name(seen->second)
          << ", found " << v1::JobState_Name(job.state()) << ": " << job.error();
      ++checked.jobs_seen_done;
    }
    std::string outcome = v1::JobState_Name(job.state());
    if (job.state() == v1::JOB_STATE_SUCCEEDED) {
      EXPECT_EQ(job.result().coefficients_size(), 2) << id;
      EXPECT_FALSE(job.result().stop_reason().empty()) << id;
    } else if (job.state() == v1::JOB_STATE_FAILED) {
      EXPECT_FALSE(job.error_code().empty()) << id;
      if (job.error() == "server restarted") {
        EXPECT_EQ(job.error_code(), "UNAVAILABLE") << id;
        // Its last stored state: the spec it was started with, whatever history was stored.
        EXPECT_EQ(job.spec().modes_size(), 2) << id;
        outcome = "interrupted";
      }
    } else {
      EXPECT_EQ(job.state(), v1::JOB_STATE_CANCELLED) << id;
    }
    ++checked.jobs_by_outcome[outcome];
  }
}

std::string figures(const Checked& checked) {
  std::string jobs;
  int job_checks = 0;
  for (const auto& [outcome, count] : checked.jobs_by_outcome) {
    jobs += fmt::format("{}{} {}", jobs.empty() ? "" : ", ", count, outcome);
    job_checks += count;
  }
  return fmt::format(
      "### kill -9 under load (`server_fault_test`, KillUnderLoad)\n\n"
      "{} clients (sessions created and deleted, modes, streamed extrapolations, design jobs "
      "watched or cancelled) against one daemon, killed with SIGKILL after a seeded random "
      "{}–{} ms of load (seed {}), restarted on the same data dir.\n\n"
      "| figure | value |\n|---|---|\n"
      "| kills survived | {} |\n"
      "| starts (each one served) | {} |\n"
      "| calls in flight at the kills | {} |\n"
      "| acknowledged sessions found answering (checks, over all restarts) | {} |\n"
      "| of them with their reported modes, GetMode answering | {} |\n"
      "| acknowledged deletes still deleted (checks) | {} |\n"
      "| acknowledged jobs found done (checks) | {} ({}) |\n"
      "| of them reported done to a client, found in that state | {} |\n"
      "| files checked: no temp file, none moved aside as corrupt | {} |\n",
      kClients, kMinRoundMs, kMaxRoundMs, kSeed, kKills, checked.starts,
      checked.calls_in_flight_at_kills, checked.sessions, checked.sessions_with_modes,
      checked.deleted_sessions, job_checks, jobs, checked.jobs_seen_done, checked.files);
}

TEST(KillUnderLoad, EverythingAcknowledgedSurvivesSigkill) {
  testing::TempDir dir;
  const std::filesystem::path data = dir.path() / "data";
  const std::vector<std::string> args = {"--listen",
                                         "127.0.0.1:0",
                                         "--data-dir",
                                         data.string(),
                                         "--workers",
                                         "2",
                                         "--max-sessions",
                                         "1000",
                                         "--max-jobs-per-tenant",
                                         "0",
                                         "--max-queued-jobs",
                                         "1000"};
  Ledger ledger;
  Checked checked;
  std::mt19937 random(kSeed);
  std::vector<LoadClient> clients;
  for (int round = 0; round <= kKills; ++round) {
    testing::Daemon daemon(args, dir.path() / fmt::format("daemon-{}.log", round));
    ASSERT_NE(daemon.port(), 0) << "start " << round << " failed:\n"
                                << testing::text_of(dir.path() /
                                                    fmt::format("daemon-{}.log", round));
    ++checked.starts;
    auto stub = daemon.stub();
    check_acknowledged(*stub, ledger, checked);
    check_files(data, checked);
    if (::testing::Test::HasFatalFailure()) return;
    if (round == kKills) break;
    if (clients.empty()) {
      for (int c = 0; c < kClients; ++c) {
        const std::string home = testing::create_session(*stub, testing::small_scene(4)).id();
        ASSERT_FALSE(home.empty());
        {
          std::lock_guard lock(ledger.mutex);
          ledger.sessions[home] = 0;
        }
        clients.emplace_back(ledger, home, kSeed + 1 + c);
      }
    }
    std::atomic<bool> stop{false};
    std::atomic<int> in_flight{0};
    std::vector<std::thread> threads;
    for (auto& client : clients) {
      threads.emplace_back([&, target = daemon.target()] { client.run(target, stop, in_flight); });
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(
        std::uniform_int_distribution<int>(kMinRoundMs, kMaxRoundMs)(random)));
    checked.calls_in_flight_at_kills += in_flight.load();
    daemon.kill(SIGKILL);
    stop = true;
    for (auto& thread : threads) thread.join();
  }
  const std::string text = figures(checked);
  std::printf("%s", text.c_str());
  if (const char* doc = std::getenv("MODALFOLD_RELIABILITY_DOC")) {
    EXPECT_TRUE(bench::replace_doc_section(doc, "faults-kill", text).ok());
  }
}

}  // namespace
}  // namespace modalfold::server
