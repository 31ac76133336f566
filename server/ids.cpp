#include "server/ids.h"

#include <chrono>
#include <cstdint>
#include <random>

namespace modalfold::server {
namespace {

constexpr std::size_t kIdLength = 32;  // hex digits: 128 bits
constexpr char kJobIdSeparator = '-';
constexpr char kHexDigits[] = "0123456789abcdef";
constexpr int kBitsPerHexDigit = 4;
constexpr std::uint32_t kHexDigitMask = (1u << kBitsPerHexDigit) - 1;

}  // namespace

// Formatted by hand rather than with fmt so that the client library, which shares the id
// format, depends on nothing beyond the standard library.
std::string new_id() {
  std::random_device device;  // non-deterministic; a few calls per session or job
  constexpr int kDigitsPerDraw = 32 / kBitsPerHexDigit;  // random_device yields 32 bits
  std::string id;
  id.reserve(kIdLength);
  while (id.size() < kIdLength) {
    const std::uint32_t bits = static_cast<std::uint32_t>(device());
    for (int digit = kDigitsPerDraw - 1; digit >= 0; --digit) {
      id.push_back(kHexDigits[(bits >> (digit * kBitsPerHexDigit)) & kHexDigitMask]);
    }
  }
  return id;
}

bool is_valid_id(std::string_view id) {
  if (id.size() != kIdLength) return false;
  for (char c : id) {
    if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'))) return false;
  }
  return true;
}

std::string new_job_id(std::string_view session_id) {
  return std::string(session_id) + kJobIdSeparator + new_id();
}

bool is_valid_job_id(std::string_view id) {
  return id.size() == 2 * kIdLength + 1 && id[kIdLength] == kJobIdSeparator &&
         is_valid_id(id.substr(0, kIdLength)) && is_valid_id(id.substr(kIdLength + 1));
}

std::string_view session_of_job_id(std::string_view job_id) {
  return is_valid_job_id(job_id) ? job_id.substr(0, kIdLength) : std::string_view();
}

std::int64_t unix_ms_now() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace modalfold::server
