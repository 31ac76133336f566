#include "server/http2_request_meter.h"

#include <fmt/format.h>

#include <algorithm>

namespace modalfold::server {
namespace {

// Frame types and flags a request's size depends on (RFC 9113, section 6).
constexpr std::uint8_t kFrameData = 0x0;
constexpr std::uint8_t kFrameHeaders = 0x1;
constexpr std::uint8_t kFrameRstStream = 0x3;
constexpr std::uint8_t kFrameContinuation = 0x9;
constexpr std::uint8_t kFlagEndStream = 0x1;
constexpr std::uint8_t kFlagEndHeaders = 0x4;
/// The stream identifier's top bit is reserved.
constexpr std::uint32_t kStreamIdMask = 0x7fffffff;

Status exhausted(std::string message) {
  return {StatusCode::kResourceExhausted, std::move(message)};
}

}  // namespace

Status Http2RequestMeter::consume(std::span<const std::uint8_t> bytes) {
  std::size_t at = 0;
  while (verdict_.ok() && at < bytes.size()) {
    const std::size_t left = bytes.size() - at;
    if (preface_left_ > 0) {
      const std::size_t n = std::min(preface_left_, left);
      preface_left_ -= n;
      at += n;
    } else if (payload_left_ > 0) {
      const std::size_t n = std::min(payload_left_, left);
      payload_left_ -= n;
      at += n;
    } else {
      const std::size_t n = std::min(kFrameHeaderBytes - header_have_, left);
      std::copy_n(bytes.data() + at, n, header_ + header_have_);
      header_have_ += n;
      at += n;
      if (header_have_ == kFrameHeaderBytes) {
        header_have_ = 0;
        verdict_ = begin_frame();
      }
    }
  }
  return verdict_;
}

/// A whole frame header is in header_: counts its payload against the limits.
Status Http2RequestMeter::begin_frame() {
  const std::size_t length =
      (std::size_t{header_[0]} << 16) | (std::size_t{header_[1]} << 8) | std::size_t{header_[2]};
  const std::uint8_t type = header_[3];
  const std::uint8_t flags = header_[4];
  const std::uint32_t stream_id =
      ((std::uint32_t{header_[5]} << 24) | (std::uint32_t{header_[6]} << 16) |
       (std::uint32_t{header_[7]} << 8) | std::uint32_t{header_[8]}) &
      kStreamIdMask;
  payload_left_ = length;
  if (length > limits_.max_frame_bytes) {
    return exhausted(fmt::format("a frame of {} bytes exceeds the limit of {}", length,
                                 limits_.max_frame_bytes));
  }
  if (stream_id == 0) return {};
  if (type == kFrameRstStream) {
    streams_.erase(stream_id);
    return {};
  }
  if (type != kFrameData && type != kFrameHeaders && type != kFrameContinuation) return {};
  if (!streams_.contains(stream_id) && streams_.size() >= limits_.max_open_streams) {
    return exhausted(fmt::format("more than {} streams open", limits_.max_open_streams));
  }
  StreamRequest& stream = streams_[stream_id];
  if (type == kFrameData) {
    stream.body_bytes += length;
    if (stream.body_bytes > limits_.max_body_bytes) {
      return exhausted(fmt::format("stream {}'s request body exceeds {} bytes", stream_id,
                                   limits_.max_body_bytes));
    }
  } else {
    stream.header_block_bytes += length;
    stream.headers_complete = (flags & kFlagEndHeaders) != 0;
    if (stream.header_block_bytes > limits_.max_header_block_bytes) {
      return exhausted(fmt::format("stream {}'s headers exceed {} bytes", stream_id,
                                   limits_.max_header_block_bytes));
    }
  }
  // CONTINUATION carries no END_STREAM of its own: it completes the HEADERS' one.
  if (type != kFrameContinuation && (flags & kFlagEndStream) != 0) stream.ended = true;
  forget_if_done(stream_id);
  return {};
}

void Http2RequestMeter::forget_if_done(std::uint32_t stream_id) {
  const auto it = streams_.find(stream_id);
  if (it != streams_.end() && it->second.ended && it->second.headers_complete) streams_.erase(it);
}

}  // namespace modalfold::server
