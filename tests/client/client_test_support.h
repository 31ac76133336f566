#pragma once
/// Shared by client_test and cli_test: a small fast scene, per-test temporary folders, running
/// a program and capturing its output, and a modalfoldd child process on a free loopback port.

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "support/time_scale.h"

extern char** environ;

namespace modalfold::client_test {

/// A 0.2 m square from the rectangle generator with 8 x 8 cells (81 vertices): seconds to run.
inline constexpr char kSmallSceneJson[] = R"({
  "name": "small",
  "mesh": {"rectangle": {"width": 0.2, "height": 0.2, "nx": 8, "ny": 8, "pattern": "alternating"}},
  "material": {"isotropic": {"youngs_modulus": 4e6, "poisson_ratio": 0.2, "thickness": 0.001,
                             "density": 500}},
  "bending": "BENDING_MODEL_HINGE"
})";
inline constexpr int kSmallVertexCount = 81;

/// A fresh folder under the system temp dir, removed at the end of the test.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = std::string("modalfold_") + (info ? info->test_suite_name() : "t") + "_" +
                       (info ? info->name() : "x") + "_" + std::to_string(getpid());
    for (char& c : name) {
      if (c == '/') c = '_';
    }
    path_ = std::filesystem::temp_directory_path() / name;
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

inline std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

inline void write_file(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
}

inline std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (!line.empty()) lines.push_back(line);
  }
  return lines;
}

struct ProcessResult {
  int exit_code = -1;   ///< 128 + signal for a process killed by a signal (as shells do)
  int term_signal = 0;  ///< the signal that killed it; 0 when it exited by itself
  std::string out;
  std::string err;
};

/// A child process started by spawn_program, its stdout and stderr going to files.
struct Spawned {
  pid_t pid = 0;  ///< 0: it could not be started
  std::filesystem::path out;
  std::filesystem::path err;
};

/// Starts `program args...` with stdout and stderr in files of `dir`; does not wait.
inline Spawned spawn_program(const std::string& program, const std::vector<std::string>& args,
                             const std::filesystem::path& dir) {
  static int counter = 0;
  const std::string stem = "process_" + std::to_string(counter++);
  Spawned child{0, dir / (stem + ".out"), dir / (stem + ".err")};
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, child.out.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, child.err.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  std::vector<char*> argv;
  argv.push_back(const_cast<char*>(program.c_str()));
  for (const std::string& arg : args) argv.push_back(const_cast<char*>(arg.c_str()));
  argv.push_back(nullptr);
  if (posix_spawn(&child.pid, program.c_str(), &actions, nullptr, argv.data(), environ) != 0) {
    child.pid = 0;
  }
  posix_spawn_file_actions_destroy(&actions);
  return child;
}

/// Fills exit_code and term_signal from a waitpid status.
inline void record_wait_status(int status, ProcessResult& result) {
  result.term_signal = WIFSIGNALED(status) ? WTERMSIG(status) : 0;
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + result.term_signal;
}

/// Waits up to `timeout` (scaled: support/time_scale.h) for the child; kills it (SIGKILL,
/// reported as -1) if it is still running then, so a hang fails the test instead of blocking it.
inline ProcessResult wait_program(const Spawned& child, std::chrono::milliseconds timeout) {
  ProcessResult result;
  if (child.pid > 0) {
    const auto end = std::chrono::steady_clock::now() + modalfold::testing::scaled(timeout);
    int status = 0;
    pid_t done = 0;
    while ((done = waitpid(child.pid, &status, WNOHANG)) == 0 &&
           std::chrono::steady_clock::now() < end) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    if (done == child.pid) {
      record_wait_status(status, result);
    } else {
      kill(child.pid, SIGKILL);
      waitpid(child.pid, &status, 0);
    }
  }
  result.out = read_file(child.out);
  result.err = read_file(child.err);
  return result;
}

/// Runs `program args...` to completion with stdout and stderr in files of `dir`.
inline ProcessResult run_program(const std::string& program, const std::vector<std::string>& args,
                                 const std::filesystem::path& dir) {
  const Spawned child = spawn_program(program, args, dir);
  ProcessResult result;
  if (child.pid > 0) {
    int status = 0;
    waitpid(child.pid, &status, 0);
    record_wait_status(status, result);
  }
  result.out = read_file(child.out);
  result.err = read_file(child.err);
  return result;
}

/// modalfoldd on 127.0.0.1 with port 0 (the kernel picks a free one); the port is read from
/// its "serving on ... (port N" log line. Stopped with SIGTERM when destroyed.
class Daemon {
 public:
  Daemon(const std::string& program, const std::filesystem::path& dir,
         std::vector<std::string> extra_flags = {}) {
    log_ = dir / "modalfoldd.log";
    std::vector<std::string> args = {program, "--listen", "127.0.0.1:0", "--workers", "2"};
    args.insert(args.end(), extra_flags.begin(), extra_flags.end());
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log_.c_str(),
                                     O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
    std::vector<char*> argv;
    for (std::string& arg : args) argv.push_back(arg.data());
    argv.push_back(nullptr);
    if (posix_spawn(&pid_, program.c_str(), &actions, nullptr, argv.data(), environ) != 0) pid_ = 0;
    posix_spawn_file_actions_destroy(&actions);
    const std::regex serving(R"(serving on .*\(port (\d+))");
    const auto deadline =
        std::chrono::steady_clock::now() + modalfold::testing::scaled(std::chrono::seconds(30));
    while (pid_ > 0 && std::chrono::steady_clock::now() < deadline) {
      std::smatch match;
      const std::string text = read_file(log_);
      if (std::regex_search(text, match, serving)) {
        port_ = std::stoi(match[1].str());
        break;
      }
      int status = 0;
      if (waitpid(pid_, &status, WNOHANG) == pid_) {  // it died
        pid_ = 0;
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
  ~Daemon() {
    if (pid_ > 0) {
      kill(pid_, SIGTERM);
      int status = 0;
      waitpid(pid_, &status, 0);
    }
  }
  Daemon(const Daemon&) = delete;
  Daemon& operator=(const Daemon&) = delete;

  bool running() const { return pid_ > 0 && port_ > 0; }
  std::string address() const { return "127.0.0.1:" + std::to_string(port_); }
  std::string log() const { return read_file(log_); }

 private:
  pid_t pid_ = 0;
  int port_ = 0;
  std::filesystem::path log_;
};

}  // namespace modalfold::client_test
