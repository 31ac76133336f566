#include "server/plaintext_credentials.h"

#include <grpc/grpc.h>
#include <grpc/grpc_security.h>
#include <grpc/slice.h>

#include <optional>
#include <string_view>

namespace modalfold::server {
namespace {

std::string_view view(const grpc_slice& slice) {
  return {reinterpret_cast<const char*>(GRPC_SLICE_START_PTR(slice)), GRPC_SLICE_LENGTH(slice)};
}

/// The processor's state: the authenticator, owned by the core credentials once set.
struct ProcessorState {
  std::shared_ptr<const TokenAuthenticator> auth;
};

void process(void* state, grpc_auth_context*, const grpc_metadata* md, std::size_t num_md,
             grpc_process_auth_metadata_done_cb done, void* user_data) {
  std::optional<std::string_view> authorization;
  for (std::size_t i = 0; i < num_md; ++i) {
    if (view(md[i].key) == kAuthorizationMetadataKey) authorization = view(md[i].value);
  }
  const grpc::Status status =
      check_call_token(*static_cast<ProcessorState*>(state)->auth, authorization);
  done(user_data, nullptr, 0, nullptr, 0, static_cast<grpc_status_code>(status.error_code()),
       status.ok() ? nullptr : status.error_message().c_str());
}

void destroy(void* state) { delete static_cast<ProcessorState*>(state); }

}  // namespace

int TokenCheckedPlaintextCredentials::AddPortToServer(const std::string& addr,
                                                      grpc_server* server) {
  grpc_server_credentials* credentials = grpc_insecure_server_credentials_create();
  grpc_server_credentials_set_auth_metadata_processor(
      credentials, grpc_auth_metadata_processor{&process, &destroy, new ProcessorState{auth_}});
  const int port = grpc_server_add_http2_port(server, addr.c_str(), credentials);
  grpc_server_credentials_release(credentials);  // the port holds its own reference
  return port;
}

}  // namespace modalfold::server
