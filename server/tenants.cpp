#include "server/tenants.h"

#include <fmt/format.h>

#include <algorithm>
#include <sstream>

#include "core/common/log_escape.h"

namespace modalfold::server {
namespace {

constexpr std::size_t kMaxTenantNameBytes = 64;

}  // namespace

bool is_valid_tenant_name(std::string_view name) {
  if (name.empty() || name.size() > kMaxTenantNameBytes) return false;
  return std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
           c == '.' || c == '_' || c == '-';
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
    std::string name, token, extra;
    if (!(fields >> name) || name[0] == '#') continue;
    const auto where = [&] { return fmt::format("--auth-tokens: '{}' line {}", path, number); };
    if (!(fields >> token) || (fields >> extra)) {
      return invalid_argument(fmt::format("{}: expected \"tenant-name token\"", where()));
    }
    if (!is_valid_tenant_name(name)) {
      return invalid_argument(fmt::format(
          "{}: tenant name \"{}\" must be 1 to {} of A-Z a-z 0-9 . _ -", where(),
          escape_for_log(name), kMaxTenantNameBytes));
    }
    for (const TenantToken& known : tokens) {
      if (known.tenant == name) {
        return invalid_argument(fmt::format("{}: tenant \"{}\" is given twice", where(), name));
      }
      // A shared token could not tell its tenants apart.
      if (known.token == token) {
        return invalid_argument(fmt::format("{}: tenant \"{}\" has the token of \"{}\"", where(),
                                            name, known.tenant));
      }
    }
    tokens.push_back({std::move(name), std::move(token)});
    any = true;
  }
  if (!any) return invalid_argument(fmt::format("--auth-tokens: '{}' names no tenant", path));
  return tokens;
}

StatusOr<std::shared_ptr<TenantComputations::Slot>> TenantComputations::acquire(
    const std::string& tenant) {
  {
    std::lock_guard lock(mutex_);
    int& count = in_flight_[tenant];
    if (max_per_tenant_ > 0 && count >= max_per_tenant_) {
      return Status(StatusCode::kResourceExhausted,
                    fmt::format("tenant {} has {} computations in flight, its limit; wait for "
                                "one to finish or cancel one",
                                tenant, count));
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
