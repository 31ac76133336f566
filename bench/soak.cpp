/// Soak (issue #26): N concurrent clients for T seconds against one modalfoldd on loopback
/// (a child process with a data dir of its own), each on its own connection, each looping
/// over a mix of CreateSession, GetSession, ComputeModes, streamed Extrapolate, design jobs
/// (watched to the end, or cancelled at once) and deletes of sessions and jobs, backing off
/// when the server says "retry later". Prints the
/// requests per kind, the status codes, p50/p99 latency of the unary calls, time to the first
/// streamed step, and the daemon's RSS at start, middle and end.
///
///   soak [--clients N] [--seconds T] [--daemon PATH] [--check] [--doc FILE]
///
/// --check (the short CI run): exits 1 on any unexpected status code (anything but OK, and
/// RESOURCE_EXHAUSTED, the documented back-pressure of a busy server) or when the daemon's
/// RSS grows more than 10 % from the middle to the end. --doc writes the figures into FILE's
/// "soak" section. A benchmark, not a timed test: the figures are of this machine.
#include <fcntl.h>
#include <fmt/format.h>
#include <grpcpp/grpcpp.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <random>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "bench/doc_section.h"
#include "modalfold/v1/service.grpc.pb.h"
#include "server/status_mapping.h"

extern char** environ;

using namespace modalfold;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

namespace {

constexpr int kDefaultClients = 32;
constexpr int kDefaultSeconds = 60;
/// RSS may grow this much from the middle of the run to its end (the issue's bound).
constexpr double kMaxLateRssGrowth = 0.10;
/// Every call's deadline: far above any call's time here, so DEADLINE_EXCEEDED means stuck.
constexpr auto kCallDeadline = 120s;
constexpr auto kStartTimeout = 30s;
/// Sessions a client holds at most before it deletes its oldest.
constexpr std::size_t kSessionsPerClient = 3;
constexpr int kSheetCells = 6;
constexpr double kSheetSide = 0.2;  // [m]
constexpr int kModes = 10;
constexpr int kFoldSteps = 3;
constexpr double kFoldDegrees = 30;
constexpr int kDesignIterations = 3;
constexpr unsigned kSeed = 26;
/// A client told "retry later" (RESOURCE_EXHAUSTED) waits this long before its next call, as
/// docs/operations.md asks of callers.
constexpr auto kBackoff = 100ms;

struct Flags {
  int clients = kDefaultClients;
  int seconds = kDefaultSeconds;
  std::string daemon = MODALFOLDD_PATH;
  bool check = false;
  std::string doc;
};

[[noreturn]] void usage(const std::string& why) {
  std::fprintf(
      stderr,
      "soak: %s\nusage: soak [--clients N] [--seconds T] [--daemon PATH] [--check] [--doc FILE]\n",
      why.c_str());
  std::exit(2);
}

int positive(const std::string& flag, const char* text) {
  char* end = nullptr;
  const long value = std::strtol(text, &end, 10);
  if (end == text || *end != '\0' || value <= 0 || value > 100000)
    usage(flag + ": not a positive count");
  return static_cast<int>(value);
}

Flags parse(int argc, char** argv) {
  Flags flags;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const auto value = [&]() -> const char* {
      if (i + 1 >= argc) usage(arg + ": needs a value");
      return argv[++i];
    };
    if (arg == "--clients")
      flags.clients = positive(arg, value());
    else if (arg == "--seconds")
      flags.seconds = positive(arg, value());
    else if (arg == "--daemon")
      flags.daemon = value();
    else if (arg == "--doc")
      flags.doc = value();
    else if (arg == "--check")
      flags.check = true;
    else
      usage("unknown argument " + arg);
  }
  return flags;
}

