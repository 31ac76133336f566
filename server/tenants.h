#pragma once
/// Tenants: who owns a session or a job. A tenant is named by its token (auth.h): the
/// file of --auth-tokens holds one "tenant-name token" pair per line ('#' starts a comment
/// line; blank lines are skipped); --auth-token-file's single token is kDefaultTenant, as is
/// every caller when no token is configured. Sessions and jobs record their tenant (stored
/// with them in the data dir); another tenant gets NOT_FOUND for them and never sees them
/// listed.
///
/// Per-tenant quotas: sessions (SessionStore), design jobs not yet done (JobRunner), and the
/// computations in flight, counted here (TenantComputations). A per-tenant share of the
/// memory budget would be accounted next to the latter; see docs/operations.md.

#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

#include "core/common/status.h"
#include "server/auth.h"

namespace modalfold::server {

/// 1 to 64 of [A-Za-z0-9._-]: tenant names go into log lines and stored records.
bool is_valid_tenant_name(std::string_view name);

/// Parses the --auth-tokens file `text` (read from `path`, for messages), appending to
/// `tokens` (the pairs known already, e.g. --auth-token-file's). Errors name the line: a
/// line that is not two fields, a bad name, a tenant or a token given twice, no tenant.
StatusOr<std::vector<TenantToken>> parse_tenant_tokens(std::string_view text,
                                                       const std::string& path,
                                                       std::vector<TenantToken> tokens);

/// The computations each tenant has in flight (streaming ComputeModes / Extrapolate calls
/// and design jobs from start until their task is dropped), against one per-tenant cap.
class TenantComputations {
 public:
  /// Held for as long as the computation is in flight.
  class Slot {
   public:
    Slot(TenantComputations& owner, std::string tenant)
        : owner_(owner), tenant_(std::move(tenant)) {}
    ~Slot() { owner_.release(tenant_); }
    Slot(const Slot&) = delete;
    Slot& operator=(const Slot&) = delete;

   private:
    TenantComputations& owner_;
    std::string tenant_;
  };

  /// `max_per_tenant` 0 = no per-tenant cap.
  explicit TenantComputations(int max_per_tenant) : max_per_tenant_(max_per_tenant) {}
  /// A slot, or RESOURCE_EXHAUSTED when the tenant has its cap in flight already.
  StatusOr<std::shared_ptr<Slot>> acquire(const std::string& tenant);

 private:
  void release(const std::string& tenant);

  const int max_per_tenant_;
  std::mutex mutex_;
  std::map<std::string, int> in_flight_;
};

}  // namespace modalfold::server
