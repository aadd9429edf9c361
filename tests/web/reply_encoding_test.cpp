// What a browser gets: with Chromium's Accept-Encoding the server answers Brotli made with
// the measured policy (web/compression.h), one coding deep, that decodes to exactly the
// identity reply; clients that offer only gzip or nothing get that.
#include "tests/web/web_client.h"

#include <brotli/decode.h>
#include <gtest/gtest.h>
#include <zlib.h>

#include <cstdint>

namespace {

using prime::web::testing::TestServer;

struct RawReply {
  int status = 0;
  std::string body, encoding, vary, content_type;
};

RawReply post_raw(const TestServer& server, const std::string& body, const std::string& accept) {
  httplib::Client client("127.0.0.1", server.port());
  client.set_read_timeout(120, 0);
  client.set_decompress(false);  // see the bytes exactly as they travel
  httplib::Headers headers;
  if (!accept.empty()) headers.emplace("Accept-Encoding", accept);
  const auto result = client.Post("/api/predict", headers, body, "application/json");
  RawReply reply;
  if (!result) return reply;
  reply.status = result->status;
  reply.body = result->body;
  reply.encoding = result->get_header_value("Content-Encoding");
  reply.vary = result->get_header_value("Vary");
  reply.content_type = result->get_header_value("Content-Type");
  return reply;
}

std::string unbrotli(const std::string& in) {
  BrotliDecoderState* state = BrotliDecoderCreateInstance(nullptr, nullptr, nullptr);
  std::string out;
  std::size_t available_in = in.size();
  const auto* next_in = reinterpret_cast<const std::uint8_t*>(in.data());
  BrotliDecoderResult result = BROTLI_DECODER_RESULT_NEEDS_MORE_OUTPUT;
  while (result == BROTLI_DECODER_RESULT_NEEDS_MORE_OUTPUT) {
    std::uint8_t buffer[1 << 16];
    std::size_t available_out = sizeof buffer;
    std::uint8_t* next_out = buffer;
    result = BrotliDecoderDecompressStream(state, &available_in, &next_in, &available_out, &next_out, nullptr);
    out.append(reinterpret_cast<char*>(buffer), sizeof buffer - available_out);
  }
  BrotliDecoderDestroyInstance(state);
  EXPECT_EQ(result, BROTLI_DECODER_RESULT_SUCCESS);
  return out;
}

std::string ungzip(const std::string& in) {
  z_stream z{};
  EXPECT_EQ(inflateInit2(&z, 15 + 16), Z_OK);
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(in.data()));
  z.avail_in = static_cast<uInt>(in.size());
  std::string out;
  int status = Z_OK;
  while (status == Z_OK) {
    char buffer[1 << 16];
    z.next_out = reinterpret_cast<Bytef*>(buffer);
    z.avail_out = sizeof buffer;
    status = inflate(&z, Z_NO_FLUSH);
    out.append(buffer, sizeof buffer - z.avail_out);
  }
  inflateEnd(&z);
  EXPECT_EQ(status, Z_STREAM_END);
  return out;
}

TEST(ReplyEncoding, BrowsersGetOneLayerOfFastBrotliThatDecodesToTheIdentityReply) {
  TestServer server;
  const std::string scene =
      server.get("/api/scenes?limit=1").json()["scenes"][0]["id"].get<std::string>();
  const std::string request = nlohmann::json{{"scene", scene}}.dump();

  const RawReply identity = post_raw(server, request, "");
  ASSERT_EQ(identity.status, 200) << identity.body;
  EXPECT_TRUE(identity.encoding.empty());
  EXPECT_EQ(identity.content_type, "application/json");
  ASSERT_GT(identity.body.size(), 100000u);  // a real candidate set: big enough to matter

  const RawReply br = post_raw(server, request, "gzip, deflate, br, zstd");
  ASSERT_EQ(br.status, 200);
  EXPECT_EQ(br.encoding, "br");
  EXPECT_EQ(br.vary, "Accept-Encoding");
  EXPECT_LT(br.body.size(), identity.body.size() / 2);
  EXPECT_EQ(unbrotli(br.body), identity.body);  // exactly one coding: no double compression

  const RawReply gz = post_raw(server, request, "gzip");
  ASSERT_EQ(gz.status, 200);
  EXPECT_EQ(gz.encoding, "gzip");
  EXPECT_EQ(ungzip(gz.body), identity.body);
}

TEST(ReplyEncoding, StaticFilesAndSmallRepliesStayCorrect) {
  TestServer server;
  httplib::Client client("127.0.0.1", server.port());
  client.set_decompress(false);
  const auto page = client.Get("/app.js", {{"Accept-Encoding", "br"}});
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  EXPECT_EQ(page->get_header_value("Content-Type"), "text/javascript; charset=utf-8");
  const std::string encoding = page->get_header_value("Content-Encoding");
  const std::string js = encoding == "br" ? unbrotli(page->body) : page->body;
  EXPECT_NE(js.find("import"), std::string::npos);
  // A tiny JSON reply (an error, ~70 bytes) is not worth a coding.
  const auto missing = client.Get("/api/no-such-route", {{"Accept-Encoding", "br"}});
  ASSERT_TRUE(missing);
  EXPECT_EQ(missing->status, 404);
  EXPECT_TRUE(missing->get_header_value("Content-Encoding").empty());
  EXPECT_EQ(nlohmann::json::parse(missing->body)["status"], 404);
}

}  // namespace
