#pragma once
/// Tenants: who owns a session or a job. A tenant is named by its token (auth.h): the
/// file of --auth-tokens holds one "tenant-name token" pair per line ('#' starts a comment
/// line; blank lines are skipped); --auth-token-file's single token is kDefaultTenant, as is
/// every caller when no token is configured. Sessions and jobs record their tenant (stored
/// with them in the data dir); another tenant gets NOT_FOUND for them and never sees them
/// listed.
///
/// Per-tenant quotas: sessions (SessionStore), design jobs not yet done (JobRunner), the
/// computations in flight, counted here (TenantComputations), and a share of the memory
/// budget (MemoryBudget). Each is a server-wide flag for every tenant, which a tenant's line
/// may override for that tenant alone:
///
///   tenant-name token [sessions=N] [queued-jobs=N] [computations=N] [memory-share=F|SIZE]
///
/// (N >= 0, 0 = no cap of its own; F a fraction of --max-memory in (0, 1], or a SIZE).

#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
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
/// line without a token, a field that is not one of the quotas above or has a bad value (or
/// comes twice), a bad name, a tenant or a token given twice, no tenant.
StatusOr<std::vector<TenantToken>> parse_tenant_tokens(std::string_view text,
                                                       const std::string& path,
                                                       std::vector<TenantToken> tokens);

/// The tenants whose line sets the quota `field`, with its value.
std::map<std::string, int> own_caps(const std::vector<TenantToken>& tenants,
                                    std::optional<int> TenantQuotaOverrides::*field);
/// The tenants whose line sets a memory share, with that share of a budget of `budget` bytes.
std::map<std::string, std::int64_t> own_memory_shares(const std::vector<TenantToken>& tenants,
                                                      std::int64_t budget);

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

  /// `max_per_tenant` 0 = no per-tenant cap; `own_caps`: tenants with a cap of their own.
  explicit TenantComputations(int max_per_tenant, std::map<std::string, int> own_caps = {})
      : max_per_tenant_(max_per_tenant), own_caps_(std::move(own_caps)) {}
  /// A slot, or RESOURCE_EXHAUSTED when the tenant has its cap in flight already.
  StatusOr<std::shared_ptr<Slot>> acquire(const std::string& tenant);

 private:
  void release(const std::string& tenant);

  const int max_per_tenant_;
  const std::map<std::string, int> own_caps_;
  std::mutex mutex_;
  std::map<std::string, int> in_flight_;
};

}  // namespace modalfold::server