/// modalfoldd as a child on 127.0.0.1, port 0, its stderr in `log`; SIGTERM at the end.
class Daemon {
 public:
  Daemon(const std::string& program, const std::filesystem::path& data,
         const std::filesystem::path& log) {
    const std::vector<std::string> args = {program,      "--listen",    "127.0.0.1:0",
                                           "--data-dir", data.string(), "--max-sessions",
                                           "10000",      "--log-level", "info"};
    std::vector<char*> argv;
    for (const auto& arg : args) argv.push_back(const_cast<char*>(arg.c_str()));
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, log.c_str(),
                                     O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (posix_spawn(&pid_, program.c_str(), &actions, nullptr, argv.data(), environ) != 0) pid_ = 0;
    posix_spawn_file_actions_destroy(&actions);
    const std::regex port_line(R"(\(port (\d+),)");
    for (const auto end = Clock::now() + kStartTimeout;
         pid_ > 0 && port_ == 0 && Clock::now() < end;) {
      std::ifstream in(log);
      std::stringstream text;
      text << in.rdbuf();
      std::smatch match;
      const std::string logged = text.str();
      if (std::regex_search(logged, match, port_line)) port_ = std::stoi(match[1]);
      std::this_thread::sleep_for(20ms);
    }
  }
  ~Daemon() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGTERM);
    int status = 0;
    ::waitpid(pid_, &status, 0);
  }
  int port() const { return port_; }
  /// Resident set size [MiB], from /proc.
  double rss_mib() const {
    std::ifstream status("/proc/" + std::to_string(pid_) + "/status");
    for (std::string line; std::getline(status, line);) {
      if (line.rfind("VmRSS:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
    }
    return 0.0;
  }

 private:
  pid_t pid_ = 0;
  int port_ = 0;
};

/// What all clients saw, merged at the end.
struct Tally {
  std::map<std::string, int> requests;                      ///< per RPC
  std::map<std::string, std::map<std::string, int>> codes;  ///< per RPC, per status code
  std::map<std::string, std::vector<double>> unary_ms;      ///< latency of unary calls
  std::vector<double> first_step_ms;            ///< Extrapolate: call start to first step
  std::map<std::string, int> job_outcomes;      ///< watched jobs' final states
  std::vector<std::string> unexpected;          ///< the first few unexpected errors
  std::map<std::string, std::string> refusals;  ///< per RPC: a RESOURCE_EXHAUSTED message

  void merge(const Tally& other) {
    for (const auto& [kind, n] : other.requests) requests[kind] += n;
    for (const auto& [kind, codes_of] : other.codes)
      for (const auto& [code, n] : codes_of) codes[kind][code] += n;
    for (const auto& [kind, ms] : other.unary_ms)
      unary_ms[kind].insert(unary_ms[kind].end(), ms.begin(), ms.end());
    first_step_ms.insert(first_step_ms.end(), other.first_step_ms.begin(),
                         other.first_step_ms.end());
    for (const auto& [state, n] : other.job_outcomes) job_outcomes[state] += n;
    refusals.insert(other.refusals.begin(), other.refusals.end());
    for (const auto& what : other.unexpected)
      if (unexpected.size() < 10) unexpected.push_back(what);
  }
};

/// OK, or the documented refusal of a busy server (queue full, memory busy: retry later).
bool expected(grpc::StatusCode code) {
  return code == grpc::StatusCode::OK || code == grpc::StatusCode::RESOURCE_EXHAUSTED;
}

std::unique_ptr<grpc::ClientContext> context() {
  auto ctx = std::make_unique<grpc::ClientContext>();
  ctx->set_deadline(std::chrono::system_clock::now() + kCallDeadline);
  return ctx;
}

double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

v1::Scene sheet() {
  v1::Scene scene;
  scene.set_name("soak sheet");
  v1::RectangleGenerator* r = scene.mutable_mesh()->mutable_rectangle();
  r->set_width(kSheetSide);
  r->set_height(kSheetSide);
  r->set_nx(kSheetCells);
  r->set_ny(kSheetCells);
  return scene;
}

/// One client: its own connection, its own sessions, a seeded mix of calls until `stop`.
class SoakClient {
 public:
  SoakClient(const std::string& target, unsigned seed)
      : stub_(v1::ModalFold::NewStub(
            grpc::CreateChannel(target, grpc::InsecureChannelCredentials()))),
        random_(seed) {}

  void run(const std::atomic<bool>& stop) {
    while (!stop.load()) {
      if (sessions_.empty()) {
        create();
        continue;
      }
      switch (std::uniform_int_distribution<int>(0, 9)(random_)) {
        case 0:
          create();
          break;
        case 1:
          get();
          break;
        case 2:
        case 3:
          modes();
          break;
        case 4:
        case 5:
          extrapolate();
          break;
        case 6:
          design(/*watch=*/true);
          break;
        case 7:
          design(/*watch=*/false);
          break;
        default:
          delete_oldest();
          break;
      }
    }
  }
  const Tally& tally() const { return tally_; }

 private:
  void record(const std::string& kind, const grpc::Status& status) {
    ++tally_.requests[kind];
    ++tally_.codes[kind][server::grpc_code_name(status.error_code())];
    if (status.error_code() == grpc::StatusCode::RESOURCE_EXHAUSTED) {
      tally_.refusals.emplace(kind, status.error_message());
      std::this_thread::sleep_for(kBackoff);
    }
    if (!expected(status.error_code()) && tally_.unexpected.size() < 10) {
      tally_.unexpected.push_back(fmt::format(
          "{}: {} {}", kind, server::grpc_code_name(status.error_code()), status.error_message()));
    }
  }
  /// A unary call, timed.
  template <class Call>
  grpc::Status unary(const std::string& kind, Call&& call) {
    const auto start = Clock::now();
    auto ctx = context();
    const grpc::Status status = call(ctx.get());
    tally_.unary_ms[kind].push_back(ms_since(start));
    record(kind, status);
    return status;
  }

  const std::string& session() {
    return sessions_[std::uniform_int_distribution<std::size_t>(0, sessions_.size() - 1)(random_)];
  }

  void create() {
    v1::CreateSessionRequest request;
    *request.mutable_scene() = sheet();
    v1::Session session;
    const auto status = unary("CreateSession", [&](grpc::ClientContext* ctx) {
      return stub_->CreateSession(ctx, request, &session);
    });
    if (status.ok()) sessions_.push_back(session.id());
    if (sessions_.size() > kSessionsPerClient) delete_oldest();
  }

  void get() {
    v1::GetSessionRequest request;
    request.set_session_id(session());
    v1::Session session;
    unary("GetSession",
          [&](grpc::ClientContext* ctx) { return stub_->GetSession(ctx, request, &session); });
  }

  void delete_oldest() {
    if (sessions_.empty()) return;
    v1::DeleteSessionRequest request;
    request.set_session_id(sessions_.front());
    v1::DeleteSessionResponse response;
    unary("DeleteSession",
          [&](grpc::ClientContext* ctx) { return stub_->DeleteSession(ctx, request, &response); });
    sessions_.erase(sessions_.begin());
  }

  void modes() {
    v1::ComputeModesRequest request;
    request.set_session_id(session());
    request.set_count(kModes);
    auto ctx = context();
    auto reader = stub_->ComputeModes(ctx.get(), request);
    v1::ComputeModesEvent event;
    while (reader->Read(&event)) {
    }
    record("ComputeModes", reader->Finish());
  }

  void extrapolate() {
    v1::ExtrapolateRequest request;
    request.set_session_id(session());
    request.add_modes()->set_mode(6);
    request.mutable_schedule()->set_max_linearised_fold_angle_deg(kFoldDegrees);
    request.mutable_schedule()->set_steps(kFoldSteps);
    request.mutable_schedule()->set_fixed_steps(true);
    const auto start = Clock::now();
    auto ctx = context();
    auto reader = stub_->Extrapolate(ctx.get(), request);
    v1::ExtrapolateEvent event;
    bool first = true;
    while (reader->Read(&event)) {
      if (first && event.has_step()) {
        tally_.first_step_ms.push_back(ms_since(start));
        first = false;
      }
    }
    record("Extrapolate", reader->Finish());
  }

  void design(bool watch) {
    v1::StartDesignJobRequest request;
    request.set_session_id(session());
    request.mutable_spec()->add_modes(6);
    request.mutable_spec()->add_modes(7);
    v1::SphereTarget* sphere = request.mutable_spec()->mutable_objective()->mutable_sphere();
    for (int a = 0; a < 3; ++a) sphere->add_center(0);
    sphere->set_radius(0.09);
    request.mutable_spec()->set_max_iterations(kDesignIterations);
    v1::Job job;
    if (!unary("StartDesignJob", [&](grpc::ClientContext* ctx) {
           return stub_->StartDesignJob(ctx, request, &job);
         }).ok()) {
      return;
    }
    if (watch) {
      v1::WatchJobRequest watch_request;
      watch_request.set_job_id(job.id());
      auto ctx = context();
      auto reader = stub_->WatchJob(ctx.get(), watch_request);
      v1::Job update;
      v1::Job last;
      while (reader->Read(&update)) last = update;
      record("WatchJob", reader->Finish());
      ++tally_.job_outcomes[v1::JobState_Name(last.state()) +
                            (last.error_code().empty() ? "" : " " + last.error_code())];
      if (last.state() == v1::JOB_STATE_FAILED && last.error_code() != "RESOURCE_EXHAUSTED" &&
          tally_.unexpected.size() < 10) {
        tally_.unexpected.push_back(
            fmt::format("job {} failed: {} {}", job.id(), last.error_code(), last.error()));
      }
    } else {
      v1::CancelJobRequest cancel;
      cancel.set_job_id(job.id());
      v1::Job cancelled;
      unary("CancelJob",
            [&](grpc::ClientContext* ctx) { return stub_->CancelJob(ctx, cancel, &cancelled); });
    }
    v1::DeleteJobRequest remove;
    remove.set_job_id(job.id());
    v1::DeleteJobResponse removed;
    unary("DeleteJob",
          [&](grpc::ClientContext* ctx) { return stub_->DeleteJob(ctx, remove, &removed); });
  }

  std::unique_ptr<v1::ModalFold::Stub> stub_;
  std::mt19937 random_;
  std::vector<std::string> sessions_;
  Tally tally_;
};

double percentile(std::vector<double> values, double p) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const auto index = static_cast<std::size_t>(p * static_cast<double>(values.size() - 1) + 0.5);
  return values[std::min(index, values.size() - 1)];
}

