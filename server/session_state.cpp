#include "server/session_state.h"

#include <algorithm>

#include "scene/solver_settings.h"
#include "server/ids.h"

namespace modalfold::server {

SessionState::SessionState(v1::Session session, v1::InlineMesh resolved_mesh,
                           std::shared_ptr<const Sheet> sheet, std::string tenant,
                           std::chrono::steady_clock::time_point now)
    : id_(session.id()),
      tenant_(std::move(tenant)),
      resolved_mesh_(std::move(resolved_mesh)),
      sheet_(std::move(sheet)),
      session_(std::move(session)),
      last_used_(now) {
  // A reloaded session keeps its age: count idle time from the stored wall-clock stamp.
  const std::int64_t stored = session_.last_used_unix_ms();
  const std::int64_t unix_now = unix_ms_now();
  if (stored > 0 && stored < unix_now) last_used_ -= std::chrono::milliseconds(unix_now - stored);
}

v1::Session SessionState::snapshot() const {
  std::lock_guard lock(data_mutex_);
  return session_;
}

std::shared_ptr<const LinearModes> SessionState::modes(MassModel mass) const {
  std::lock_guard lock(data_mutex_);
  const auto it = modes_.find(mass);
  return it == modes_.end() ? nullptr : it->second;
}

std::map<MassModel, std::shared_ptr<const LinearModes>> SessionState::all_modes() const {
  std::lock_guard lock(data_mutex_);
  return modes_;
}

void SessionState::set_modes(std::shared_ptr<const LinearModes> modes) {
  std::lock_guard lock(data_mutex_);
  const MassModel mass = modes->mass;
  (*session_.mutable_cached_modes())[scene::mass_model_name(mass)] =
      static_cast<int>(modes->vectors.cols());
  modes_[mass] = std::move(modes);
  dirty_ = true;
}

std::int64_t SessionState::touch(std::chrono::steady_clock::time_point now) {
  std::lock_guard lock(data_mutex_);
  last_used_ = now;
  session_.set_last_used_unix_ms(unix_ms_now());
  dirty_ = true;
  return session_.last_used_unix_ms();
}

void SessionState::restore_last_used(std::int64_t unix_ms,
                                     std::chrono::steady_clock::time_point now) {
  std::lock_guard lock(data_mutex_);
  const std::int64_t unix_now = unix_ms_now();
  unix_ms = std::min(unix_ms, unix_now);
  if (unix_ms <= session_.last_used_unix_ms()) return;
  last_used_ = now - std::chrono::milliseconds(unix_now - unix_ms);
  session_.set_last_used_unix_ms(unix_ms);
  dirty_ = true;
}

std::chrono::steady_clock::time_point SessionState::last_used() const {
  std::lock_guard lock(data_mutex_);
  return last_used_;
}

bool SessionState::dirty() const {
  std::lock_guard lock(data_mutex_);
  return dirty_;
}

void SessionState::mark_persisted() {
  std::lock_guard lock(data_mutex_);
  dirty_ = false;
}

}  // namespace modalfold::server
