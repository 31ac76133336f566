// The data directory: a restarted server keeps its sessions and cached modes bit for bit,
// moves corrupt files aside, reports jobs interrupted by a crash, and — after kill -9 —
// still has every session used within its TTL.

#include <google/protobuf/util/message_differencer.h>
#include <gtest/gtest.h>
#include <spdlog/sinks/ringbuffer_sink.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <fstream>

#include "daemon_process.h"
#include "server/durable_file.h"
#include "test_server.h"

namespace modalfold::server {
namespace {

using google::protobuf::util::MessageDifferencer;
using testing::context;

ServerOptions durable_options(const testing::TempDir& dir) {
  ServerOptions options = testing::test_options();
  options.service.data_dir = dir.str();
  return options;
}

v1::Session get_session(v1::ModalFold::Stub& stub, const std::string& id) {
  v1::GetSessionRequest request;
  request.set_session_id(id);
  v1::Session session;
  EXPECT_TRUE(stub.GetSession(context().get(), request, &session).ok());
  return session;
}

TEST(ServicePersistence, RestartKeepsSessionsAndModesBitIdentical) {
  testing::TempDir dir;
  std::string id;
  v1::Session before;
  std::vector<std::string> mode_bytes;
  v1::ModesResult modes_before;
  {
    auto server = testing::TestServer::start(durable_options(dir));
    auto stub = server->stub();
    v1::Scene scene = testing::small_scene(5);
    scene.mutable_boundary()->add_pins()->set_vertex(0);  // a scene with more than a mesh
    id = testing::create_session(*stub, scene).id();
    auto modes = testing::compute_modes(*stub, id, 20);
    ASSERT_TRUE(modes.status.ok());
    modes_before = modes.events.back().result();
    for (int mode = 0; mode < 20; ++mode)
      mode_bytes.push_back(testing::get_mode_bytes(*stub, id, mode));
    before = get_session(*stub, id);
    server->server().shutdown();
  }
  auto server = testing::TestServer::start(durable_options(dir));
  auto stub = server->stub();
  const v1::Session after = get_session(*stub, id);
  EXPECT_TRUE(MessageDifferencer::Equals(before.scene(), after.scene()));
  EXPECT_TRUE(MessageDifferencer::Equals(before.summary(), after.summary()));
  EXPECT_EQ(after.cached_modes().at("lumped"), 20);
  EXPECT_EQ(after.created_unix_ms(), before.created_unix_ms());
  for (int mode = 0; mode < 20; ++mode) {
    EXPECT_EQ(testing::get_mode_bytes(*stub, id, mode), mode_bytes[mode]) << "mode " << mode;
  }
  auto cached = testing::compute_modes(*stub, id, 20);
  ASSERT_TRUE(cached.status.ok());
  const v1::ModesResult& result = cached.events.back().result();
  EXPECT_TRUE(result.cached());
  for (int i = 0; i < 20; ++i) EXPECT_EQ(result.eigenvalues(i), modes_before.eigenvalues(i));
  // Deleting removes the file: a third start no longer has it.
  v1::DeleteSessionRequest del;
  del.set_session_id(id);
  v1::DeleteSessionResponse deleted;
  ASSERT_TRUE(stub->DeleteSession(context().get(), del, &deleted).ok());
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "sessions" / (id + ".pb")));
}

TEST(ServicePersistence, CorruptFilesAreMovedAsideAndLogged) {
  testing::TempDir dir;
  std::string good;
  {
    auto server = testing::TestServer::start(durable_options(dir));
    auto stub = server->stub();
    good = testing::create_session(*stub, testing::small_scene(3)).id();
  }
  // Garbage, a truncated copy of a good file, and a file whose id does not match its name.
  std::filesystem::create_directories(dir.path() / "sessions");
  std::ofstream(dir.path() / "sessions" / "11111111111111111111111111111111.pb") << "garbage";
  const std::string bytes = *read_whole_file(dir.path() / "sessions" / (good + ".pb"));
  std::ofstream(dir.path() / "sessions" / "22222222222222222222222222222222.pb")
      << bytes.substr(0, bytes.size() / 2);
  std::filesystem::copy_file(dir.path() / "sessions" / (good + ".pb"),
                             dir.path() / "sessions" / "33333333333333333333333333333333.pb");

  auto log = std::make_shared<spdlog::sinks::ringbuffer_sink_mt>(64);
  spdlog::default_logger()->sinks().push_back(log);
  auto server = testing::TestServer::start(durable_options(dir));
  spdlog::default_logger()->sinks().pop_back();
  ASSERT_NE(server, nullptr);
  auto stub = server->stub();
  v1::ListSessionsResponse list;
  ASSERT_TRUE(stub->ListSessions(context().get(), {}, &list).ok());
  ASSERT_EQ(list.sessions_size(), 1);
  EXPECT_EQ(list.sessions(0).id(), good);
  std::string logged;
  for (const std::string& line : log->last_formatted()) logged += line;
  for (const char* bad : {"11111111111111111111111111111111", "22222222222222222222222222222222",
                          "33333333333333333333333333333333"}) {
    const auto file = dir.path() / "sessions" / (std::string(bad) + ".pb");
    EXPECT_FALSE(std::filesystem::exists(file)) << bad;
    EXPECT_TRUE(std::filesystem::exists(file.string() + ".corrupt")) << bad;
    EXPECT_NE(logged.find(file.string() + " ("), std::string::npos) << bad << "\n" << logged;
  }
  EXPECT_NE(logged.find("moved it aside"), std::string::npos) << logged;
}