struct Rss {
  double start = 0, middle = 0, end = 0;
  double late_growth() const { return middle > 0 ? (end - middle) / middle : 0.0; }
};

/// The 1-minute load average: how busy the machine was with other work when the run began.
double load_average() {
  double load = 0.0;
  std::ifstream("/proc/loadavg") >> load;
  return load;
}

std::string report(const Flags& flags, const Tally& tally, const Rss& rss, double seconds,
                   double load) {
  int total = 0;
  for (const auto& [kind, n] : tally.requests) total += n;
  std::string text = fmt::format(
      "{} clients for {:.0f} s against one modalfoldd on loopback ({} hardware threads, load "
      "average {:.1f} when it began; default flags, a data dir): {} requests, {:.0f} per second. "
      "Sheets of {}x{} cells, {} "
      "modes, folds of {} steps, design jobs of {} iterations; a client told to retry later "
      "waits {} ms.\n\n",
      flags.clients, seconds, std::thread::hardware_concurrency(), load, total, total / seconds,
      kSheetCells, kSheetCells, kModes, kFoldSteps, kDesignIterations, kBackoff.count());
  text += "| call | requests | status codes | p50 ms | p99 ms |\n|---|---|---|---|---|\n";
  for (const auto& [kind, n] : tally.requests) {
    std::string codes;
    for (const auto& [code, count] : tally.codes.at(kind))
      codes += fmt::format("{}{} {}", codes.empty() ? "" : ", ", code, count);
    const auto latency = tally.unary_ms.find(kind);
    if (latency != tally.unary_ms.end()) {
      text += fmt::format("| {} | {} | {} | {:.1f} | {:.1f} |\n", kind, n, codes,
                          percentile(latency->second, 0.5), percentile(latency->second, 0.99));
    } else if (kind == "Extrapolate") {
      text +=
          fmt::format("| {} (to first step) | {} | {} | {:.1f} | {:.1f} |\n", kind, n, codes,
                      percentile(tally.first_step_ms, 0.5), percentile(tally.first_step_ms, 0.99));
    } else {
      text += fmt::format("| {} (stream) | {} | {} | | |\n", kind, n, codes);
    }
  }
  std::string outcomes;
  for (const auto& [state, n] : tally.job_outcomes)
    outcomes += fmt::format("{}{} {}", outcomes.empty() ? "" : ", ", n, state);
  text += fmt::format("\nWatched jobs ended: {}.\n\n", outcomes.empty() ? "none" : outcomes);
  if (!tally.refusals.empty()) {
    text += "RESOURCE_EXHAUSTED (a busy server's back-pressure), as worded:\n\n";
    for (const auto& [kind, message] : tally.refusals)
      text += fmt::format("* {}: \"{}\"\n", kind, message);
    text += "\n";
  }
  text += fmt::format(
      "Daemon RSS: {:.1f} MiB at start, {:.1f} MiB in the middle, {:.1f} MiB at the end "
      "({:+.1f} % from the middle to the end; the CI bound is +{:.0f} %).\n",
      rss.start, rss.middle, rss.end, 100 * rss.late_growth(), 100 * kMaxLateRssGrowth);
  return text;
}

}  // namespace

