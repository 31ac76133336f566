// Fuzz target: a data directory's job files as the daemon loads them on start
// (JobRunner::open: DIR/jobs/<id>.pb, a StoredJob or an older bare Job; a job not done is
// marked interrupted and written back). A file that cannot be loaded must be moved aside,
// never crash the daemon nor be lost.
//
// Input: a job file, named by the id it holds when that is a valid job or session id (else
// by a fixed one, which the loader must then refuse).
#include <string>

#include "modalfold/v1/storage.pb.h"
#include "server/ids.h"
#include "server/job_runner.h"
#include "server/worker_pool.h"
#include "tests/fuzz/fuzz_support.h"

namespace {

namespace server = modalfold::server;

constexpr char kFallbackId[] = "0123456789abcdef0123456789abcdef-0123456789abcdef0123456789abcdef";

std::filesystem::path& data_dir() {
  static std::filesystem::path dir;
  return dir;
}

bool valid(const std::string& id) { return server::is_valid_job_id(id) || server::is_valid_id(id); }

std::string file_name_for(std::string_view bytes) {
  const int size = static_cast<int>(bytes.size());
  modalfold::v1::StoredJob stored;
  if (stored.ParseFromArray(bytes.data(), size) && valid(stored.job().id()))
    return stored.job().id() + ".pb";
  modalfold::v1::Job bare;
  if (bare.ParseFromArray(bytes.data(), size) && valid(bare.id())) return bare.id() + ".pb";
  return std::string(kFallbackId) + ".pb";
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  data_dir() = modalfold::fuzz::init_store_fuzzer("jobs");
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static server::WorkerPool pool(1, 1);
  const std::string_view bytes = modalfold::fuzz::as_text(data, size);
  const std::filesystem::path jobs = data_dir() / "jobs";
  const std::filesystem::path file = jobs / file_name_for(bytes);
  modalfold::fuzz::write_file(file, bytes);
  server::JobRunnerOptions options;
  options.data_dir = data_dir().string();
  options.job_ttl = std::chrono::milliseconds(0);  // the file's age must not decide
  auto runner = server::JobRunner::open(pool, options);
  modalfold::fuzz::require(runner.ok(), "the runner opens whatever a job file holds");
  const bool loaded = (*runner)->size() == 1;
  const bool kept = std::filesystem::exists(file);
  modalfold::fuzz::require(loaded == kept,
                           "a file is loaded or moved aside, never both or neither");
  runner->reset();
  modalfold::fuzz::require(modalfold::fuzz::take_entries(jobs) == 1, "nothing lost or added");
  return 0;
}
