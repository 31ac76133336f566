#include "server/rpc_log.h"

#include <spdlog/spdlog.h>

#include "core/common/log_escape.h"
#include "server/status_mapping.h"

namespace modalfold::server {
namespace {

/// A status message is longer than an id (it may name a field path and a value).
constexpr std::size_t kLoggedMessageBytes = 512;
/// Room for "<session id> job=<job id>" (102 bytes) and a little more.
constexpr std::size_t kLoggedIdBytes = 128;

}  // namespace

RpcLog::RpcLog(const char* method, std::string id)
    : method_(method), id_(std::move(id)), start_(std::chrono::steady_clock::now()) {}

grpc::Status RpcLog::finish(grpc::Status status) const {
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start_).count();
  const auto level = status.error_code() == grpc::StatusCode::INTERNAL ||
                             status.error_code() == grpc::StatusCode::UNKNOWN
                         ? spdlog::level::err
                         : spdlog::level::info;
  spdlog::log(level, "rpc {} tenant={} id={} -> {} ({:.1f} ms){}{}", method_,
              tenant_.empty() ? "-" : tenant_,
              id_.empty() ? "-" : escape_for_log(id_, kLoggedIdBytes),
              grpc_code_name(status.error_code()), ms, status.ok() ? "" : ": ",
              escape_for_log(status.error_message(), kLoggedMessageBytes));
  return status;
}

}  // namespace modalfold::server