int main(int argc, char** argv) {
  const Flags flags = parse(argc, argv);
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / fmt::format("modalfold_soak_{}", ::getpid());
  std::filesystem::create_directories(dir);
  int exit_code = 0;
  {
    Daemon daemon(flags.daemon, dir / "data", dir / "daemon.log");
    if (daemon.port() == 0) {
      std::fprintf(stderr, "soak: %s did not start (log in %s)\n", flags.daemon.c_str(),
                   dir.c_str());
      return 1;
    }
    const std::string target = fmt::format("127.0.0.1:{}", daemon.port());
    const double load = load_average();
    Rss rss;
    rss.start = daemon.rss_mib();
    std::vector<std::unique_ptr<SoakClient>> clients;
    for (int c = 0; c < flags.clients; ++c)
      clients.push_back(std::make_unique<SoakClient>(target, kSeed + c));
    std::atomic<bool> stop{false};
    std::vector<std::thread> threads;
    const auto start = Clock::now();
    for (auto& client : clients) threads.emplace_back([&client, &stop] { client->run(stop); });
    std::this_thread::sleep_for(std::chrono::seconds(flags.seconds) / 2);
    rss.middle = daemon.rss_mib();
    std::this_thread::sleep_until(start + std::chrono::seconds(flags.seconds));
    rss.end = daemon.rss_mib();
    stop = true;
    for (auto& thread : threads) thread.join();
    const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
    Tally tally;
    for (const auto& client : clients) tally.merge(client->tally());
    const std::string text = report(flags, tally, rss, seconds, load);
    std::printf("%s", text.c_str());
    for (const auto& what : tally.unexpected) std::printf("unexpected: %s\n", what.c_str());
    if (!flags.doc.empty()) {
      if (Status written = bench::replace_doc_section(flags.doc, "soak", text); !written.ok()) {
        std::fprintf(stderr, "soak: %s\n", written.to_string().c_str());
        exit_code = 1;
      }
    }
    if (flags.check) {
      if (!tally.unexpected.empty()) {
        std::fprintf(stderr, "soak: unexpected status codes (listed above)\n");
        exit_code = 1;
      }
      if (rss.late_growth() > kMaxLateRssGrowth) {
        std::fprintf(stderr, "soak: the daemon's RSS grew %.1f %% from the middle to the end\n",
                     100 * rss.late_growth());
        exit_code = 1;
      }
      if (tally.requests["Extrapolate"] == 0 || tally.requests["StartDesignJob"] == 0) {
        std::fprintf(stderr, "soak: the mix did not run (no Extrapolate or no design job)\n");
        exit_code = 1;
      }
    }
  }
  std::error_code ignored;
  std::filesystem::remove_all(dir, ignored);
  return exit_code;
}
