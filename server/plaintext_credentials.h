#pragma once
/// Plaintext server credentials that still check the token before a call's message is read.
///
/// grpc::InsecureServerCredentials() takes no auth processor (it aborts), but gRPC's core
/// implements plaintext as a security connector of its own, so its server auth filter runs
/// on plaintext connections too once the core credentials carry a processor. These
/// credentials are exactly that: core insecure credentials with a C processor that applies
/// check_call_token (auth.h) to the call's metadata. A call without a valid token (to any
/// service: ModalFold, health, reflection) is refused before the server asks the transport
/// for its message: the body is never parsed, never allocated as a message, and at most one
/// HTTP/2 stream window of it (64 KiB) is buffered by the transport.

#include <grpcpp/security/server_credentials.h>

#include <memory>
#include <string>

#include "server/auth.h"

namespace modalfold::server {

class TokenCheckedPlaintextCredentials final : public grpc::ServerCredentials {
 public:
  explicit TokenCheckedPlaintextCredentials(std::shared_ptr<const TokenAuthenticator> auth)
      : auth_(std::move(auth)) {}
  /// The token check is built in; another processor is not taken (nothing calls this).
  void SetAuthMetadataProcessor(const std::shared_ptr<grpc::AuthMetadataProcessor>&) override {}

 private:
  int AddPortToServer(const std::string& addr, grpc_server* server) override;

  std::shared_ptr<const TokenAuthenticator> auth_;
};

}  // namespace modalfold::server
