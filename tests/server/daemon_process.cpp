#include "daemon_process.h"

#include <fcntl.h>
#include <grpcpp/grpcpp.h>
#include <linux/fs.h>
#include <sched.h>
#include <sys/ioctl.h>
#include <sys/mount.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <fstream>
#include <regex>
#include <sstream>

#include "server/durable_file.h"
#include "test_support.h"

namespace modalfold::server::testing {
namespace {

/// A loaded 2-core machine may take a while to exec and load a data dir.
constexpr auto kStartTimeout = std::chrono::seconds(30);

/// In the child, before exec: a mount namespace of its own in which `dir` is a read-only bind
/// mount (only system calls here: the parent has threads). Failure leaves the daemon where
/// it was; has_read_only_mount() tells.
void make_read_only_mount(const char* dir) {
  if (::unshare(CLONE_NEWNS) != 0) return;
  if (::mount(nullptr, "/", nullptr, MS_REC | MS_PRIVATE, nullptr) != 0) return;
  if (::mount(dir, dir, nullptr, MS_BIND, nullptr) != 0) return;
  (void)::mount(nullptr, dir, nullptr, MS_REMOUNT | MS_BIND | MS_RDONLY, nullptr);
}

/// In the child, before exec: the mount namespace `ns` (/proc/PID/ns/mnt) instead of ours.
void join_mount_namespace(const char* ns) {
  const int fd = ::open(ns, O_RDONLY | O_CLOEXEC);
  if (fd < 0) return;
  (void)::setns(fd, CLONE_NEWNS);
  ::close(fd);
}

std::string proc_path(pid_t pid, const char* what) {
  return "/proc/" + std::to_string(pid) + "/" + what;
}

}  // namespace

std::string text_of(const std::filesystem::path& file) {
  auto text = read_whole_file(file);
  return text.ok() ? *text : std::string();
}

Daemon::Daemon(const std::vector<std::string>& args, const std::filesystem::path& log,
               DaemonFaults faults)
    : private_mount_(std::move(faults.read_only_mount)) {
  std::vector<char*> argv{const_cast<char*>(MODALFOLDD_PATH)};
  for (const auto& arg : args) argv.push_back(const_cast<char*>(arg.c_str()));
  argv.push_back(nullptr);
  const std::string mount_dir = private_mount_.string();
  const std::string namespace_to_join = faults.mount_namespace_of > 0
                                            ? proc_path(faults.mount_namespace_of, "ns/mnt")
                                            : std::string();
  pid_ = ::fork();
  if (pid_ == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    ::dup2(fd, STDERR_FILENO);
    // Ignored signals stay ignored across exec: a write past a file-size limit then fails
    // with EFBIG instead of killing the daemon.
    ::signal(SIGXFSZ, SIG_IGN);
    if (!namespace_to_join.empty()) join_mount_namespace(namespace_to_join.c_str());
    if (!mount_dir.empty()) make_read_only_mount(mount_dir.c_str());
    if (faults.address_space_bytes > 0) {
      const rlimit cap{faults.address_space_bytes, faults.address_space_bytes};
      ::setrlimit(RLIMIT_AS, &cap);
    }
    ::execv(MODALFOLDD_PATH, argv.data());
    ::_exit(127);
  }
  // The bound port, from the start line "... (port N, ...".
  const std::regex port_line(R"(\(port (\d+),)");
  eventually(
      [&] {
        std::smatch match;
        const std::string text = text_of(log);
        if (std::regex_search(text, match, port_line)) port_ = std::stoi(match[1]);
        return port_ != 0;
      },
      kStartTimeout);
  // Logged before the start line.
  const std::regex health_line(R"(\(health port (\d+);)");
  std::smatch match;
  const std::string text = text_of(log);
  if (std::regex_search(text, match, health_line)) health_port_ = std::stoi(match[1]);
}

Daemon::~Daemon() { kill(SIGKILL); }

std::unique_ptr<v1::ModalFold::Stub> Daemon::stub() const {
  return v1::ModalFold::NewStub(grpc::CreateChannel(target(), grpc::InsecureChannelCredentials()));
}

void Daemon::kill(int signal) {
  if (pid_ <= 0) return;
  ::kill(pid_, signal);
  int status = 0;
  ::waitpid(pid_, &status, 0);
  pid_ = -1;
}

bool Daemon::limit_file_size(unsigned long long bytes) {
  // The soft limit only: raising it again up to the hard one needs no CAP_SYS_RESOURCE.
  rlimit limit{};
  if (pid_ <= 0 || ::prlimit(pid_, RLIMIT_FSIZE, nullptr, &limit) != 0) return false;
  limit.rlim_cur = std::min<rlim_t>(bytes, limit.rlim_max);
  return ::prlimit(pid_, RLIMIT_FSIZE, &limit, nullptr) == 0;
}

bool Daemon::has_read_only_mount() const {
  if (pid_ <= 0 || private_mount_.empty()) return false;
  // mountinfo: id, parent, device, root, mount point, options (spaces in paths escaped as
  // \040; test paths have none).
  std::ifstream mounts("/proc/" + std::to_string(pid_) + "/mountinfo");
  for (std::string line; std::getline(mounts, line);) {
    std::istringstream fields(line);
    std::string mount_id, parent_id, device, root, mount_point, options;
    fields >> mount_id >> parent_id >> device >> root >> mount_point >> options;
    if (mount_point == private_mount_.string()) return options.starts_with("ro");
  }
  return false;
}

std::int64_t peak_rss_bytes(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("VmHWM:", 0) == 0) return std::stoll(line.substr(6)) * 1024;
  }
  return -1;
}

