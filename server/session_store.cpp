#include "server/session_store.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>

#include "core/common/log_escape.h"
#include "scene/scene_contact.h"
#include "scene/scene_convert.h"
#include "scene/scene_mesh.h"
#include "server/convert.h"
#include "server/durable_file.h"
#include "server/ids.h"
#include "server/list_paging.h"
#include "server/stored_modes.h"
#include "server/tenant_quotas.h"

namespace modalfold::server {
namespace {

/// The touch log records a session's use at most once per TTL / kTouchesPerTtl.
constexpr int kTouchesPerTtl = 10;
constexpr char kTouchLogName[] = "touch.log";

Status no_session(const std::string& id) {
  return not_found(fmt::format("session_id: no session \"{}\"", escape_for_log(id)));
}

Status session_taken(const std::string& id) {
  return {StatusCode::kAlreadyExists,
          fmt::format("{}: session \"{}\" already exists; propose another id", kSessionMetadataKey,
                      id)};
}

Status resource_exhausted(std::string message) {
  return {StatusCode::kResourceExhausted, std::move(message)};
}

/// The scene with its mesh replaced by the resolved arrays: converting it again gives the
/// same SheetSpec without touching the original source (file, generator).
v1::Scene with_resolved_mesh(v1::Scene scene, const v1::InlineMesh& mesh) {
  scene.mutable_mesh()->Clear();
  *scene.mutable_mesh()->mutable_inline_mesh() = mesh;
  return scene;
}

StatusOr<std::shared_ptr<const Sheet>> build_sheet(SheetSpec spec) {
  auto sheet = Sheet::create(std::move(spec));
  if (!sheet.ok()) return sheet.status();
  return std::make_shared<const Sheet>(std::move(sheet).value());
}

}  // namespace

SessionStore::SessionStore(SessionStoreOptions options) : options_(std::move(options)) {
  if (durable()) sessions_dir_ = std::filesystem::path(options_.data_dir) / "sessions";
}

StatusOr<std::unique_ptr<SessionStore>> SessionStore::open(SessionStoreOptions options) {
  std::unique_ptr<SessionStore> store(new SessionStore(std::move(options)));
  if (store->durable()) {
    MODALFOLD_RETURN_IF_ERROR(ensure_directory(store->sessions_dir_));
    if (store->options_.ttl.count() > 0) {
      const auto interval =
          std::max(std::chrono::milliseconds(1), store->options_.ttl / kTouchesPerTtl);
      auto log = TouchLog::open(store->sessions_dir_ / kTouchLogName, interval);
      if (!log.ok()) return log.status();
      store->touch_log_ = std::move(log).value();
    }
    store->load_all();
  }
  return store;
}

std::filesystem::path SessionStore::file_of(const std::string& id) const {
  return sessions_dir_ / (id + ".pb");
}

void SessionStore::load_all() {
  std::error_code error;
  for (const auto& entry : std::filesystem::directory_iterator(sessions_dir_, error)) {
    const std::filesystem::path& file = entry.path();
    if (is_temp_file(file)) {
      spdlog::warn("session store: removing unfinished write {}", file.string());
      std::error_code removal;  // not `error`, which reports the listing
      if (!std::filesystem::remove(file, removal) && removal) {
        spdlog::error("session store: cannot remove {}: {}", file.string(), removal.message());
      }
      continue;
    }
    if (file.extension() != ".pb") continue;
    auto session = load_one(file);
    if (!session.ok()) {
      move_aside(file, fmt::format("session store: {}", session.status().to_string()));
      continue;
    }
    sessions_.emplace((*session)->id(), std::move(session).value());
  }
  if (error)
    spdlog::error("session store: cannot list {}: {}", sessions_dir_.string(), error.message());
  spdlog::info("session store: {} sessions loaded from {}", sessions_.size(),
               sessions_dir_.string());
  recover_last_use();
  delete_files(evict_locked(clock_now()));
}

void SessionStore::recover_last_use() {
  if (!touch_log_) return;
  for (const auto& [id, unix_ms] : touch_log_->recovered()) {
    const auto it = sessions_.find(id);
    if (it == sessions_.end()) {
      touch_log_->forget(id);  // deleted before the restart: its lines go at the next rewrite
      continue;
    }
    // The use after the last line may have gone unrecorded: count from one interval later.
    it->second->restore_last_used(unix_ms + touch_log_->interval().count(), clock_now());
  }
}

StatusOr<std::shared_ptr<SessionState>> SessionStore::load_one(const std::filesystem::path& file) {
  auto bytes = read_whole_file(file);
  if (!bytes.ok()) return bytes.status();
  v1::StoredSession stored;
  if (!stored.ParseFromString(*bytes)) return invalid_argument("not a StoredSession message");
  const std::string& id = stored.session().id();
  if (!is_valid_id(id) || file.stem().string() != id) {
    return invalid_argument(
        fmt::format("session id \"{}\" does not match the file name", escape_for_log(id)));
  }
  auto converted = scene::to_sheet_spec(
      with_resolved_mesh(stored.session().scene(), stored.resolved_mesh()), "");
  if (!converted.ok()) return converted.status();
  auto sheet = build_sheet(std::move(converted->spec));
  if (!sheet.ok()) return sheet.status();
  auto state = std::make_shared<SessionState>(
      stored.session(), stored.resolved_mesh(), *sheet,
      stored.tenant().empty() ? std::string(kDefaultTenant) : stored.tenant(), clock_now());
  for (const auto& stored_modes : stored.modes()) {
    auto modes = from_stored_modes(stored_modes, (*sheet)->dof_count());
    if (!modes.ok()) return modes.status();
    state->set_modes(std::make_shared<const LinearModes>(std::move(modes).value()));
  }
  state->mark_persisted();
  return state;
}

Status SessionStore::persist(SessionState& session) {
  if (!durable()) return {};
  std::lock_guard persist_lock(persist_mutex_);
  {
    std::shared_lock lock(mutex_);
    const auto it = sessions_.find(session.id());
    if (it == sessions_.end() || it->second.get() != &session) return {};  // deleted meanwhile
  }
  v1::StoredSession stored;
  // Marked before the snapshot: a touch racing with this write leaves the session dirty.
  session.mark_persisted();
  *stored.mutable_session() = session.snapshot();
  *stored.mutable_resolved_mesh() = session.resolved_mesh();
  stored.set_tenant(session.tenant());
  for (const auto& [mass, modes] : session.all_modes()) {
    *stored.add_modes() = to_stored_modes(*modes);
  }
  return write_message_atomically(file_of(session.id()), stored);
}

void SessionStore::delete_files(const std::vector<std::string>& ids) {
  if (!durable() || ids.empty()) return;
  std::lock_guard persist_lock(persist_mutex_);
  for (const auto& id : ids) {
    if (touch_log_) touch_log_->forget(id);
    if (Status status = remove_file_durably(file_of(id)); !status.ok()) {
      spdlog::error("session store: {}", status.to_string());
    }
  }
}

Status SessionStore::room_locked(const std::string& tenant) const {
  if (static_cast<int>(sessions_.size()) >= options_.max_sessions) {
    return resource_exhausted(fmt::format(
        "session limit reached ({} sessions); delete one or wait for idle ones to expire",
        options_.max_sessions));
  }
  const int cap = quota_of(options_.own_session_caps, tenant, options_.max_sessions_per_tenant);
  if (cap > 0 && std::count_if(sessions_.begin(), sessions_.end(), [&](const auto& entry) {
                   return entry.second->tenant() == tenant;
                 }) >= cap) {
    return resource_exhausted(fmt::format(
        "tenant {} has {} sessions, its limit; delete one or wait for idle ones to expire", tenant,
        cap));
  }
  return {};
}

Status SessionStore::make_room(const std::string& tenant) {
  std::vector<std::string> evicted;
  Status room;
  {
    std::unique_lock lock(mutex_);
    evicted = evict_locked(clock_now());
    room = room_locked(tenant);
  }
  delete_files(evicted);
  return room;
}

StatusOr<std::shared_ptr<SessionState>> SessionStore::build_session(
    const v1::Scene& scene, const std::string& id, const std::string& tenant) const {
  if (scene.mesh().has_path() && !options_.allow_mesh_paths) {
    return invalid_argument(
        "mesh.path: this server does not read mesh files; send the mesh as mesh.inline_mesh");
  }
  scene::ConvertOptions convert;
  convert.max_vertices = options_.max_vertices;
  auto converted = scene::to_sheet_spec(scene, options_.mesh_base_dir, convert);
  if (!converted.ok()) return converted.status();
  v1::InlineMesh resolved = scene::to_inline_mesh(converted->spec.mesh);
  const MeshReport report = converted->report;
  auto sheet = build_sheet(std::move(converted->spec));
  if (!sheet.ok()) return sheet.status();
  // Checked when a session is made, not when a stored one is loaded: nothing stored is lost.
  MODALFOLD_RETURN_IF_ERROR(scene::check_activation_distance(scene.contact(), **sheet));

  v1::Session session;
  session.set_id(id);
  *session.mutable_scene() = scene;
  *session.mutable_summary() = to_session_summary(**sheet, report);
  session.set_created_unix_ms(unix_ms_now());
  session.set_last_used_unix_ms(session.created_unix_ms());
  session.set_routing_key(session.id());
  return std::make_shared<SessionState>(std::move(session), std::move(resolved), *sheet, tenant,
                                        clock_now());
}

Status SessionStore::admit(const std::shared_ptr<SessionState>& state) {
  {
    std::unique_lock lock(mutex_);
    MODALFOLD_RETURN_IF_ERROR(room_locked(state->tenant()));  // again: others came meanwhile
    if (!sessions_.emplace(state->id(), state).second) return session_taken(state->id());
  }
  if (Status status = persist(*state); !status.ok()) {
    std::unique_lock lock(mutex_);
    sessions_.erase(state->id());
    return Status(status.code(), fmt::format("cannot store the session: {}", status.message()));
  }
  if (touch_log_) touch_log_->record(state->id(), state->snapshot().last_used_unix_ms());
  return {};
}

StatusOr<std::shared_ptr<SessionState>> SessionStore::create(const v1::Scene& scene,
                                                             const std::string& proposed_id,
                                                             const std::string& tenant) {
  if (!proposed_id.empty() && !is_valid_id(proposed_id)) {
    return invalid_argument(fmt::format("{}: \"{}\" is not a session id (32 lower-case hex digits)",
                                        kSessionMetadataKey, escape_for_log(proposed_id)));
  }
  MODALFOLD_RETURN_IF_ERROR(make_room(tenant));
  if (!proposed_id.empty()) {
    std::shared_lock lock(mutex_);
    if (sessions_.contains(proposed_id))
      return session_taken(proposed_id);  // before the costly build
  }
  auto state = build_session(scene, proposed_id.empty() ? new_id() : proposed_id, tenant);
  if (!state.ok()) return state.status();
  MODALFOLD_RETURN_IF_ERROR(admit(*state));
  return state;
}

StatusOr<std::shared_ptr<SessionState>> SessionStore::get(const std::string& id,
                                                          const std::string& tenant) {
  std::shared_ptr<SessionState> state;
  {
    std::shared_lock lock(mutex_);
    const auto it = sessions_.find(id);
    if (it != sessions_.end() && it->second->tenant() == tenant) state = it->second;
  }
  if (state && expired(*state, clock_now())) {
    std::vector<std::string> evicted;
    {
      std::unique_lock lock(mutex_);
      evicted = evict_locked(clock_now());
      if (!sessions_.contains(id)) state.reset();
    }
    delete_files(evicted);
  }
  if (!state) return no_session(id);
  touch(*state);
  return state;
}

void SessionStore::touch(SessionState& session) {
  const std::int64_t unix_ms = session.touch(clock_now());
  if (touch_log_) touch_log_->record(session.id(), unix_ms);
}

std::vector<v1::Session> SessionStore::list(int page_size, const std::string& page_token_in,
                                            std::string* next_page_token,
                                            const std::string& tenant) {
  const std::string page_token = page_token_in;  // may alias *next_page_token
  page_size = served_page_size(page_size);
  std::vector<v1::Session> page;
  next_page_token->clear();
  std::vector<std::string> evicted;
  {
    std::unique_lock lock(mutex_);
    evicted = evict_locked(clock_now());
    auto it = page_token.empty() ? sessions_.begin() : sessions_.upper_bound(page_token);
    const auto next_of_tenant = [&] {
      while (it != sessions_.end() && it->second->tenant() != tenant) ++it;
    };
    for (next_of_tenant(); it != sessions_.end() && static_cast<int>(page.size()) < page_size;
         ++it, next_of_tenant()) {
      page.push_back(it->second->snapshot());
    }
    if (it != sessions_.end() && !page.empty()) *next_page_token = page.back().id();
  }
  delete_files(evicted);
  return page;
}

Status SessionStore::remove(const std::string& id, const std::string& tenant) {
  const auto owned = [&](const auto& it) {
    return it != sessions_.end() && it->second->tenant() == tenant;
  };
  if (!durable()) {
    std::unique_lock lock(mutex_);
    const auto it = sessions_.find(id);
    if (!owned(it)) return no_session(id);
    sessions_.erase(it);
    return {};
  }
  // The file goes first: a delete that cannot remove it (a read-only data dir) fails and
  // leaves the session served, instead of reporting an error for a session that is gone
  // until the next restart brings it back.
  std::lock_guard persist_lock(persist_mutex_);
  {
    std::shared_lock lock(mutex_);
    if (!owned(sessions_.find(id))) return no_session(id);
  }
  if (Status removed = remove_file_durably(file_of(id)); !removed.ok()) {
    return {removed.code(), fmt::format("cannot delete session {}: {}", id, removed.message())};
  }
  if (touch_log_) touch_log_->forget(id);
  std::unique_lock lock(mutex_);
  const auto it = sessions_.find(id);
  if (owned(it)) sessions_.erase(it);
  return {};
}

Status SessionStore::store_modes(SessionState& session, std::shared_ptr<const LinearModes> modes) {
  session.set_modes(std::move(modes));
  return persist(session);
}

std::chrono::steady_clock::time_point SessionStore::clock_now() const {
  return options_.clock ? options_.clock() : std::chrono::steady_clock::now();
}

bool SessionStore::expired(const SessionState& session,
                           std::chrono::steady_clock::time_point now) const {
  return options_.ttl.count() > 0 && now - session.last_used() > options_.ttl;
}

std::vector<std::string> SessionStore::evict_locked(std::chrono::steady_clock::time_point now) {
  std::vector<std::string> evicted;
  for (auto it = sessions_.begin(); it != sessions_.end();) {
    SessionState& session = *it->second;
    if (!expired(session, now) || !session.computation_mutex().try_lock()) {
      ++it;
      continue;
    }
    session.computation_mutex().unlock();
    spdlog::info("session store: evicting idle session {}", session.id());
    evicted.push_back(session.id());
    it = sessions_.erase(it);
  }
  return evicted;
}

int SessionStore::evict_expired() {
  std::vector<std::string> evicted;
  {
    std::unique_lock lock(mutex_);
    evicted = evict_locked(clock_now());
  }
  delete_files(evicted);
  return static_cast<int>(evicted.size());
}

void SessionStore::flush() {
  std::vector<std::shared_ptr<SessionState>> sessions;
  {
    std::shared_lock lock(mutex_);
    for (const auto& [id, session] : sessions_) {
      if (session->dirty()) sessions.push_back(session);
    }
  }
  for (const auto& session : sessions) {
    if (Status status = persist(*session); !status.ok()) {
      spdlog::error("session store: flushing {}: {}", session->id(), status.to_string());
    }
  }
}

int SessionStore::size() const {
  std::shared_lock lock(mutex_);
  return static_cast<int>(sessions_.size());
}

}  // namespace modalfold::server
