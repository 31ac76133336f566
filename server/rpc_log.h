#pragma once
/// One log line per RPC: method, caller's tenant, session or job id, final status, duration.
///   "rpc Extrapolate tenant=default id=3f2a... -> CANCELLED (812.4 ms): cancelled by the client"
/// The id and the message come from the wire or echo it: both are escaped and truncated
/// (core/common/log_escape.h), so a call cannot forge or flood log lines.

#include <grpcpp/support/status.h>

#include <chrono>
#include <string>

namespace modalfold::server {

class RpcLog {
 public:
  RpcLog(const char* method, std::string id);
  void set_id(std::string id) { id_ = std::move(id); }
  /// The authenticated caller's tenant (tenants.h); handlers read it from here.
  void set_tenant(std::string tenant) { tenant_ = std::move(tenant); }
  const std::string& tenant() const { return tenant_; }
  /// Logs and returns `status` (so that handlers can `return log.finish(status)`).
  grpc::Status finish(grpc::Status status) const;

 private:
  const char* method_;
  std::string id_;
  std::string tenant_;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace modalfold::server