TEST(ServicePersistence, JobsInterruptedByACrashAreFailed) {
  testing::TempDir dir;
  const std::string id = "abcdefabcdefabcdefabcdefabcdef01";
  v1::Job job;
  job.set_id(id);
  job.set_state(v1::JOB_STATE_QUEUED);
  std::filesystem::create_directories(dir.path() / "jobs");
  ASSERT_TRUE(
      write_file_atomically(dir.path() / "jobs" / (id + ".pb"), job.SerializeAsString()).ok());
  auto server = testing::TestServer::start(durable_options(dir));
  auto stub = server->stub();
  v1::GetJobRequest request;
  request.set_job_id(id);
  v1::Job fetched;
  ASSERT_TRUE(stub->GetJob(context().get(), request, &fetched).ok());
  EXPECT_EQ(fetched.state(), v1::JOB_STATE_FAILED);
  EXPECT_EQ(fetched.error(), "server restarted");
}

using testing::Daemon;
using testing::text_of;

grpc::StatusCode get_code(v1::ModalFold::Stub& stub, const std::string& id) {
  v1::GetSessionRequest request;
  request.set_session_id(id);
  v1::Session session;
  return stub.GetSession(context().get(), request, &session).error_code();
}

// The TTL must outlast the restart: a session last used just before the kill is rightly evicted
// if the new daemon takes longer than the TTL to start and answer. A restart costs about one
// start, which a slower build (the sanitizer tree's) stretches; so the TTL is this many times
// what a daemon's start took a moment before, and at least kMinTtl.
constexpr int kStartsPerTtl = 4;
constexpr std::chrono::milliseconds kMinTtl{3000};

std::chrono::milliseconds ttl_outlasting_a_restart(const std::filesystem::path& scratch) {
  const auto start = std::chrono::steady_clock::now();
  {
    Daemon probe({"--listen", "127.0.0.1:0", "--data-dir", scratch.string(), "--workers", "1"},
                 scratch / "probe.log");
    EXPECT_NE(probe.port(), 0) << text_of(scratch / "probe.log");
  }
  const auto took = std::chrono::duration_cast<std::chrono::milliseconds>(
      std::chrono::steady_clock::now() - start);
  return std::max(kMinTtl, kStartsPerTtl * took);
}

TEST(ServicePersistence, KillNineNeverEvictsASessionUsedWithinItsTtl) {
  using namespace std::chrono_literals;
  testing::TempDir dir;
  testing::TempDir probe_dir;
  const std::chrono::milliseconds ttl = ttl_outlasting_a_restart(probe_dir.path());
  const std::vector<std::string> args = {
      "--listen",  "127.0.0.1:0", "--data-dir",    dir.str(),
      "--workers", "1",           "--session-ttl", std::to_string(ttl.count()) + "ms"};
  std::vector<std::string> used;
  std::string idle;
  {
    Daemon daemon(args, dir.path() / "first.log");
    ASSERT_NE(daemon.port(), 0) << text_of(dir.path() / "first.log");
    auto stub = v1::ModalFold::NewStub(grpc::CreateChannel(
        "127.0.0.1:" + std::to_string(daemon.port()), grpc::InsecureChannelCredentials()));
    for (int i = 0; i < 2; ++i)
      used.push_back(testing::create_session(*stub, testing::small_scene(3)).id());
    idle = testing::create_session(*stub, testing::small_scene(3)).id();
    // Use two sessions for longer than the TTL, then kill the daemon mid-loop.
    const auto end = std::chrono::steady_clock::now() + ttl + 1s;
    while (std::chrono::steady_clock::now() < end) {
      for (const auto& id : used) ASSERT_EQ(get_code(*stub, id), grpc::StatusCode::OK);
      std::this_thread::sleep_for(50ms);
    }
    daemon.kill(SIGKILL);
  }
  Daemon daemon(args, dir.path() / "second.log");
  ASSERT_NE(daemon.port(), 0) << text_of(dir.path() / "second.log");
  auto stub = v1::ModalFold::NewStub(grpc::CreateChannel(
      "127.0.0.1:" + std::to_string(daemon.port()), grpc::InsecureChannelCredentials()));
  for (const auto& id : used) EXPECT_EQ(get_code(*stub, id), grpc::StatusCode::OK) << id;
  // Unused for longer than the TTL: evicted by the restart, as it should be.
  EXPECT_EQ(get_code(*stub, idle), grpc::StatusCode::NOT_FOUND);
}

}  // namespace
}  // namespace modalfold::server
