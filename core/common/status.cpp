#include "core/common/status.h"

#include "core/common/enum_table.h"

namespace modalfold {

namespace {

constexpr TableRow<StatusCode, const char*> kStatusCodeNames[] = {
    {StatusCode::kOk, "OK"},
    {StatusCode::kInvalidArgument, "INVALID_ARGUMENT"},
    {StatusCode::kNotFound, "NOT_FOUND"},
    {StatusCode::kFailedPrecondition, "FAILED_PRECONDITION"},
    {StatusCode::kNumericalFailure, "NUMERICAL_FAILURE"},
    {StatusCode::kCancelled, "CANCELLED"},
    {StatusCode::kResourceExhausted, "RESOURCE_EXHAUSTED"},
    {StatusCode::kInternal, "INTERNAL"},
    {StatusCode::kAlreadyExists, "ALREADY_EXISTS"},
    {StatusCode::kUnavailable, "UNAVAILABLE"},
    {StatusCode::kUnauthenticated, "UNAUTHENTICATED"}};

}  // namespace

const char* status_code_name(StatusCode code) {
  return lookup_or(kStatusCodeNames, code, "UNKNOWN");
}

std::string Status::to_string() const {
  if (ok()) return "OK";
  return std::string(status_code_name(code_)) + ": " + message_;
}

}  // namespace modalfold
