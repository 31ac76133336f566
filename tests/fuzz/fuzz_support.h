#pragma once
/// What every fuzz target shares: the input as text, logs silenced (a reader that logs every
/// bad input would spend the run writing), a scratch data directory, and the check that turns
/// a broken property into a crash libFuzzer reports.

#include <google/protobuf/stubs/logging.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <string_view>

namespace modalfold::fuzz {

inline std::string_view as_text(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

/// Called from LLVMFuzzerInitialize: nothing below critical reaches the terminal.
inline void quiet_logs() { spdlog::set_level(spdlog::level::critical); }

/// The same for protobuf's own log (it reports every string field with invalid UTF-8), in the
/// targets that parse messages: a null handler discards.
inline void quiet_protobuf_logs() { google::protobuf::SetLogHandler(nullptr); }

/// A property the code promises does not hold for this input: abort, so that libFuzzer keeps
/// the input as a crash.
inline void require(bool holds, const char* what) {
  if (holds) return;
  std::fprintf(stderr, "fuzz property broken: %s\n", what);
  std::abort();
}

/// A fresh directory of this process under the system's temp folder (left for the OS to
/// clean: the fuzzer exits without running destructors).
inline std::filesystem::path scratch_dir(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("modalfold-fuzz-" + name + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

/// The start of a fuzzer of a store's files: quiet logs, and a fresh data dir holding the
/// store's own folder `store` (e.g. "sessions"), returned.
inline std::filesystem::path init_store_fuzzer(const std::string& store) {
  quiet_logs();
  quiet_protobuf_logs();
  std::filesystem::path dir = scratch_dir(store);
  std::filesystem::create_directories(dir / store);
  return dir;
}

/// Writes `bytes` to `path` (replacing it); aborts if it cannot, as the run would be meaningless.
inline void write_file(const std::filesystem::path& path, std::string_view bytes) {
  std::FILE* file = std::fopen(path.c_str(), "wb");
  require(file != nullptr, "scratch file opens");
  require(std::fwrite(bytes.data(), 1, bytes.size(), file) == bytes.size(), "scratch file written");
  require(std::fclose(file) == 0, "scratch file closed");
}

/// How many entries `dir` holds; then it is emptied for the next input.
inline int take_entries(const std::filesystem::path& dir) {
  int count = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    std::filesystem::remove_all(entry.path());
    ++count;
  }
  return count;
}

}  // namespace modalfold::fuzz
