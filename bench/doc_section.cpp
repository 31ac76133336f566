#include "bench/doc_section.h"

#include <fmt/format.h>

#include "server/durable_file.h"

namespace modalfold::bench {

Status replace_doc_section(const std::string& path, const std::string& name,
                           const std::string& text) {
  auto document = server::read_whole_file(path);
  if (!document.ok()) return document.status();
  const std::string begin = fmt::format("<!-- {}:begin -->", name);
  const std::string end = fmt::format("<!-- {}:end -->", name);
  const std::size_t from = document->find(begin);
  const std::size_t to = from == std::string::npos ? from : document->find(end, from);
  if (to == std::string::npos) {
    return not_found(fmt::format("'{}' has no {} ... {} markers", path, begin, end));
  }
  const std::size_t body = from + begin.size();
  document->replace(body, to - body, "\n" + text + (text.ends_with('\n') ? "" : "\n"));
  return server::write_file_atomically(path, *document);
}

}  // namespace modalfold::bench
