#pragma once
/// A generated section of a Markdown document that people also edit: the text between
/// `<!-- NAME:begin -->` and `<!-- NAME:end -->` belongs to the tool named NAME (a benchmark, a
/// test run with a report file); everything around it is kept as it is.

#include <string>

#include "core/common/status.h"

namespace modalfold::bench {

/// Replaces what the file at `path` holds between the markers of `name` with `text`, written
/// atomically. NOT_FOUND when the file or a marker is missing: the document decides where its
/// sections go, not the tool.
Status replace_doc_section(const std::string& path, const std::string& name,
                           const std::string& text);

}  // namespace modalfold::bench
