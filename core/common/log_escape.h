#pragma once
/// Text from the wire (ids, names, enum spellings) made safe to write into a log line or
/// an error message: one line, printable ASCII only, bounded length. Here, below every
/// layer, so that scene's messages and the server's logs use the same helper. Control characters,
/// terminal escapes (ESC, C1 bytes) and any byte outside printable ASCII become \n, \t,
/// \xNN; a backslash or a double quote is escaped, so the result can sit between quotes;
/// past `max_bytes` of input the rest is cut and counted ("...(+N bytes)").

#include <cstddef>
#include <string>
#include <string_view>

namespace modalfold {

/// Input bytes kept by default: a job id ("<32 hex>-<32 hex>", 65 bytes) with room to spare.
inline constexpr std::size_t kLoggedTextBytes = 80;

std::string escape_for_log(std::string_view text, std::size_t max_bytes = kLoggedTextBytes);

}  // namespace modalfold
