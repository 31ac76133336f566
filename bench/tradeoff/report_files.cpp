#include "bench/tradeoff/report_files.h"

#include <filesystem>
#include <fstream>
#include <sstream>

namespace modalfold::bench {

Status prepare_output_directory(const std::string& dir) {
  std::error_code error;
  std::filesystem::create_directories(dir, error);
  if (error)
    return invalid_argument("--out: cannot create directory '" + dir + "': " + error.message());
  if (!std::filesystem::is_directory(dir))
    return invalid_argument("--out: '" + dir + "' is not a directory");
  return Status();
}

std::string read_hand_written(const std::string& path) {
  std::ifstream in(path);
  if (!in) return {};
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  const std::string begin = kHandWrittenBegin;
  const size_t start = text.find(begin);
  if (start == std::string::npos) return {};
  const size_t end = text.find(kHandWrittenEnd, start + begin.size());
  if (end == std::string::npos) return {};
  return text.substr(start + begin.size(), end - start - begin.size());
}

std::string hand_written_block(const std::string& text) {
  const std::string body = text.empty() ? "\n## Decision and findings\n\n*(Written by hand after a "
                                          "run; reruns keep the text between "
                                          "these markers.)*\n\n"
                                        : text;
  return std::string(kHandWrittenBegin) + body + kHandWrittenEnd + "\n";
}

Status write_file_atomically(const std::string& path, const std::string& content) {
  const std::string temporary = path + ".tmp";
  {
    std::ofstream out(temporary);
    if (!out) return internal_error("cannot write " + temporary);
    out << content;
    if (!out) return internal_error("failed writing " + temporary);
  }
  std::error_code error;
  std::filesystem::rename(temporary, path, error);
  if (error)
    return internal_error("cannot rename " + temporary + " to " + path + ": " + error.message());
  return Status();
}

}  // namespace modalfold::bench
