#pragma once
/// One session: the scene as sent, the Sheet built from it once, its summary, and the linear
/// modes computed so far (one set per mass model). The Sheet and each LinearModes are
/// immutable and shared by pointer, so readers never copy them and never wait for a
/// computation. Concurrency: reads are concurrent (data_mutex_ is held only to copy a
/// pointer or the Session message); computations on a session are serialized by
/// computation_mutex(), so two requests never compute the same modes twice.

#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "core/model/sheet.h"
#include "core/modes/linear_modes.h"
#include "modalfold/v1/service.pb.h"
#include "server/computation_lease.h"

namespace modalfold::server {

class SessionState {
 public:
  /// `now`: the store's clock (SessionStoreOptions::clock) at construction.
  SessionState(v1::Session session, v1::InlineMesh resolved_mesh,
               std::shared_ptr<const Sheet> sheet, std::string tenant,
               std::chrono::steady_clock::time_point now);

  const std::string& id() const { return id_; }
  /// The tenant that created the session (tenants.h): the only one that sees it.
  const std::string& tenant() const { return tenant_; }
  const std::shared_ptr<const Sheet>& sheet() const { return sheet_; }
  /// The reference mesh after loading, scaling and validation (what the Sheet was built on).
  const v1::InlineMesh& resolved_mesh() const { return resolved_mesh_; }

  /// A copy of the Session message, with cached_modes and last_used up to date.
  v1::Session snapshot() const;
  /// Cached modes of `mass`, or null.
  std::shared_ptr<const LinearModes> modes(MassModel mass) const;
  /// Every cached set (for persistence).
  std::map<MassModel, std::shared_ptr<const LinearModes>> all_modes() const;
  /// Replaces the cached set of modes->mass.
  void set_modes(std::shared_ptr<const LinearModes> modes);

  /// Marks the session used at `now` (TTL eviction counts from the last use); returns the
  /// wall-clock stamp recorded (Unix ms).
  std::int64_t touch(std::chrono::steady_clock::time_point now);
  /// A later last use than the stored one, learnt at load time (touch_log.h): idle time
  /// counts from `unix_ms` (not after now) if that is newer than what the session holds.
  void restore_last_used(std::int64_t unix_ms, std::chrono::steady_clock::time_point now);
  std::chrono::steady_clock::time_point last_used() const;
  /// True if touch() (or a modes change) happened since the last mark_persisted().
  bool dirty() const;
  void mark_persisted();

  /// Held for the whole of a computation on this session (modes, extrapolation, design).
  ComputationLease& computation_mutex() { return computation_mutex_; }

 private:
  const std::string id_;
  const std::string tenant_;
  const v1::InlineMesh resolved_mesh_;
  const std::shared_ptr<const Sheet> sheet_;
  mutable std::mutex data_mutex_;
  v1::Session session_;
  std::map<MassModel, std::shared_ptr<const LinearModes>> modes_;
  std::chrono::steady_clock::time_point last_used_;
  bool dirty_ = false;
  ComputationLease computation_mutex_;
};

}  // namespace modalfold::server
