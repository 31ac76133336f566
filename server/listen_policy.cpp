#include "server/listen_policy.h"

#include <fmt/format.h>

namespace modalfold::server {
namespace {

bool has_tokens(const ServerOptions& options) {
  return !options.service.auth_token_file.empty() || !options.service.auth_tokens_file.empty();
}

}  // namespace

bool is_loopback_listen(const std::string& address) {
  if (address.empty() || address.rfind("unix:", 0) == 0) return true;
  const std::size_t colon = address.rfind(':');
  std::string host = colon == std::string::npos ? address : address.substr(0, colon);
  if (host.size() >= 2 && host.front() == '[' && host.back() == ']') {
    host = host.substr(1, host.size() - 2);
  }
  return host == "localhost" || host == "::1" || host.rfind("127.", 0) == 0;
}

Status check_listen_policy(const ServerOptions& options) {
  if (is_loopback_listen(options.listen) || has_tokens(options) || options.insecure) return {};
  return failed_precondition(fmt::format(
      "--listen {}: other hosts can connect and no token is configured, so anyone reaching "
      "it could use and delete every session and job; give --auth-token-file or --auth-tokens "
      "(with --tls-cert/--tls-key), or --insecure to serve it open anyway",
      options.listen));
}

std::vector<std::string> listen_warnings(const ServerOptions& options) {
  std::vector<std::string> warnings;
  if (is_loopback_listen(options.listen)) return warnings;
  if (!has_tokens(options)) {
    warnings.push_back(fmt::format(
        "--insecure: serving {} without authentication; every client that reaches it is trusted",
        options.listen));
  } else if (options.tls_cert_file.empty()) {
    warnings.push_back(fmt::format(
        "bearer tokens reach {} in plaintext and can be read on the way; add --tls-cert/--tls-key "
        "(or terminate TLS on this host)",
        options.listen));
  }
  return warnings;
}

}  // namespace modalfold::server
