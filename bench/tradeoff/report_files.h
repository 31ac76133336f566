#pragma once
/// Files of the trade-off report: the output directory, and the hand-written part of
/// tradeoff.md that a rerun keeps (the text between kHandWrittenBegin and kHandWrittenEnd).

#include <string>

#include "core/common/status.h"

namespace modalfold::bench {

inline constexpr const char* kHandWrittenBegin =
    "<!-- hand-written: begin (reruns keep this part) -->";
inline constexpr const char* kHandWrittenEnd = "<!-- hand-written: end -->";

/// Creates `dir` (and its parents) if missing; an error names the directory.
Status prepare_output_directory(const std::string& dir);

/// The text between the markers in the file at `path`, markers excluded; empty when the file
/// or either marker is missing (a first run).
std::string read_hand_written(const std::string& path);

/// `text` between the markers, ready to append to the generated part; a placeholder when empty.
std::string hand_written_block(const std::string& text);

/// Writes `content` to `path` through a temporary file and a rename, so a failed write never
/// leaves a truncated report (and never loses the hand-written part).
Status write_file_atomically(const std::string& path, const std::string& content);

}  // namespace modalfold::bench
