#include "client/embedded_client.h"

#include <memory>
#include <utility>

#include "server/embedded_server.h"

namespace modalfold {
namespace {

constexpr char kEmbeddedTarget[] = "embedded";

}  // namespace

StatusOr<Client> start_embedded_client(const EmbeddedOptions& options) {
  server::EmbeddedServerOptions server_options = server::EmbeddedServer::default_options();
  server_options.data_dir = options.data_dir;
  if (options.worker_threads > 0) server_options.workers = options.worker_threads;
  if (options.max_vertices > 0) server_options.max_vertices = options.max_vertices;
  StatusOr<std::unique_ptr<server::EmbeddedServer>> embedded =
      server::EmbeddedServer::start(server_options);
  if (!embedded.ok()) return embedded.status();
  std::shared_ptr<server::EmbeddedServer> server = std::move(*embedded);

  ChannelOptions channel;
  channel.channel = server->channel();
  channel.target = kEmbeddedTarget;
  channel.owner = server;
  channel.in_process = true;
  channel.deadlines = options.deadlines;
  channel.retry = options.retry;
  return Client::over_channel(std::move(channel));
}

}  // namespace modalfold
