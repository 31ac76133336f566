#include "server/durable_file.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstring>
#include <fstream>
#include <random>
#include <sstream>
#include <vector>

namespace modalfold::server {
namespace {

constexpr std::string_view kTempMarker = ".tmp-";
constexpr std::string_view kCorruptMarker = ".corrupt";
/// Distinct names tried for a moved-aside file before giving up.
constexpr int kMaxAsideNames = 1000;

/// The caller's view of a failed file operation: no room (a full disk, a quota, a file-size
/// limit) is RESOURCE_EXHAUSTED, a directory the server may not write (read-only mount,
/// immutable, permissions) is FAILED_PRECONDITION: both are the operator's to fix.
StatusCode io_status_code(int error) {
  switch (error) {
    case ENOSPC:
    case EDQUOT:
    case EFBIG:
      return StatusCode::kResourceExhausted;
    case EROFS:
    case EACCES:
    case EPERM:
      return StatusCode::kFailedPrecondition;
    case ENOENT:
      return StatusCode::kNotFound;
    default:
      return StatusCode::kInternal;
  }
}

Status fsync_directory(const std::filesystem::path& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return io_error("open directory", dir, errno);
  const int rc = ::fsync(fd);
  const int error = errno;
  ::close(fd);
  if (rc != 0) return io_error("fsync directory", dir, error);
  return {};
}

std::string random_suffix() {
  std::random_device device;
  return fmt::format("{:08x}{:08x}", device(), device());
}

}  // namespace

Status io_error(std::string_view what, const std::filesystem::path& path, int error) {
  return {io_status_code(error),
          fmt::format("{} '{}': {}", what, path.string(), std::strerror(error))};
}

Status write_file_atomically(const std::filesystem::path& path, const std::string& bytes) {
  const std::filesystem::path dir = path.parent_path();
  const std::filesystem::path temp =
      dir / fmt::format("{}{}{}", path.filename().string(), kTempMarker, random_suffix());
  const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
  if (fd < 0) return io_error("create", temp, errno);
  std::size_t written = 0;
  while (written < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + written, bytes.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int error = errno;
      ::close(fd);
      ::unlink(temp.c_str());
      return io_error("write", temp, error);
    }
    written += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) {
    const int error = errno;
    ::close(fd);
    ::unlink(temp.c_str());
    return io_error("fsync", temp, error);
  }
  if (::close(fd) != 0) {
    const int error = errno;
    ::unlink(temp.c_str());
    return io_error("close", temp, error);
  }
  if (::rename(temp.c_str(), path.c_str()) != 0) {
    const int error = errno;
    ::unlink(temp.c_str());
    return io_error("rename to", path, error);
  }
  return fsync_directory(dir.empty() ? std::filesystem::path(".") : dir);
}

StatusOr<std::string> serialize_message(const google::protobuf::MessageLite& message) {
  if (message.ByteSizeLong() > static_cast<std::size_t>(INT_MAX)) {
    return internal_error(fmt::format("cannot serialize a {} of {} bytes (over 2 GiB)",
                                      message.GetTypeName(), message.ByteSizeLong()));
  }
  std::string bytes;
  if (!message.SerializeToString(&bytes)) {
    return internal_error(fmt::format("cannot serialize a {}", message.GetTypeName()));
  }
  return bytes;
}

Status write_message_atomically(const std::filesystem::path& path,
                                const google::protobuf::MessageLite& message,
                                const MessageSerializer& serialize) {
  auto bytes = serialize(message);
  if (!bytes.ok()) {
    return {bytes.status().code(),
            fmt::format("{}; '{}' left as it was", bytes.status().message(), path.string())};
  }
  return write_file_atomically(path, *bytes);
}

std::filesystem::path move_aside(const std::filesystem::path& path, std::string_view why) {
  std::error_code error;
  for (int n = 0; n < kMaxAsideNames; ++n) {
    std::filesystem::path aside = path;
    aside += n == 0 ? std::string(kCorruptMarker) : fmt::format("{}-{}", kCorruptMarker, n);
    if (std::filesystem::exists(aside, error)) continue;
    if (::rename(path.c_str(), aside.c_str()) != 0) break;
    const std::filesystem::path dir = path.parent_path();
    (void)fsync_directory(dir.empty() ? std::filesystem::path(".") : dir);
    spdlog::error("cannot load {} ({}); moved it aside to {}", path.string(), why, aside.string());
    return aside;
  }
  spdlog::error("cannot load {} ({}), nor move it aside: {}", path.string(), why,
                std::strerror(errno));
  return {};
}

StatusOr<std::string> read_whole_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return not_found(fmt::format("cannot open '{}'", path.string()));
  std::ostringstream out;
  out << in.rdbuf();
  if (in.bad()) return internal_error(fmt::format("read error on '{}'", path.string()));
  return out.str();
}

Status remove_file_durably(const std::filesystem::path& path) {
  if (::unlink(path.c_str()) != 0 && errno != ENOENT) return io_error("remove", path, errno);
  const std::filesystem::path dir = path.parent_path();
  return fsync_directory(dir.empty() ? std::filesystem::path(".") : dir);
}

Status ensure_directory(const std::filesystem::path& dir) {
  std::error_code error;
  // The missing part of the path, outermost first.
  std::vector<std::filesystem::path> missing;
  for (std::filesystem::path p = dir; !p.empty() && !std::filesystem::exists(p, error);
       p = p.parent_path()) {
    missing.insert(missing.begin(), p);
    if (p == p.parent_path()) break;
  }
  std::filesystem::create_directories(dir, error);
  if (error) return io_error("create directory", dir, error.value());
  for (const auto& created : missing) {
    const std::filesystem::path parent = created.parent_path();
    MODALFOLD_RETURN_IF_ERROR(
        fsync_directory(parent.empty() ? std::filesystem::path(".") : parent));
  }
  return {};
}

bool is_temp_file(const std::filesystem::path& path) {
  return path.filename().string().find(kTempMarker) != std::string::npos;
}

}  // namespace modalfold::server
