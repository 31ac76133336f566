#pragma once
/// Quotas a tenant sets for itself in the --auth-tokens file (tenants.h), overriding the
/// server-wide per-tenant flags for that tenant alone. The standard library only: the
/// runtime's parts (memory budget, job runner) take them too.

#include <cstdint>
#include <map>
#include <optional>
#include <string>

namespace modalfold::server {

/// What one tenant's computations in flight may reserve of the memory budget together.
struct MemoryShare {
  double fraction = 0;     ///< of the budget, in (0, 1]; used when bytes == 0
  std::int64_t bytes = 0;  ///< a size; > 0 wins over fraction
  /// The share in bytes of a budget of `budget` bytes; 0 = none set.
  std::int64_t of(std::int64_t budget) const {
    return bytes > 0 ? bytes : static_cast<std::int64_t>(fraction * static_cast<double>(budget));
  }
};

/// The fields of one --auth-tokens line after its token; unset ones take the flag's value.
struct TenantQuotaOverrides {
  std::optional<int> sessions;              ///< --max-sessions-per-tenant
  std::optional<int> queued_jobs;           ///< --max-queued-jobs-per-tenant
  std::optional<int> computations;          ///< --max-computations-per-tenant
  std::optional<MemoryShare> memory_share;  ///< --tenant-memory-share
  bool any() const { return sessions || queued_jobs || computations || memory_share; }
};

/// `tenant`'s own value in `own`, else `every_tenant`'s.
template <typename T>
T quota_of(const std::map<std::string, T>& own, const std::string& tenant, T every_tenant) {
  const auto it = own.find(tenant);
  return it == own.end() ? every_tenant : it->second;
}

}  // namespace modalfold::server
