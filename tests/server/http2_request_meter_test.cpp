/// Http2RequestMeter: what it lets through and where it stops a client, frame by frame,
/// including frames split across reads (a read may end anywhere).

#include "server/http2_request_meter.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

namespace modalfold::server {
namespace {

using FrameBytes = std::vector<std::uint8_t>;

constexpr std::uint8_t kData = 0x0;
constexpr std::uint8_t kHeaders = 0x1;
constexpr std::uint8_t kRstStream = 0x3;
constexpr std::uint8_t kSettings = 0x4;
constexpr std::uint8_t kContinuation = 0x9;
constexpr std::uint8_t kEndStream = 0x1;
constexpr std::uint8_t kEndHeaders = 0x4;

Http2RequestLimits meter_test_limits() {
  Http2RequestLimits limits;
  limits.max_frame_bytes = 1000;
  limits.max_body_bytes = 300;
  limits.max_header_block_bytes = 200;
  limits.max_open_streams = 2;
  return limits;
}

FrameBytes h2_preface() {
  const std::string text = "PRI * HTTP/2.0\r\n\r\nSM\r\n\r\n";
  return {text.begin(), text.end()};
}

/// A frame: its 9-byte header (length, type, flags, stream id) and `length` payload bytes.
FrameBytes h2_frame(std::uint8_t type, std::uint8_t flags, std::uint32_t stream,
                    std::size_t length) {
  FrameBytes bytes(9 + length, 0x2a);
  bytes[0] = static_cast<std::uint8_t>(length >> 16);
  bytes[1] = static_cast<std::uint8_t>(length >> 8);
  bytes[2] = static_cast<std::uint8_t>(length);
  bytes[3] = type;
  bytes[4] = flags;
  for (int k = 0; k < 4; ++k) bytes[5 + k] = static_cast<std::uint8_t>(stream >> (24 - 8 * k));
  return bytes;
}

FrameBytes operator+(const FrameBytes& a, const FrameBytes& b) {
  FrameBytes sum(a.size() + b.size());
  std::copy(a.begin(), a.end(), sum.begin());
  std::copy(b.begin(), b.end(), sum.begin() + static_cast<std::ptrdiff_t>(a.size()));
  return sum;
}

/// Feeds `bytes` in pieces of `piece` bytes; the last verdict.
Status feed_in_pieces(Http2RequestMeter& meter, const FrameBytes& bytes, std::size_t piece) {
  Status verdict;
  for (std::size_t at = 0; at < bytes.size(); at += piece) {
    const std::size_t n = std::min(piece, bytes.size() - at);
    verdict = meter.consume({bytes.data() + at, n});
  }
  return verdict;
}

/// A unary call as gRPC's client sends it: headers, then the message with END_STREAM.
FrameBytes unary_call_frames(std::uint32_t stream, std::size_t body) {
  return h2_frame(kHeaders, kEndHeaders, stream, 120) + h2_frame(kData, kEndStream, stream, body);
}

TEST(Http2RequestMeter, CallsWithinTheLimitsPassInAnySplitAndLeaveNoStreamOpen) {
  const FrameBytes connection = h2_preface() + h2_frame(kSettings, 0, 0, 36) +
                                unary_call_frames(1, 300) + unary_call_frames(3, 300) +
                                unary_call_frames(5, 10);
  for (const std::size_t piece : {std::size_t{1}, std::size_t{7}, connection.size()}) {
    Http2RequestMeter meter(meter_test_limits());
    EXPECT_TRUE(feed_in_pieces(meter, connection, piece).ok()) << "pieces of " << piece;
    EXPECT_EQ(meter.open_streams(), 0u);
  }
}

TEST(Http2RequestMeter, AnOversizedBodyIsRefusedAtItsFrameHeader) {
  Http2RequestMeter meter(meter_test_limits());
  ASSERT_TRUE(meter.consume(h2_preface() + h2_frame(kHeaders, kEndHeaders, 1, 120)).ok());
  // The header of a 301-byte DATA frame alone, none of its payload: already refused.
  const FrameBytes data = h2_frame(kData, kEndStream, 1, 301);
  const Status verdict = meter.consume({data.data(), 9});
  EXPECT_EQ(verdict.code(), StatusCode::kResourceExhausted);
  EXPECT_NE(verdict.message().find("stream 1's request body exceeds 300 bytes"), std::string::npos)
      << verdict.message();
  // And it stays refused, whatever follows.
  EXPECT_FALSE(meter.consume(h2_frame(kSettings, 0, 0, 0)).ok());
}

TEST(Http2RequestMeter, ABodyIsCountedOverAllItsFramesButEachStreamOnItsOwn) {
  const FrameBytes two_streams = h2_preface() + h2_frame(kHeaders, kEndHeaders, 1, 50) +
                                 h2_frame(kHeaders, kEndHeaders, 3, 50) +
                                 h2_frame(kData, 0, 1, 200) + h2_frame(kData, 0, 3, 200) +
                                 h2_frame(kData, kEndStream, 1, 100) +
                                 h2_frame(kData, kEndStream, 3, 100);
  Http2RequestMeter apart(meter_test_limits());
  EXPECT_TRUE(feed_in_pieces(apart, two_streams, 5).ok());
  const FrameBytes one_stream = h2_preface() + h2_frame(kHeaders, kEndHeaders, 1, 50) +
                                h2_frame(kData, 0, 1, 200) + h2_frame(kData, kEndStream, 1, 101);
  Http2RequestMeter together(meter_test_limits());
  EXPECT_EQ(feed_in_pieces(together, one_stream, 5).code(), StatusCode::kResourceExhausted);
}

TEST(Http2RequestMeter, AFrameLargerThanTheServerAcceptsIsRefused) {
  Http2RequestMeter meter(meter_test_limits());
  // A SETTINGS frame on stream 0 counts toward no request, but its size still does.
  const Status verdict =
      feed_in_pieces(meter, h2_preface() + h2_frame(kSettings, 0, 0, 1001), 4096);
  EXPECT_EQ(verdict.code(), StatusCode::kResourceExhausted);
  EXPECT_NE(verdict.message().find("a frame of 1001 bytes"), std::string::npos);
}

TEST(Http2RequestMeter, AHeaderBlockIsCountedOverItsContinuations) {
  Http2RequestMeter within(meter_test_limits());
  // HEADERS with END_STREAM but without END_HEADERS: the stream ends with the block.
  EXPECT_TRUE(within.consume(h2_preface() + h2_frame(kHeaders, kEndStream, 1, 100)).ok());
  EXPECT_EQ(within.open_streams(), 1u);
  EXPECT_TRUE(within.consume(h2_frame(kContinuation, kEndHeaders, 1, 100)).ok());
  EXPECT_EQ(within.open_streams(), 0u);

  Http2RequestMeter over(meter_test_limits());
  const FrameBytes block =
      h2_preface() + h2_frame(kHeaders, 0, 1, 150) + h2_frame(kContinuation, 0, 1, 51);
  const Status verdict = over.consume(block);
  EXPECT_EQ(verdict.code(), StatusCode::kResourceExhausted);
  EXPECT_NE(verdict.message().find("headers exceed 200 bytes"), std::string::npos);
}

TEST(Http2RequestMeter, StreamsLeftOpenAreCappedAndAResetClosesOne) {
  Http2RequestMeter meter(meter_test_limits());
  ASSERT_TRUE(meter
                  .consume(h2_preface() + h2_frame(kHeaders, kEndHeaders, 1, 10) +
                           h2_frame(kHeaders, kEndHeaders, 3, 10))
                  .ok());
  EXPECT_EQ(meter.open_streams(), 2u);
  // The client resets stream 1: stream 5 fits again.
  ASSERT_TRUE(
      meter.consume(h2_frame(kRstStream, 0, 1, 4) + h2_frame(kHeaders, kEndHeaders, 5, 10)).ok());
  EXPECT_EQ(meter.open_streams(), 2u);
  const Status verdict = meter.consume(h2_frame(kHeaders, kEndHeaders, 7, 10));
  EXPECT_EQ(verdict.code(), StatusCode::kResourceExhausted);
  EXPECT_NE(verdict.message().find("more than 2 streams open"), std::string::npos);
}

}  // namespace
}  // namespace modalfold::server
