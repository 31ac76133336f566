#pragma once
// modalfoldd as a child process of a test, on the loopback interface: started with its
// stderr in a file, its port read from the start line, killed (SIGKILL by default) when the
// object goes. Optional faults of its environment: a file-size limit (RLIMIT_FSIZE, with
// SIGXFSZ ignored, so that writes past it fail with EFBIG like a full disk), a private
// mount namespace in which its data dir is a read-only bind mount (a running daemon's mount
// cannot be made read-only: the kernel refuses while its touch log is open for writing), and
// the mount namespace of a SmallFilesystem, whose data dir is a tmpfs of a few MiB that the
// test can fill (a real ENOSPC); and an address-space limit from the start.

#include <sys/types.h>

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "modalfold/v1/service.grpc.pb.h"

namespace modalfold::server::testing {

std::string text_of(const std::filesystem::path& file);

struct DaemonFaults {
  /// Bind-mount this directory over itself, read-only, in a mount namespace of the daemon's
  /// own: the daemon starts on a read-only data dir, the rest of the system sees it writable.
  /// Empty = none.
  std::filesystem::path read_only_mount;
  /// Run in the mount namespace of this process (a SmallFilesystem's holder); 0 = the test's.
  pid_t mount_namespace_of = 0;
  /// Start under this address-space limit (RLIMIT_AS, soft and hard); 0 = the test's.
  std::uint64_t address_space_bytes = 0;
};

/// A tmpfs of `bytes` mounted on `dir` in a mount namespace of its own, held by a child
/// process for the object's lifetime (so that daemons started and killed in it find the same
/// files). The rest of the system, this test included, sees `dir` as it was; the test reaches
/// the tmpfs through seen_from_here(). Needs CAP_SYS_ADMIN (root, as CI runs).
class SmallFilesystem {
 public:
  SmallFilesystem(const std::filesystem::path& dir, unsigned long long bytes);
  ~SmallFilesystem();
  SmallFilesystem(const SmallFilesystem&) = delete;
  SmallFilesystem& operator=(const SmallFilesystem&) = delete;

  /// False when the namespace or the mount could not be made.
  bool mounted() const { return mounted_; }
  /// The holder: pass as DaemonFaults::mount_namespace_of.
  pid_t holder() const { return pid_; }
  /// `path` (absolute, on the tmpfs) as this process reaches it: through the holder's root.
  std::filesystem::path seen_from_here(const std::filesystem::path& path) const;

 private:
  pid_t pid_ = -1;
  int hold_fd_ = -1;  ///< closing it lets the holder exit
  bool mounted_ = false;
};

class Daemon {
 public:
  Daemon(const std::vector<std::string>& args, const std::filesystem::path& log,
         DaemonFaults faults = {});
  ~Daemon();
  Daemon(const Daemon&) = delete;
  Daemon& operator=(const Daemon&) = delete;

  /// 0 when the daemon did not print its start line within the start timeout.
  int port() const { return port_; }
  /// The health port (--health-listen), from its start line; 0 without one.
  int health_port() const { return health_port_; }
  pid_t pid() const { return pid_; }
  std::string target() const { return "127.0.0.1:" + std::to_string(port_); }
  std::unique_ptr<v1::ModalFold::Stub> stub() const;
  /// Sends `signal` and reaps the process.
  void kill(int signal);
  /// Limits the size of any file the daemon writes (the soft RLIMIT_FSIZE of the running
  /// process, at most its hard limit); RLIM_INFINITY lifts it. False when the kernel refuses.
  bool limit_file_size(unsigned long long bytes);
  /// Whether the daemon runs in its own mount namespace with its data dir mounted read-only
  /// (DaemonFaults::read_only; false where the namespace or the mount could not be made).
  bool has_read_only_mount() const;

 private:
  pid_t pid_ = -1;
  int port_ = 0;
  int health_port_ = 0;
  std::filesystem::path private_mount_;
};

/// The peak resident memory (VmHWM) of process `pid`, in bytes; -1 if unreadable.
std::int64_t peak_rss_bytes(pid_t pid);

/// Sets or clears the immutable attribute of a directory (chattr +i / -i): nothing can be
/// created, renamed or removed in it, even by root. False where the file system refuses.
bool set_immutable(const std::filesystem::path& dir, bool immutable);

}  // namespace modalfold::server::testing
