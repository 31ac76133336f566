#pragma once
/// Crash-safe files for the data directory: a write lands whole or not at all.
/// write_file_atomically: temp file in the same directory, write, fsync the file, rename over
/// the target, fsync the directory (so the rename itself survives a power cut).

#include <google/protobuf/message_lite.h>

#include <filesystem>
#include <functional>
#include <string>
#include <string_view>

#include "core/common/status.h"

namespace modalfold::server {

/// `what` failed on `path` with errno `error`: RESOURCE_EXHAUSTED when there is no room (a
/// full disk, a quota, a file-size limit), FAILED_PRECONDITION when the directory may not be
/// written (read-only, immutable, permissions), NOT_FOUND, else INTERNAL.
Status io_error(std::string_view what, const std::filesystem::path& path, int error);

Status write_file_atomically(const std::filesystem::path& path, const std::string& bytes);

/// A message's bytes, or INTERNAL when protobuf cannot serialize it (over 2 GiB): a failed
/// serialization must never reach a file as empty or partial bytes.
StatusOr<std::string> serialize_message(const google::protobuf::MessageLite& message);
/// How a store turns its records into bytes: serialize_message, or a test's failing stand-in.
using MessageSerializer =
    std::function<StatusOr<std::string>(const google::protobuf::MessageLite&)>;
/// Serializes with `serialize`, then writes atomically; when either fails, the previous file
/// is left as it was.
Status write_message_atomically(const std::filesystem::path& path,
                                const google::protobuf::MessageLite& message,
                                const MessageSerializer& serialize = serialize_message);

/// Moves a file that cannot be loaded out of the way, to `<path>.corrupt` (or
/// `<path>.corrupt-N` if that exists), and logs it at error level with `why`, so that it is
/// neither loaded again nor lost. Returns where it went (empty if the rename failed; logged).
std::filesystem::path move_aside(const std::filesystem::path& path, std::string_view why);

/// Reads a whole file; NOT_FOUND if it cannot be opened.
StatusOr<std::string> read_whole_file(const std::filesystem::path& path);

/// Unlinks `path` (a missing file is fine) and fsyncs its directory.
Status remove_file_durably(const std::filesystem::path& path);

/// Creates `dir` (and parents) if needed, fsyncing the parent of each directory it creates
/// so that a new directory survives a crash before its first file does.
Status ensure_directory(const std::filesystem::path& dir);

/// True for the temp files write_file_atomically leaves behind if the process dies mid-write.
bool is_temp_file(const std::filesystem::path& path);

}  // namespace modalfold::server
