#include "server/auth.h"

#include <fmt/format.h>

#include "server/durable_file.h"
#include "server/ids.h"
#include "server/tenants.h"

namespace modalfold::server {
namespace {

constexpr std::string_view kBearer = "Bearer ";

std::string trim(const std::string& text) {
  const auto begin = text.find_first_not_of(" \t\r\n");
  if (begin == std::string::npos) return {};
  const auto end = text.find_last_not_of(" \t\r\n");
  return text.substr(begin, end - begin + 1);
}

}  // namespace

bool constant_time_equal(std::string_view a, std::string_view b) {
  // Compare over the longer length so that the loop does not stop at the first mismatch.
  const std::size_t n = std::max(a.size(), b.size());
  unsigned char difference = a.size() == b.size() ? 0 : 1;
  for (std::size_t i = 0; i < n; ++i) {
    const unsigned char x = i < a.size() ? static_cast<unsigned char>(a[i]) : 0;
    const unsigned char y = i < b.size() ? static_cast<unsigned char>(b[i]) : 0;
    difference |= static_cast<unsigned char>(x ^ y);
  }
  return difference == 0;
}

StatusOr<TokenAuthenticator> TokenAuthenticator::from_file(const std::string& path) {
  auto text = read_whole_file(path);
  if (!text.ok()) return not_found(fmt::format("--auth-token-file: cannot read '{}'", path));
  std::string token = trim(*text);
  if (token.empty()) return invalid_argument(fmt::format("--auth-token-file: '{}' is empty", path));
  return TokenAuthenticator({TenantToken{kDefaultTenant, std::move(token), {}}});
}

StatusOr<TokenAuthenticator> TokenAuthenticator::from_files(const std::string& token_file,
                                                            const std::string& tenants_file) {
  std::vector<TenantToken> tokens;
  if (!token_file.empty()) {
    auto single = from_file(token_file);
    if (!single.ok()) return single.status();
    tokens = std::move(single->tokens_);
  }
  if (!tenants_file.empty()) {
    auto text = read_whole_file(tenants_file);
    if (!text.ok()) return not_found(fmt::format("--auth-tokens: cannot read '{}'", tenants_file));
    auto parsed = parse_tenant_tokens(*text, tenants_file, tokens);
    if (!parsed.ok()) return parsed.status();
    tokens = std::move(parsed).value();
  }
  return TokenAuthenticator(std::move(tokens));
}

const std::string* TokenAuthenticator::tenant_of(std::string_view authorization) const {
  if (authorization.substr(0, kBearer.size()) != kBearer) return nullptr;
  const std::string_view token = authorization.substr(kBearer.size());
  const std::string* found = nullptr;
  for (const TenantToken& entry : tokens_) {
    // No early exit: the time does not tell which token (if any) matched.
    const bool match = constant_time_equal(token, entry.token);
    if (match) found = &entry.tenant;
  }
  return found;
}

grpc::Status TokenAuthenticator::authenticate(const grpc::ServerContext& context,
                                              std::string* tenant) const {
  if (!enabled()) {
    *tenant = kDefaultTenant;
    return grpc::Status::OK;
  }
  const auto& metadata = context.client_metadata();
  const auto it = metadata.find(std::string(kAuthorizationMetadataKey));
  if (it == metadata.end()) {
    return {grpc::StatusCode::UNAUTHENTICATED,
            "missing metadata \"authorization: Bearer <token>\""};
  }
  const std::string* found = tenant_of(std::string_view(it->second.data(), it->second.size()));
  if (found == nullptr) return {grpc::StatusCode::UNAUTHENTICATED, "invalid bearer token"};
  *tenant = *found;
  return grpc::Status::OK;
}

grpc::Status check_call_token(const TokenAuthenticator& auth,
                              std::optional<std::string_view> authorization) {
  if (!auth.enabled()) return grpc::Status::OK;
  if (!authorization) {
    return {grpc::StatusCode::UNAUTHENTICATED,
            "missing metadata \"authorization: Bearer <token>\""};
  }
  if (auth.tenant_of(*authorization) == nullptr) {
    return {grpc::StatusCode::UNAUTHENTICATED, "invalid bearer token"};
  }
  return grpc::Status::OK;
}

grpc::Status TokenMetadataProcessor::Process(const InputMetadata& metadata, grpc::AuthContext*,
                                             OutputMetadata*, OutputMetadata*) {
  std::optional<std::string_view> authorization;
  if (const auto it = metadata.find(kAuthorizationMetadataKey.data()); it != metadata.end()) {
    authorization = std::string_view(it->second.data(), it->second.size());
  }
  return check_call_token(*auth_, authorization);
}

}  // namespace modalfold::server
