#pragma once
/// Sizes in messages and logs: the one way core and the server write an amount of memory.

#include <cstdint>
#include <string>

namespace modalfold {

/// "1.5 GiB", "320 MiB", "12 KiB", "100 B".
std::string format_bytes(std::int64_t bytes);

}  // namespace modalfold