SmallFilesystem::SmallFilesystem(const std::filesystem::path& dir, unsigned long long bytes) {
  int ready[2];
  int hold[2];
  if (::pipe2(ready, O_CLOEXEC) != 0) return;
  if (::pipe2(hold, O_CLOEXEC) != 0) {
    ::close(ready[0]);
    ::close(ready[1]);
    return;
  }
  // Built before the fork: the child of a threaded process makes only system calls.
  const std::string where = dir.string();
  const std::string options = "size=" + std::to_string(bytes);
  pid_ = ::fork();
  if (pid_ == 0) {
    ::close(ready[0]);
    ::close(hold[1]);
    const char made =
        ::unshare(CLONE_NEWNS) == 0 &&
        ::mount(nullptr, "/", nullptr, MS_REC | MS_PRIVATE, nullptr) == 0 &&
        ::mount("tmpfs", where.c_str(), "tmpfs", MS_NOSUID | MS_NODEV, options.c_str()) == 0;
    (void)!::write(ready[1], &made, 1);
    char byte = 0;
    (void)!::read(hold[0], &byte, 1);  // returns when the test closes its end (or ends)
    ::_exit(0);
  }
  ::close(ready[1]);
  ::close(hold[0]);
  char made = 0;
  mounted_ = pid_ > 0 && ::read(ready[0], &made, 1) == 1 && made != 0;
  ::close(ready[0]);
  hold_fd_ = hold[1];
}

SmallFilesystem::~SmallFilesystem() {
  if (hold_fd_ >= 0) ::close(hold_fd_);
  if (pid_ > 0) ::waitpid(pid_, nullptr, 0);
}

std::filesystem::path SmallFilesystem::seen_from_here(const std::filesystem::path& path) const {
  return std::filesystem::path(proc_path(pid_, "root")) / path.relative_path();
}

bool set_immutable(const std::filesystem::path& dir, bool immutable) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return false;
  int flags = 0;
  bool done = ::ioctl(fd, FS_IOC_GETFLAGS, &flags) == 0;
  if (done) {
    flags = immutable ? flags | FS_IMMUTABLE_FL : flags & ~FS_IMMUTABLE_FL;
    done = ::ioctl(fd, FS_IOC_SETFLAGS, &flags) == 0;
  }
  ::close(fd);
  return done;
}

}  // namespace modalfold::server::testing
