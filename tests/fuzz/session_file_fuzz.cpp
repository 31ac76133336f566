// Fuzz target: a data directory's session files as the daemon loads them on start
// (SessionStore::open: DIR/sessions/<id>.pb, a StoredSession whose Sheet and cached modes are
// rebuilt, and the touch log DIR/sessions/touch.log). A file that cannot be loaded must be
// moved aside, never crash the daemon nor be lost; a loaded session's cached modes are
// answered as ComputeModes answers from its cache.
//
// Input: byte 0 even: the rest is a session file, named by the id it holds when that is a
// valid id (else by a fixed one, which the loader must then refuse); odd: the rest is the
// touch log.
#include <string>

#include "modalfold/v1/storage.pb.h"
#include "server/convert.h"
#include "server/ids.h"
#include "server/session_store.h"
#include "tests/fuzz/fuzz_support.h"

namespace {

namespace server = modalfold::server;

/// A well-formed id no input is likely to hold.
constexpr char kFallbackId[] = "0123456789abcdef0123456789abcdef";
constexpr char kTouchLog[] = "touch.log";

std::filesystem::path& data_dir() {
  static std::filesystem::path dir;
  return dir;
}

/// The file name the bytes get, and the tenant a session loaded from them belongs to (the
/// store answers a session only to its tenant; a file without one is the default tenant's).
struct Identity {
  std::string file_name;
  std::string tenant;
};

Identity identity_of(std::string_view bytes) {
  modalfold::v1::StoredSession stored;
  if (!stored.ParseFromArray(bytes.data(), static_cast<int>(bytes.size()))) {
    return {std::string(kFallbackId) + ".pb", server::kDefaultTenant};
  }
  const std::string& id = stored.session().id();
  return {(server::is_valid_id(id) ? id : std::string(kFallbackId)) + ".pb",
          stored.tenant().empty() ? std::string(server::kDefaultTenant) : stored.tenant()};
}

void load_session_file(std::string_view bytes) {
  const std::filesystem::path sessions = data_dir() / "sessions";
  const Identity identity = identity_of(bytes);
  const std::filesystem::path file = sessions / identity.file_name;
  modalfold::fuzz::write_file(file, bytes);
  server::SessionStoreOptions options;
  options.data_dir = data_dir().string();
  options.ttl = std::chrono::milliseconds(0);  // no touch log, no eviction: only the file
  auto store = server::SessionStore::open(options);
  modalfold::fuzz::require(store.ok(), "the store opens whatever a session file holds");
  const bool loaded = (*store)->size() == 1;
  const bool kept = std::filesystem::exists(file);
  modalfold::fuzz::require(loaded == kept,
                           "a file is loaded or moved aside, never both or neither");
  if (loaded) {
    auto session = (*store)->get(file.stem().string(), identity.tenant);
    modalfold::fuzz::require(session.ok(), "a loaded session is found by its id, for its tenant");
    for (const auto& [mass, modes] : (*session)->all_modes()) {
      (void)server::to_modes_result(*modes, static_cast<int>(modes->eigenvalues.size()), true, 0.0);
    }
  }
  store->reset();
  modalfold::fuzz::require(modalfold::fuzz::take_entries(sessions) == 1, "nothing lost or added");
}

void load_touch_log(std::string_view bytes) {
  const std::filesystem::path sessions = data_dir() / "sessions";
  modalfold::fuzz::write_file(sessions / kTouchLog, bytes);
  server::SessionStoreOptions options;
  options.data_dir = data_dir().string();
  options.ttl = std::chrono::hours(1);
  auto store = server::SessionStore::open(options);
  modalfold::fuzz::require(store.ok(), "the store opens whatever its touch log holds");
  store->reset();
  (void)modalfold::fuzz::take_entries(sessions);
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  data_dir() = modalfold::fuzz::init_store_fuzzer("sessions");
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string_view rest = modalfold::fuzz::as_text(data + 1, size - 1);
  if (data[0] % 2 == 0) {
    load_session_file(rest);
  } else {
    load_touch_log(rest);
  }
  return 0;
}
