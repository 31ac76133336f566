// modalfoldd: parse flags into ServerOptions, start, wait for SIGTERM/SIGINT, shut down.

#include <spdlog/spdlog.h>

#include <cstring>
#include <iostream>
#include <string>
#include <vector>

#include "server/listen_policy.h"
#include "server/logging.h"
#include "server/modalfold_server.h"
#include "server/server_options.h"
#include "server/shutdown_signal.h"

int main(int argc, char** argv) {
  using namespace modalfold::server;
  auto parsed = parse_server_flags(std::vector<std::string>(argv + 1, argv + argc));
  if (!parsed.ok()) {
    std::cerr << "modalfoldd: " << parsed.status().message() << " (see --help)\n";
    return 2;
  }
  if (parsed->help) {
    std::cout << server_usage();
    return 0;
  }
  if (modalfold::Status refused = check_listen_policy(parsed->options); !refused.ok()) {
    std::cerr << "modalfoldd: " << refused.message() << "\n";
    return 2;
  }
  configure_logging(parsed->options.log_level);
  ShutdownSignal signals;  // before any thread exists
  auto server = ModalFoldServer::BuildAndStart(parsed->options);
  if (!server.ok()) {
    spdlog::error("cannot start: {}", server.status().to_string());
    return 1;
  }
  const int signal = signals.wait();
  spdlog::info("received {}", strsignal(signal));
  (*server)->shutdown();
  return 0;
}
