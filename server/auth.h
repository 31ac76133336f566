#pragma once
/// Bearer-token authentication, one token per tenant. When tokens are configured, every
/// modalfold RPC must carry metadata `authorization: Bearer <token>`; the token names the
/// caller's tenant (tenants.h), anything else is UNAUTHENTICATED. Without tokens every call
/// belongs to kDefaultTenant. Tokens are compared in constant time.
///
/// Checked twice: first on the call's metadata, before its message is read or parsed, by
/// gRPC's auth hook on the listening port — TokenMetadataProcessor over TLS, the processor
/// of TokenCheckedPlaintextCredentials (plaintext_credentials.h) over plaintext — so an
/// unauthenticated call never has its body received as a message, whatever its service
/// (ModalFold, health, reflection); then at the top of each ModalFold handler, which maps
/// the token to its tenant (and is the only check on the in-process channel, which has no
/// listening port). Probes without a secret use the health port (--health-listen), which
/// serves health alone with a receive limit of a few KiB (modalfold_server.h).

#include <grpcpp/security/auth_metadata_processor.h>
#include <grpcpp/server_context.h>
#include <grpcpp/support/status.h>

#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/common/status.h"
#include "server/tenant_quotas.h"

namespace modalfold::server {

struct TenantToken {
  std::string tenant;
  std::string token;
  TenantQuotaOverrides quotas{};  ///< the line's own quotas (tenants.h)
};

class TokenAuthenticator {
 public:
  /// No token: every call is accepted, as kDefaultTenant.
  TokenAuthenticator() = default;
  explicit TokenAuthenticator(std::vector<TenantToken> tokens) : tokens_(std::move(tokens)) {}
  /// Reads the token from a file (surrounding whitespace trimmed): one tenant, kDefaultTenant.
  /// An unreadable or empty file is an error: a server told to authenticate must not
  /// silently run open.
  static StatusOr<TokenAuthenticator> from_file(const std::string& path);
  /// --auth-token-file and --auth-tokens together (either may be empty; tenants.h).
  static StatusOr<TokenAuthenticator> from_files(const std::string& token_file,
                                                 const std::string& tenants_file);

  bool enabled() const { return !tokens_.empty(); }
  int tenant_count() const { return static_cast<int>(tokens_.size()); }
  /// The tenants, with the quotas their lines set.
  const std::vector<TenantToken>& tenants() const { return tokens_; }
  /// The caller's tenant, or UNAUTHENTICATED naming what is missing.
  grpc::Status authenticate(const grpc::ServerContext& context, std::string* tenant) const;
  /// The tenant whose token `authorization` ("Bearer <token>") carries, or null. Every
  /// configured token is compared, each in constant time, whichever matches.
  const std::string* tenant_of(std::string_view authorization) const;

 private:
  std::vector<TenantToken> tokens_;
};

/// gRPC's auth hook (ServerCredentials::SetAuthMetadataProcessor): refuses a call without a
/// valid token from its metadata alone, before its message is received, so an
/// unauthenticated caller never gets a request body parsed.
class TokenMetadataProcessor final : public grpc::AuthMetadataProcessor {
 public:
  explicit TokenMetadataProcessor(std::shared_ptr<const TokenAuthenticator> auth)
      : auth_(std::move(auth)) {}
  bool IsBlocking() const override { return false; }  // a table lookup; no I/O
  grpc::Status Process(const InputMetadata& metadata, grpc::AuthContext* context,
                       OutputMetadata* consumed, OutputMetadata* response) override;

 private:
  std::shared_ptr<const TokenAuthenticator> auth_;
};

/// The metadata key of the token.
inline constexpr std::string_view kAuthorizationMetadataKey = "authorization";

/// The check of a call from its metadata alone (both auth hooks use it): OK without tokens
/// configured, or when `authorization` is a configured tenant's bearer token;
/// UNAUTHENTICATED otherwise, for every service.
grpc::Status check_call_token(const TokenAuthenticator& auth,
                              std::optional<std::string_view> authorization);

/// Equal contents, in time that depends only on the lengths.
bool constant_time_equal(std::string_view a, std::string_view b);

}  // namespace modalfold::server
