// A data dir that can no longer be written: full (a file-size limit on the daemon, so every
// write fails with EFBIG as on a full disk; and a real full file system, a small tmpfs filled
// to its last byte: ENOSPC) or read-only (a running daemon's directories made
// immutable; a daemon started on a read-only bind mount in its own mount namespace). New
// records are refused with a clear status (RESOURCE_EXHAUSTED / FAILED_PRECONDITION), nothing
// already stored is lost, and the daemon keeps serving everything that needs no write; a
// restart finds the data dir whole.
//
// With MODALFOLD_RELIABILITY_DOC=FILE what ran goes into FILE's "faults-disk-full",
// "faults-no-space" and "faults-read-only" sections.

#include <gtest/gtest.h>
#include <sys/resource.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <fstream>

#include "bench/doc_section.h"
#include "daemon_process.h"
#include "server/durable_file.h"
#include "test_server.h"

namespace modalfold::server {
namespace {

using namespace std::chrono_literals;

/// Below any record's size and the touch log's: every write of the daemon fails.
constexpr unsigned long long kFullDiskBytes = 64;
constexpr int kStoredModes = 10;
/// The small file system: room for the records store_some() writes (a few hundred KiB) and
/// little more, so that filling it costs nothing.
constexpr unsigned long long kSmallFilesystemBytes = 4ull << 20;

std::vector<std::string> daemon_args(const std::filesystem::path& data) {
  return {"--listen", "127.0.0.1:0", "--data-dir", data.string(), "--workers", "2"};
}

/// chattr +i (or -i) on the directories the daemon writes its records in.
bool set_immutable_tree(const std::filesystem::path& data, bool immutable) {
  bool done = true;
  for (const char* sub : {"sessions", "jobs"})
    done = testing::set_immutable(data / sub, immutable) && done;
  return done;
}

/// What was stored before the fault, to find again after it.
struct Stored {
  std::string session;  ///< with kModes modes at least
  int cached_modes = 0;
  std::string mode_bytes;  ///< of mode kModes - 1
  std::string spare;       ///< a session without modes
  std::string job;         ///< done
};

Stored store_some(v1::ModalFold::Stub& stub) {
  Stored stored;
  stored.session = testing::create_session(stub, testing::small_scene(5)).id();
  stored.spare = testing::create_session(stub, testing::small_scene(3)).id();
  EXPECT_TRUE(testing::compute_modes(stub, stored.session, kStoredModes).status.ok());
  v1::Job job;
  EXPECT_TRUE(
      stub.StartDesignJob(testing::context().get(), testing::design_request(stored.session), &job)
          .ok());
  stored.job = job.id();
  v1::WatchJobRequest watch;
  watch.set_job_id(job.id());
  auto ctx = testing::context(60s);
  auto updates = testing::read_all(*stub.WatchJob(ctx.get(), watch));
  EXPECT_TRUE(updates.status.ok());
  EXPECT_TRUE(!updates.events.empty() && updates.events.back().state() == v1::JOB_STATE_SUCCEEDED);
  // The job may have computed more modes than kModes: what is cached now is what is stored.
  v1::GetSessionRequest get;
  get.set_session_id(stored.session);
  v1::Session session;
  EXPECT_TRUE(stub.GetSession(testing::context().get(), get, &session).ok());
  stored.cached_modes = session.cached_modes().at("lumped");
  EXPECT_GE(stored.cached_modes, kStoredModes);
  stored.mode_bytes = testing::get_mode_bytes(stub, stored.session, kStoredModes - 1);
  return stored;
}

/// Everything stored still answers, as it was.
void expect_served(v1::ModalFold::Stub& stub, const Stored& stored) {
  v1::GetSessionRequest get;
  get.set_session_id(stored.session);
  v1::Session session;
  ASSERT_TRUE(stub.GetSession(testing::context().get(), get, &session).ok());
  EXPECT_EQ(session.cached_modes().at("lumped"), stored.cached_modes);
  EXPECT_TRUE(testing::get_mode_bytes(stub, stored.session, kStoredModes - 1) == stored.mode_bytes)
      << "mode " << kStoredModes - 1 << " changed";
  auto cached = testing::compute_modes(stub, stored.session, kStoredModes);
  ASSERT_TRUE(cached.status.ok()) << cached.status.error_message();
  EXPECT_TRUE(cached.events.back().result().cached());
  auto ctx = testing::context();
  auto fold =
      testing::read_all(*stub.Extrapolate(ctx.get(), testing::extrapolate_request(stored.session)));
  EXPECT_TRUE(fold.status.ok()) << fold.status.error_message();
  v1::GetJobRequest job_request;
  job_request.set_job_id(stored.job);
  v1::Job job;
  ASSERT_TRUE(stub.GetJob(testing::context().get(), job_request, &job).ok());
  EXPECT_EQ(job.state(), v1::JOB_STATE_SUCCEEDED);
  EXPECT_EQ(job.result().coefficients_size(), 2);
}

/// New records are refused with `code`, naming why; nothing half-made stays.
void expect_refused(v1::ModalFold::Stub& stub, const Stored& stored, grpc::StatusCode code,
                    const std::string& why) {
  v1::CreateSessionRequest create;
  *create.mutable_scene() = testing::small_scene(3);
  v1::Session session;
  const grpc::Status created = stub.CreateSession(testing::context().get(), create, &session);
  EXPECT_EQ(created.error_code(), code) << created.error_message();
  EXPECT_NE(created.error_message().find("cannot store the session"), std::string::npos)
      << created.error_message();
  EXPECT_NE(created.error_message().find(why), std::string::npos) << created.error_message();
  v1::Job job;
  const grpc::Status started =
      stub.StartDesignJob(testing::context().get(), testing::design_request(stored.session), &job);
  EXPECT_EQ(started.error_code(), code) << started.error_message();
  EXPECT_NE(started.error_message().find("cannot store the job"), std::string::npos)
      << started.error_message();
  v1::ListSessionsResponse sessions;
  ASSERT_TRUE(stub.ListSessions(testing::context().get(), {}, &sessions).ok());
  EXPECT_EQ(sessions.sessions_size(), 2);
  v1::ListJobsResponse jobs;
  ASSERT_TRUE(stub.ListJobs(testing::context().get(), {}, &jobs).ok());
  EXPECT_EQ(jobs.jobs_size(), 1);
}

/// Modes of a session that has none are computed and served, though they cannot be stored.
void expect_modes_served_unstored(v1::ModalFold::Stub& stub, const std::string& session) {
  auto modes = testing::compute_modes(stub, session, kStoredModes);
  ASSERT_TRUE(modes.status.ok()) << modes.status.error_message();
  EXPECT_FALSE(modes.events.back().result().cached());
}

/// After the fault, a plain restart: what was stored is whole, no temp file, nothing corrupt.
/// `faults` and `data_seen_from_here`: where the data dir is not the test's to see (a
/// SmallFilesystem), the daemon's namespace and the path by which the test reaches its files.
void expect_whole_after_restart(const testing::TempDir& dir, const std::filesystem::path& data,
                                const Stored& stored, const std::string& log_name,
                                testing::DaemonFaults faults = {},
                                std::filesystem::path data_seen_from_here = {}) {
  testing::Daemon daemon(daemon_args(data), dir.path() / log_name, std::move(faults));
  ASSERT_NE(daemon.port(), 0) << testing::text_of(dir.path() / log_name);
  auto stub = daemon.stub();
  expect_served(*stub, stored);
  if (data_seen_from_here.empty()) data_seen_from_here = data;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(data_seen_from_here)) {
    EXPECT_FALSE(is_temp_file(entry.path())) << entry.path();
    EXPECT_EQ(entry.path().string().find(".corrupt"), std::string::npos) << entry.path();
  }
}

/// Prints what ran and, with MODALFOLD_RELIABILITY_DOC, writes it into the doc's `section`.
void report(const std::string& section, const std::string& text) {
  std::printf("%s", text.c_str());
  if (const char* doc = std::getenv("MODALFOLD_RELIABILITY_DOC")) {
    EXPECT_TRUE(bench::replace_doc_section(doc, section, text).ok());
  }
}

TEST(StorageFaults, FullDiskRefusesNewRecordsAndKeepsTheStoredOnes) {
  testing::TempDir dir;
  const std::filesystem::path data = dir.path() / "data";
  Stored stored;
  {
    testing::Daemon daemon(daemon_args(data), dir.path() / "daemon.log");
    ASSERT_NE(daemon.port(), 0) << testing::text_of(dir.path() / "daemon.log");
    auto stub = daemon.stub();
    stored = store_some(*stub);
    ASSERT_TRUE(daemon.limit_file_size(kFullDiskBytes));
    expect_refused(*stub, stored, grpc::StatusCode::RESOURCE_EXHAUSTED, "File too large");
    expect_served(*stub, stored);
    expect_modes_served_unstored(*stub, stored.spare);
    ASSERT_TRUE(daemon.limit_file_size(RLIM_INFINITY));
    daemon.kill(SIGKILL);
  }
  expect_whole_after_restart(dir, data, stored, "restart.log");
  report("faults-disk-full",
         "* **Disk full** (`StorageFaults.FullDisk...`): a file-size limit of 64 bytes set on the "
         "running daemon (prlimit RLIMIT_FSIZE, SIGXFSZ ignored: every write fails with EFBIG). "
         "CreateSession and StartDesignJob: RESOURCE_EXHAUSTED \"cannot store the session/job: "
         "... File too large\", nothing half-made listed; stored session, its cached modes "
         "(bit-identical GetMode), Extrapolate, the done job: served; modes of a session without "
         "any: computed and served unstored; after kill -9 and a restart: all stored records "
         "whole, no temp file, nothing moved aside.\n");
}

/// Writes `file` until the file system refuses; returns the errno it refused with.
int fill_until_refused(const std::filesystem::path& file) {
  constexpr std::size_t kChunkBytes = 64 * 1024;
  const std::string chunk(kChunkBytes, 'x');
  std::FILE* out = std::fopen(file.c_str(), "wb");
  if (out == nullptr) return errno;
  int error = 0;
  // Unbuffered, so that the first refused write reports, not a later flush.
  std::setvbuf(out, nullptr, _IONBF, 0);
  while (error == 0) {
    if (std::fwrite(chunk.data(), 1, chunk.size(), out) != chunk.size()) error = errno;
  }
  std::fclose(out);
  return error;
}

TEST(StorageFaults, NoSpaceLeftRefusesNewRecordsAndKeepsTheStoredOnes) {
  testing::TempDir dir;
  const std::filesystem::path data = dir.path() / "data";
  std::filesystem::create_directories(data);
  testing::SmallFilesystem small(data, kSmallFilesystemBytes);
  ASSERT_TRUE(small.mounted()) << "cannot mount a tmpfs in a mount namespace of its own "
                                  "(needs CAP_SYS_ADMIN, which CI, running as root, has)";
  const testing::DaemonFaults in_small{.read_only_mount = {}, .mount_namespace_of = small.holder()};
  const std::filesystem::path filler = small.seen_from_here(data / "filler");
  Stored stored;
  {
    testing::Daemon daemon(daemon_args(data), dir.path() / "daemon.log", in_small);
    ASSERT_NE(daemon.port(), 0) << testing::text_of(dir.path() / "daemon.log");
    auto stub = daemon.stub();
    stored = store_some(*stub);
    // The records are on the tmpfs, not on the directory the test sees as `data`.
    ASSERT_TRUE(std::filesystem::exists(
        small.seen_from_here(data / "sessions" / (stored.session + ".pb"))));
    ASSERT_FALSE(std::filesystem::exists(data / "sessions"));
    ASSERT_EQ(fill_until_refused(filler), ENOSPC);
    expect_refused(*stub, stored, grpc::StatusCode::RESOURCE_EXHAUSTED, "No space left on device");
    expect_served(*stub, stored);
    expect_modes_served_unstored(*stub, stored.spare);
    // Space again: the daemon stores new records as before, without a restart.
    ASSERT_TRUE(std::filesystem::remove(filler));
    v1::CreateSessionRequest create;
    *create.mutable_scene() = testing::small_scene(3);
    v1::Session made;
    const grpc::Status created = stub->CreateSession(testing::context().get(), create, &made);
    ASSERT_TRUE(created.ok()) << created.error_message();
    v1::DeleteSessionRequest remove;
    remove.set_session_id(made.id());
    v1::DeleteSessionResponse removed;
    ASSERT_TRUE(stub->DeleteSession(testing::context().get(), remove, &removed).ok());
    // Full again when killed: the restart below must load a data dir that has no room left.
    ASSERT_EQ(fill_until_refused(filler), ENOSPC);
    daemon.kill(SIGKILL);
  }
  expect_whole_after_restart(dir, data, stored, "restart.log", in_small,
                             small.seen_from_here(data));
  report("faults-no-space",
         "* **No space left** (`StorageFaults.NoSpaceLeft...`): the data dir on a 4 MiB tmpfs (its "
         "own mount namespace), filled to the last byte by the test after the records were "
         "stored: CreateSession and StartDesignJob RESOURCE_EXHAUSTED \"cannot store the "
         "session/job: ... No space left on device\", nothing half-made listed; stored session, "
         "cached modes (bit-identical GetMode), Extrapolate, the done job: served; modes of a "
         "session without any: computed and served unstored; the filler removed, a new session is "
         "stored and deleted by the same daemon; filled again, kill -9 and a restart on the full "
         "file system: all stored records whole and served, no temp file, nothing moved aside.\n");
}

TEST(StorageFaults, ReadOnlyDataDirRefusesWritesAndServesTheRest) {
  testing::TempDir dir;
  const std::filesystem::path data = dir.path() / "data";
  Stored stored;
  bool immutable = false;
  {
    // A running daemon's data dir turned unwritable: immutable directories (a read-only
    // remount is refused by the kernel while the daemon holds its touch log open).
    testing::Daemon daemon(daemon_args(data), dir.path() / "daemon.log");
    ASSERT_NE(daemon.port(), 0) << testing::text_of(dir.path() / "daemon.log");
    auto stub = daemon.stub();
    stored = store_some(*stub);
    immutable = set_immutable_tree(data, true);
    if (immutable) {
      expect_refused(*stub, stored, grpc::StatusCode::FAILED_PRECONDITION,
                     "Operation not permitted");
      // A delete that cannot remove the file fails, and the session is still served.
      v1::DeleteSessionRequest remove;
      remove.set_session_id(stored.spare);
      v1::DeleteSessionResponse removed;
      const grpc::Status deleted = stub->DeleteSession(testing::context().get(), remove, &removed);
      EXPECT_EQ(deleted.error_code(), grpc::StatusCode::FAILED_PRECONDITION)
          << deleted.error_message();
      v1::GetSessionRequest get;
      get.set_session_id(stored.spare);
      v1::Session session;
      EXPECT_TRUE(stub->GetSession(testing::context().get(), get, &session).ok());
      // Likewise a job: DeleteJob fails and the job is still there.
      v1::DeleteJobRequest remove_job;
      remove_job.set_job_id(stored.job);
      v1::DeleteJobResponse removed_job;
      const grpc::Status job_deleted =
          stub->DeleteJob(testing::context().get(), remove_job, &removed_job);
      EXPECT_EQ(job_deleted.error_code(), grpc::StatusCode::FAILED_PRECONDITION)
          << job_deleted.error_message();
    }
    expect_served(*stub, stored);
    expect_modes_served_unstored(*stub, stored.spare);
    daemon.kill(SIGKILL);
  }
  (void)set_immutable_tree(data, false);  // a no-op unless it was set
  bool read_only_start = false;
  {
    // Started on a read-only mount of the data dir (its own mount namespace).
    testing::Daemon daemon(daemon_args(data), dir.path() / "read-only-start.log",
                           {.read_only_mount = data});
    ASSERT_NE(daemon.port(), 0) << testing::text_of(dir.path() / "read-only-start.log");
    auto stub = daemon.stub();
    read_only_start = daemon.has_read_only_mount();
    expect_served(*stub, stored);
    if (read_only_start) {
      expect_refused(*stub, stored, grpc::StatusCode::FAILED_PRECONDITION, "Read-only file system");
    }
    daemon.kill(SIGKILL);
  }
  expect_whole_after_restart(dir, data, stored, "restart.log");
  std::string text = "* **Read-only data dir** (`StorageFaults.ReadOnly...`). ";
  text += immutable
              ? "A running daemon's sessions/ and jobs/ made immutable (chattr +i; root ignores "
                "permission bits, and the kernel refuses a read-only remount while the daemon "
                "holds a file open for writing): CreateSession and StartDesignJob "
                "FAILED_PRECONDITION \"cannot store ...: Operation not permitted\", DeleteSession "
                "and DeleteJob FAILED_PRECONDITION with the session and the job still served. "
              : "chattr +i is not supported here: the running daemon's part asserted only that "
                "everything stored is served. ";
  text += read_only_start
              ? "A daemon started on a read-only bind mount of the data dir (its own mount "
                "namespace): starts, serves the stored records, refuses new ones "
                "(FAILED_PRECONDITION \"... Read-only file system\"). "
              : "No private mount namespace here: the daemon started on the data dir asserted "
                "only that it serves the stored records. ";
  text +=
      "Both: stored sessions, cached modes (bit-identical), Extrapolate, the done job served; "
      "modes computed and served unstored; after a restart all is whole.\n";
  report("faults-read-only", text);
}

}  // namespace
}  // namespace modalfold::server
