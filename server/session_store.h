#pragma once
/// Sessions in memory, and — with a data directory — on disk, one file per session:
/// DIR/sessions/<id>.pb holds a v1::StoredSession (scene, summary, resolved mesh, cached
/// modes, its tenant), replaced atomically on every change (see durable_file.h). On open,
/// every file is loaded and its Sheet rebuilt from the resolved mesh; an unreadable or
/// inconsistent file is moved aside to `<id>.pb.corrupt` and logged, never fatal.
///
/// Tenants: a session belongs to the tenant that created it; every lookup names the
/// caller's tenant, and another tenant's session is NOT_FOUND (and absent from lists).
///
/// Concurrency: the session map is guarded by a std::shared_mutex (lookups shared, create /
/// delete / evict exclusive); each SessionState guards itself — reads concurrent,
/// computations serialized per session (SessionState::computation_mutex()).
///
/// Limits: at most `max_sessions` sessions (RESOURCE_EXHAUSTED beyond), and at most
/// `max_sessions_per_tenant` of one tenant; meshes of at most `max_vertices` vertices
/// (INVALID_ARGUMENT naming the mesh source).
/// TTL: a session idle for longer than `ttl` (0 = never) is evicted, lazily: every create(),
/// list() and evict_expired() sweeps the map, get() checks the session asked for. A session
/// whose computation is running is never evicted. Every use goes to the touch log
/// (touch_log.h, at most one line per session per TTL/10), so a restart after a crash
/// counts idle time from the last use, not from the last time the session file was written.

#include <chrono>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <shared_mutex>
#include <string>
#include <vector>

#include "core/common/status.h"
#include "modalfold/v1/service.pb.h"
#include "server/ids.h"
#include "server/session_state.h"
#include "server/touch_log.h"

namespace modalfold::server {

struct SessionStoreOptions {
  std::string data_dir;  ///< "" = memory only
  int max_sessions = 64;
  int max_vertices = 100000;
  int max_sessions_per_tenant = 0;  ///< 0 = only max_sessions
  /// Tenants with a cap of their own in place of max_sessions_per_tenant (tenant_quotas.h).
  std::map<std::string, int> own_session_caps{};
  std::chrono::milliseconds ttl{std::chrono::hours(24)};
  /// Resolve relative `mesh.path` against this folder; paths are refused when false
  /// (a remote client must not make the server read its files).
  bool allow_mesh_paths = false;
  std::string mesh_base_dir;
  /// The time idle sessions are measured by; empty = std::chrono::steady_clock::now. Tests
  /// set it to step through lifetimes without waiting.
  std::function<std::chrono::steady_clock::time_point()> clock;
};

class SessionStore {
 public:
  /// Creates DIR/sessions if needed and loads what it holds.
  static StatusOr<std::unique_ptr<SessionStore>> open(SessionStoreOptions options);

  /// Validates and converts the scene, builds the Sheet, stores (and persists) the session
  /// under `proposed_id` (the client's choice: INVALID_ARGUMENT unless it is a well-formed id,
  /// ALREADY_EXISTS if taken) or, when that is empty, under a fresh id.
  /// The session belongs to `tenant`.
  StatusOr<std::shared_ptr<SessionState>> create(const v1::Scene& scene,
                                                 const std::string& proposed_id = {},
                                                 const std::string& tenant = kDefaultTenant);
  /// NOT_FOUND for unknown (or expired) ids and for other tenants' sessions. Marks the
  /// session used.
  StatusOr<std::shared_ptr<SessionState>> get(const std::string& id,
                                              const std::string& tenant = kDefaultTenant);
  /// `tenant`'s sessions ordered by id, after `page_token` (the last id of the previous page).
  std::vector<v1::Session> list(int page_size, const std::string& page_token,
                                std::string* next_page_token,
                                const std::string& tenant = kDefaultTenant);
  /// NOT_FOUND for unknown ids and other tenants' sessions; removes the file too.
  Status remove(const std::string& id, const std::string& tenant = kDefaultTenant);
  /// Marks the session used now (in memory and in the touch log).
  void touch(SessionState& session);

  /// Caches `modes` in the session and persists it (unless the session was removed meanwhile).
  Status store_modes(SessionState& session, std::shared_ptr<const LinearModes> modes);

  /// Evicts idle sessions now; returns how many.
  int evict_expired();
  /// Writes every session whose last-use stamp changed since it was last written.
  void flush();

  int size() const;
  const SessionStoreOptions& options() const { return options_; }

 private:
  explicit SessionStore(SessionStoreOptions options);
  void load_all();
  StatusOr<std::shared_ptr<SessionState>> load_one(const std::filesystem::path& file);
  Status persist(SessionState& session);
  /// RESOURCE_EXHAUSTED when the server or `tenant` holds as many sessions as it may; caller
  /// holds mutex_.
  Status room_locked(const std::string& tenant) const;
  /// Evicts idle sessions, then room_locked().
  Status make_room(const std::string& tenant);
  /// Converts and builds a new session's Sheet (the costly step, under no lock).
  StatusOr<std::shared_ptr<SessionState>> build_session(const v1::Scene& scene,
                                                        const std::string& id,
                                                        const std::string& tenant) const;
  /// Adds a built session to the map if there is still room, and stores it.
  Status admit(const std::shared_ptr<SessionState>& state);
  std::filesystem::path file_of(const std::string& id) const;
  bool durable() const { return !options_.data_dir.empty(); }
  /// The clock of the options.
  std::chrono::steady_clock::time_point clock_now() const;
  bool expired(const SessionState& session, std::chrono::steady_clock::time_point now) const;
  /// Removes expired sessions from the map and returns their ids; caller holds mutex_
  /// exclusively, then calls delete_files() on the result after unlocking.
  std::vector<std::string> evict_locked(std::chrono::steady_clock::time_point now);
  void delete_files(const std::vector<std::string>& ids);
  /// Applies the touch log's stamps to the sessions just loaded (caller holds mutex_ or is
  /// open()).
  void recover_last_use();

  const SessionStoreOptions options_;
  std::filesystem::path sessions_dir_;
  mutable std::shared_mutex mutex_;
  /// Serializes file writes and deletions, so that a write racing with a delete can never
  /// resurrect a deleted session's file. Lock order: persist_mutex_, then mutex_.
  std::mutex persist_mutex_;
  std::map<std::string, std::shared_ptr<SessionState>> sessions_;
  std::unique_ptr<TouchLog> touch_log_;  ///< with a data dir and a TTL
};

}  // namespace modalfold::server
