#pragma once
/// Reads the bytes an HTTP/2 client sends (RFC 9113: the connection preface, then frames of
/// a 9-byte header and a payload) as they pass, and says once they exceed what a small
/// request needs: a frame larger than the server accepts, a stream's request body (DATA
/// payload, padding included) or header block larger than its limit, or more open streams
/// than allowed. It judges each frame from its header, before any of its payload is passed
/// on, so a guard that stops forwarding at the verdict has let through no more than the
/// limits and one read. It does not check the protocol otherwise: the server behind it does.

#include <cstddef>
#include <cstdint>
#include <map>
#include <span>

#include "core/common/status.h"

namespace modalfold::server {

struct Http2RequestLimits {
  std::size_t max_frame_bytes = 0;         ///< a frame's payload (SETTINGS_MAX_FRAME_SIZE)
  std::size_t max_body_bytes = 0;          ///< DATA payload of one stream, padding included
  std::size_t max_header_block_bytes = 0;  ///< HEADERS + CONTINUATION payload of one stream
  std::size_t max_open_streams = 0;        ///< streams with a request not yet ended
};

class Http2RequestMeter {
 public:
  explicit Http2RequestMeter(const Http2RequestLimits& limits) : limits_(limits) {}

  /// Takes the client's next bytes. RESOURCE_EXHAUSTED naming the limit once one is
  /// exceeded, and from then on.
  Status consume(std::span<const std::uint8_t> bytes);

  /// Streams with a request not yet ended (for tests).
  std::size_t open_streams() const { return streams_.size(); }

 private:
  /// What one stream has sent of its request so far.
  struct StreamRequest {
    std::size_t body_bytes = 0;
    std::size_t header_block_bytes = 0;
    bool ended = false;            ///< END_STREAM seen
    bool headers_complete = true;  ///< no CONTINUATION outstanding
  };

  Status begin_frame();
  void forget_if_done(std::uint32_t stream_id);

  /// "PRI * HTTP/2.0\r\n\r\nSM\r\n\r\n", which the client sends before any frame.
  static constexpr std::size_t kConnectionPrefaceBytes = 24;
  static constexpr std::size_t kFrameHeaderBytes = 9;

  Http2RequestLimits limits_;
  std::size_t preface_left_ = kConnectionPrefaceBytes;
  std::uint8_t header_[kFrameHeaderBytes] = {};
  std::size_t header_have_ = 0;
  std::size_t payload_left_ = 0;  ///< of the frame being passed
  std::map<std::uint32_t, StreamRequest> streams_;
  Status verdict_;
};

}  // namespace modalfold::server
