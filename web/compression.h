#pragma once
// Reply compression chosen by measurement, not by the HTTP library's default. cpp-httplib
// compresses every JSON/SVG/text reply itself, with Brotli at its maximum quality (11)
// whenever the client offers `br`, which every browser does: a 1.36 MB predict reply took
// 2.9 s to compress that way, far longer than the handler that made it (73 ms). Measured on
// that reply (2-core machine, under load): Brotli q1 391 KB in 31 ms, q5 342 KB in 191 ms,
// gzip 1 461 KB in 36 ms, gzip 6 368 KB in 246 ms. So large bodies get a fast setting and
// only small ones (where every setting is cheap) get a strong one. See bench/web_bench.cpp.
#include <cstddef>
#include <string>
#include <string_view>

namespace prime::web {

enum class ContentEncoding { Identity, Gzip, Brotli };

struct CompressionPolicy {
  std::size_t min_bytes = 1024;             // below this, compression saves less than a packet
  std::size_t strong_below_bytes = 128 << 10;  // bodies smaller than this get the strong setting
  int brotli_fast_quality = 1;
  int brotli_strong_quality = 5;
  int gzip_fast_level = 1;
  int gzip_strong_level = 6;
};

// The encoding to use for a body of `body_bytes` given the client's Accept-Encoding header
// (RFC 9110: comma-separated codings with optional ";q=" weights; q=0 means "not
// acceptable"). Brotli is preferred over gzip at equal weight; Identity when neither is
// acceptable or the body is too small to gain.
ContentEncoding choose_encoding(std::string_view accept_encoding, std::size_t body_bytes,
                                const CompressionPolicy& policy = {});

// `body` encoded with `encoding` at the policy's setting for its size. Identity returns it
// unchanged. Throws std::runtime_error if the codec fails (it does not on valid input).
std::string compress(std::string_view body, ContentEncoding encoding, const CompressionPolicy& policy = {});

// The Content-Encoding header value ("br", "gzip"); empty for Identity.
const char* content_encoding_name(ContentEncoding encoding);

}  // namespace prime::web
