#include "server/tenants.h"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <sstream>

#include "core/common/log_escape.h"
#include "server/server_options.h"

namespace modalfold::server {
namespace {

constexpr std::size_t kMaxTenantNameBytes = 64;
constexpr const char* kTenantLineFormat =
    "tenant-name token [sessions=N] [queued-jobs=N] [computations=N] [memory-share=F|SIZE]";

/// A quota as a whole number >= 0 ("sessions=3").
Status set_cap(std::string_view key, std::string_view value, std::optional<int>& cap) {
  int n = -1;
  const auto [end, error] = std::from_chars(value.data(), value.data() + value.size(), n);
  if (error != std::errc() || end != value.data() + value.size() || n < 0) {
    return invalid_argument(
        fmt::format("{}: expected a whole number >= 0, got \"{}\"", key, escape_for_log(value)));
  }
  cap = n;
  return {};
}

/// One "key=value" field of a tenant's line into `quotas`.
Status set_quota_field(std::string_view field, TenantQuotaOverrides& quotas) {
  const std::size_t eq = field.find('=');
  const std::string_view key = field.substr(0, eq);
  const std::string_view value =
      eq == std::string_view::npos ? std::string_view() : field.substr(eq + 1);
  const bool given_twice = (key == "sessions" && quotas.sessions) ||
                           (key == "queued-jobs" && quotas.queued_jobs) ||
                           (key == "computations" && quotas.computations) ||
                           (key == "memory-share" && quotas.memory_share);
  if (eq != std::string_view::npos && given_twice) {
    return invalid_argument(fmt::format("{} is given twice", key));
  }
  if (eq != std::string_view::npos && key == "sessions")
    return set_cap(key, value, quotas.sessions);
  if (eq != std::string_view::npos && key == "queued-jobs")
    return set_cap(key, value, quotas.queued_jobs);
  if (eq != std::string_view::npos && key == "computations")
    return set_cap(key, value, quotas.computations);
  if (eq != std::string_view::npos && key == "memory-share") {
    auto share = parse_memory_share(std::string(value));
    if (!share.ok())
      return invalid_argument(fmt::format("memory-share: {}", share.status().message()));
    quotas.memory_share = *share;
    return {};
  }
  return invalid_argument(fmt::format("unknown field \"{}\"; expected \"{}\"",
                                      escape_for_log(field), kTenantLineFormat));
}

}  // namespace

bool is_valid_tenant_name(std::string_view name) {
  if (name.empty() || name.size() > kMaxTenantNameBytes) return false;
  return std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' ||
           c == '_' || c == '-';
  });
}

StatusOr<std::vector<TenantToken>> parse_tenant_tokens(std::string_view text,
                                                       const std::string& path,
                                                       std::vector<TenantToken> tokens) {
  std::istringstream lines{std::string(text)};
  std::string line;
  int number = 0;
  bool any = false;
  while (std::getline(lines, line)) {
    ++number;
    std::istringstream fields(line);
    std::string name, token;
    if (!(fields >> name) || name[0] == '#') continue;
    const auto where = [&] { return fmt::format("--auth-tokens: '{}' line {}", path, number); };
    if (!(fields >> token)) {
      return invalid_argument(fmt::format("{}: expected \"{}\"", where(), kTenantLineFormat));
    }
    if (!is_valid_tenant_name(name)) {
      return invalid_argument(
          fmt::format("{}: tenant name \"{}\" must be 1 to {} of A-Z a-z 0-9 . _ -", where(),
                      escape_for_log(name), kMaxTenantNameBytes));
    }
    TenantQuotaOverrides quotas;
    for (std::string field; fields >> field;) {
      if (Status set = set_quota_field(field, quotas); !set.ok()) {
        return invalid_argument(fmt::format("{}: {}", where(), set.message()));
      }
    }
    for (const TenantToken& known : tokens) {
      if (known.tenant == name) {
        return invalid_argument(fmt::format("{}: tenant \"{}\" is given twice", where(), name));
      }
      // A shared token could not tell its tenants apart.
      if (known.token == token) {
        return invalid_argument(
            fmt::format("{}: tenant \"{}\" has the token of \"{}\"", where(), name, known.tenant));
      }
    }
    tokens.push_back({std::move(name), std::move(token), quotas});
    any = true;
  }
  if (!any) return invalid_argument(fmt::format("--auth-tokens: '{}' names no tenant", path));
  return tokens;
}

std::map<std::string, int> own_caps(const std::vector<TenantToken>& tenants,
                                    std::optional<int> TenantQuotaOverrides::*field) {
  std::map<std::string, int> caps;
  for (const TenantToken& tenant : tenants) {
    if (const std::optional<int>& cap = tenant.quotas.*field) caps[tenant.tenant] = *cap;
  }
  return caps;
}

std::map<std::string, std::int64_t> own_memory_shares(const std::vector<TenantToken>& tenants,
                                                      std::int64_t budget) {
  std::map<std::string, std::int64_t> shares;
  for (const TenantToken& tenant : tenants) {
    if (tenant.quotas.memory_share) shares[tenant.tenant] = tenant.quotas.memory_share->of(budget);
  }
  return shares;
}

StatusOr<std::shared_ptr<TenantComputations::Slot>> TenantComputations::acquire(
    const std::string& tenant) {
  {
    std::lock_guard lock(mutex_);
    int& count = in_flight_[tenant];
    const int cap = quota_of(own_caps_, tenant, max_per_tenant_);
    if (cap > 0 && count >= cap) {
      return Status(StatusCode::kResourceExhausted,
                    fmt::format("tenant {} has {} computations in flight, its limit ({}); wait "
                                "for one to finish or cancel one",
                                tenant, count,
                                own_caps_.contains(tenant) ? "computations= in --auth-tokens"
                                                           : "--max-computations-per-tenant"));
    }
    ++count;
  }
  return std::make_shared<Slot>(*this, tenant);
}

void TenantComputations::release(const std::string& tenant) {
  std::lock_guard lock(mutex_);
  const auto it = in_flight_.find(tenant);
  if (it != in_flight_.end() && --it->second <= 0) in_flight_.erase(it);
}

}  // namespace modalfold::server
