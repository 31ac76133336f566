#pragma once
/// Session and job ids, the metadata key that routes by them, and wall-clock stamps.
///
/// A session id is 32 lower-case hex digits (128 random bits), chosen by the client that
/// creates the session (or by the server when the client proposes none). It is also the
/// session's routing key: every call that concerns a session, CreateSession included,
/// carries it as metadata kSessionMetadataKey, so a proxy hashing on that key (Envoy's ring
/// hash, deploy/README.md) pins the session to one replica from its first call. A job id is
/// "<session id>-<32 hex digits>", so a process that knows only a job id can still route.

#include <cstdint>
#include <string>
#include <string_view>

namespace modalfold {

/// Deploy checks grep for this key in this file; keep it verbatim.
inline constexpr char kSessionMetadataKey[] = "x-modalfold-session";

}  // namespace modalfold

namespace modalfold::server {

std::string new_id();
/// True for strings new_id() can produce; ids become file names, so nothing else is accepted.
bool is_valid_id(std::string_view id);

/// A fresh id for a job of `session_id`.
std::string new_job_id(std::string_view session_id);
/// True for strings new_job_id() can produce from a valid session id.
bool is_valid_job_id(std::string_view id);
/// The session id a job id starts with; empty when `job_id` is not a valid job id.
std::string_view session_of_job_id(std::string_view job_id);

/// The tenant of every call when no token is configured, and of --auth-token-file's token
/// (tenants.h); also the owner of records stored before records named their tenant.
inline constexpr char kDefaultTenant[] = "default";

/// Milliseconds since the Unix epoch, now.
std::int64_t unix_ms_now();

}  // namespace modalfold::server
