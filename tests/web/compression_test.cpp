// Reply compression: what the client accepts decides the coding (RFC 9110 weights), the body
// decodes back byte for byte, and large bodies get the fast setting.
#include "web/compression.h"

#include <brotli/decode.h>
#include <gtest/gtest.h>
#include <zlib.h>

#include <cstdint>
#include <string>

namespace prime::web {
namespace {

std::string unbrotli(const std::string& in, std::size_t expected) {
  std::string out(expected, '\0');
  std::size_t size = out.size();
  EXPECT_EQ(BrotliDecoderDecompress(in.size(), reinterpret_cast<const std::uint8_t*>(in.data()), &size,
                                    reinterpret_cast<std::uint8_t*>(out.data())),
            BROTLI_DECODER_RESULT_SUCCESS);
  out.resize(size);
  return out;
}

std::string ungzip(const std::string& in, std::size_t expected) {
  z_stream z{};
  EXPECT_EQ(inflateInit2(&z, 15 + 16), Z_OK);  // gzip framing only: a raw zlib stream fails
  std::string out(expected, '\0');
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(in.data()));
  z.avail_in = static_cast<uInt>(in.size());
  z.next_out = reinterpret_cast<Bytef*>(out.data());
  z.avail_out = static_cast<uInt>(out.size());
  EXPECT_EQ(inflate(&z, Z_FINISH), Z_STREAM_END);
  out.resize(z.total_out);
  inflateEnd(&z);
  return out;
}

// A JSON body shaped like a predict reply: many per-step states with varying numbers.
std::string reply_like(std::size_t bytes) {
  std::string s = "{\"candidates\":[";
  for (int i = 0; s.size() < bytes; ++i)
    s += "{\"x\":" + std::to_string(100.0 + 0.37 * i) + ",\"y\":" + std::to_string(-20.0 + 0.011 * i * i) +
         ",\"v\":" + std::to_string(9.0 + (i % 17) * 0.1) + "},";
  s.back() = ']';
  return s + "}";
}

TEST(ReplyCompression, TheClientsAcceptEncodingDecides) {
  const std::size_t big = 100000;
  EXPECT_EQ(choose_encoding("gzip, deflate, br, zstd", big), ContentEncoding::Brotli);  // Chromium
  EXPECT_EQ(choose_encoding("gzip, deflate", big), ContentEncoding::Gzip);
  EXPECT_EQ(choose_encoding("br;q=0, gzip", big), ContentEncoding::Gzip);
  EXPECT_EQ(choose_encoding("br;q=0.5, gzip;q=0.8", big), ContentEncoding::Gzip);
  EXPECT_EQ(choose_encoding("BR", big), ContentEncoding::Brotli);
  EXPECT_EQ(choose_encoding("*", big), ContentEncoding::Brotli);
  EXPECT_EQ(choose_encoding("*;q=0, gzip", big), ContentEncoding::Gzip);
  EXPECT_EQ(choose_encoding("identity", big), ContentEncoding::Identity);
  EXPECT_EQ(choose_encoding("", big), ContentEncoding::Identity);
  EXPECT_EQ(choose_encoding("br;q=abc", big), ContentEncoding::Identity);  // malformed: never guessed in
  EXPECT_EQ(choose_encoding("gzip, br", 200), ContentEncoding::Identity);  // too small to gain
}

TEST(ReplyCompression, BodiesDecodeBackExactly) {
  for (std::size_t bytes : {std::size_t{5000}, std::size_t{600000}}) {
    const std::string body = reply_like(bytes);
    const std::string br = compress(body, ContentEncoding::Brotli);
    const std::string gz = compress(body, ContentEncoding::Gzip);
    EXPECT_LT(br.size(), body.size() / 3) << bytes;
    EXPECT_LT(gz.size(), body.size() / 2) << bytes;
    EXPECT_EQ(unbrotli(br, body.size()), body);
    EXPECT_EQ(ungzip(gz, body.size()), body);
    EXPECT_EQ(compress(body, ContentEncoding::Identity), body);
  }
  EXPECT_STREQ(content_encoding_name(ContentEncoding::Brotli), "br");
  EXPECT_STREQ(content_encoding_name(ContentEncoding::Gzip), "gzip");
  EXPECT_STREQ(content_encoding_name(ContentEncoding::Identity), "");
}

TEST(ReplyCompression, LargeBodiesGetTheFastSettingSmallOnesTheStrongOne) {
  // The same body on either side of the threshold: the strong setting must really be
  // stronger (smaller output), or the policy's split would be pointless.
  const std::string body = reply_like(100000);
  CompressionPolicy as_small;
  as_small.strong_below_bytes = body.size() + 1;
  CompressionPolicy as_large;
  as_large.strong_below_bytes = body.size();
  EXPECT_LT(compress(body, ContentEncoding::Brotli, as_small).size(),
            compress(body, ContentEncoding::Brotli, as_large).size());
  EXPECT_LT(compress(body, ContentEncoding::Gzip, as_small).size(),
            compress(body, ContentEncoding::Gzip, as_large).size());
}

}  // namespace
}  // namespace prime::web
