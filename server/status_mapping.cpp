#include "server/status_mapping.h"

#include "core/common/enum_table.h"

namespace modalfold::server {

namespace {

using Grpc = grpc::StatusCode;
/// A numerical failure is ABORTED: the input was well formed, the computation gave up.
constexpr TableRow<StatusCode, grpc::StatusCode> kGrpcCodes[] = {
    {StatusCode::kOk, Grpc::OK},
    {StatusCode::kInvalidArgument, Grpc::INVALID_ARGUMENT},
    {StatusCode::kNotFound, Grpc::NOT_FOUND},
    {StatusCode::kFailedPrecondition, Grpc::FAILED_PRECONDITION},
    {StatusCode::kNumericalFailure, Grpc::ABORTED},
    {StatusCode::kCancelled, Grpc::CANCELLED},
    {StatusCode::kResourceExhausted, Grpc::RESOURCE_EXHAUSTED},
    {StatusCode::kInternal, Grpc::INTERNAL},
    {StatusCode::kAlreadyExists, Grpc::ALREADY_EXISTS},
    {StatusCode::kUnavailable, Grpc::UNAVAILABLE},
    {StatusCode::kUnauthenticated, Grpc::UNAUTHENTICATED}};

constexpr TableRow<grpc::StatusCode, const char*> kGrpcCodeNames[] = {
    {Grpc::OK, "OK"},
    {Grpc::CANCELLED, "CANCELLED"},
    {Grpc::UNKNOWN, "UNKNOWN"},
    {Grpc::INVALID_ARGUMENT, "INVALID_ARGUMENT"},
    {Grpc::DEADLINE_EXCEEDED, "DEADLINE_EXCEEDED"},
    {Grpc::NOT_FOUND, "NOT_FOUND"},
    {Grpc::ALREADY_EXISTS, "ALREADY_EXISTS"},
    {Grpc::PERMISSION_DENIED, "PERMISSION_DENIED"},
    {Grpc::UNAUTHENTICATED, "UNAUTHENTICATED"},
    {Grpc::RESOURCE_EXHAUSTED, "RESOURCE_EXHAUSTED"},
    {Grpc::FAILED_PRECONDITION, "FAILED_PRECONDITION"},
    {Grpc::ABORTED, "ABORTED"},
    {Grpc::OUT_OF_RANGE, "OUT_OF_RANGE"},
    {Grpc::UNIMPLEMENTED, "UNIMPLEMENTED"},
    {Grpc::INTERNAL, "INTERNAL"},
    {Grpc::UNAVAILABLE, "UNAVAILABLE"},
    {Grpc::DATA_LOSS, "DATA_LOSS"}};

}  // namespace

grpc::StatusCode to_grpc_code(StatusCode code) {
  return lookup_or(kGrpcCodes, code, grpc::StatusCode::UNKNOWN);
}

grpc::Status to_grpc_status(const Status& status) {
  if (status.ok()) return grpc::Status::OK;
  std::string message = status.message();
  if (status.code() == StatusCode::kNumericalFailure) message = "numerical failure: " + message;
  return {to_grpc_code(status.code()), message};
}

const char* grpc_code_name(grpc::StatusCode code) {
  return lookup_or(kGrpcCodeNames, code, "UNKNOWN");
}

}  // namespace modalfold::server
