// Fuzz target: the health port guard's reading of what an unauthenticated client sends
// (Http2RequestMeter over the bytes of one connection, server/http2_request_meter.h). It must
// never crash, and its verdict may not depend on how the bytes were split into reads: the
// guard reads whatever the socket holds.
//
// Input: the client's bytes of one connection (seeds begin with the connection preface).
#include <string>

#include "server/grpc_limits.h"
#include "server/http2_request_meter.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const modalfold::server::Http2RequestLimits limits =
      modalfold::server::health_guard_limits().request;
  modalfold::server::Http2RequestMeter whole(limits);
  const modalfold::Status at_once = whole.consume({data, size});
  modalfold::server::Http2RequestMeter pieces(limits);
  modalfold::Status piecewise;
  // Reads of 1, 2, 3, ... bytes: every frame header split somewhere.
  for (std::size_t at = 0, piece = 1; at < size; at += piece, ++piece) {
    piecewise = pieces.consume({data + at, std::min(piece, size - at)});
  }
  modalfold::fuzz::require(at_once.ok() == piecewise.ok() && at_once.code() == piecewise.code(),
                           "the verdict does not depend on how the bytes were read");
  modalfold::fuzz::require(at_once.ok() || !whole.consume({data, size}).ok(),
                           "a refused connection stays refused");
  return 0;
}
