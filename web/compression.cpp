#include "web/compression.h"

#include <brotli/encode.h>
#include <zlib.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cstdint>
#include <optional>
#include <stdexcept>

namespace prime::web {
namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

bool iequals(std::string_view a, std::string_view b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
           return std::tolower(static_cast<unsigned char>(x)) == std::tolower(static_cast<unsigned char>(y));
         });
}

// The weight a header gives `coding`: its own entry, else the "*" entry, else none.
std::optional<double> weight_of(std::string_view header, std::string_view coding) {
  std::optional<double> own, wildcard;
  while (!header.empty()) {
    const std::size_t comma = header.find(',');
    std::string_view item = trim(header.substr(0, comma));
    header = comma == std::string_view::npos ? std::string_view{} : header.substr(comma + 1);
    if (item.empty()) continue;
    double q = 1.0;
    const std::size_t semi = item.find(';');
    std::string_view name = trim(item.substr(0, semi));
    if (semi != std::string_view::npos) {
      std::string_view params = trim(item.substr(semi + 1));
      if (params.size() >= 2 && (params[0] == 'q' || params[0] == 'Q') && params[1] == '=') {
        std::string_view value = trim(params.substr(2));
        double parsed = 0.0;
        const auto [end, error] = std::from_chars(value.data(), value.data() + value.size(), parsed);
        // A malformed weight is treated as "not acceptable": never guess a coding in.
        q = (error == std::errc() && end == value.data() + value.size()) ? std::clamp(parsed, 0.0, 1.0) : 0.0;
      }
    }
    if (iequals(name, coding)) own = q;
    else if (name == "*") wildcard = q;
  }
  return own ? own : wildcard;
}

std::string brotli(std::string_view body, int quality) {
  std::string out(BrotliEncoderMaxCompressedSize(body.size()), '\0');
  std::size_t size = out.size();
  if (!BrotliEncoderCompress(quality, BROTLI_DEFAULT_WINDOW, BROTLI_MODE_TEXT, body.size(),
                             reinterpret_cast<const std::uint8_t*>(body.data()), &size,
                             reinterpret_cast<std::uint8_t*>(out.data())))
    throw std::runtime_error("brotli compression failed");
  out.resize(size);
  return out;
}

std::string gzip(std::string_view body, int level) {
  z_stream z{};
  // windowBits 15 + 16: a gzip header and trailer, as Content-Encoding: gzip requires.
  if (deflateInit2(&z, level, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY) != Z_OK)
    throw std::runtime_error("gzip initialisation failed");
  std::string out(deflateBound(&z, static_cast<uLong>(body.size())), '\0');
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(body.data()));
  z.avail_in = static_cast<uInt>(body.size());
  z.next_out = reinterpret_cast<Bytef*>(out.data());
  z.avail_out = static_cast<uInt>(out.size());
  const int status = deflate(&z, Z_FINISH);
  const std::size_t size = z.total_out;
  deflateEnd(&z);
  if (status != Z_STREAM_END) throw std::runtime_error("gzip compression failed");
  out.resize(size);
  return out;
}

}  // namespace

ContentEncoding choose_encoding(std::string_view accept_encoding, std::size_t body_bytes,
                                const CompressionPolicy& policy) {
  if (body_bytes < policy.min_bytes) return ContentEncoding::Identity;
  const double br = weight_of(accept_encoding, "br").value_or(0.0);
  const double gz = std::max(weight_of(accept_encoding, "gzip").value_or(0.0),
                             weight_of(accept_encoding, "x-gzip").value_or(0.0));
  if (br <= 0.0 && gz <= 0.0) return ContentEncoding::Identity;
  return br >= gz ? ContentEncoding::Brotli : ContentEncoding::Gzip;
}

std::string compress(std::string_view body, ContentEncoding encoding, const CompressionPolicy& policy) {
  const bool strong = body.size() < policy.strong_below_bytes;
  switch (encoding) {
    case ContentEncoding::Brotli:
      return brotli(body, strong ? policy.brotli_strong_quality : policy.brotli_fast_quality);
    case ContentEncoding::Gzip:
      return gzip(body, strong ? policy.gzip_strong_level : policy.gzip_fast_level);
    case ContentEncoding::Identity:
      break;
  }
  return std::string(body);
}

const char* content_encoding_name(ContentEncoding encoding) {
  switch (encoding) {
    case ContentEncoding::Brotli: return "br";
    case ContentEncoding::Gzip: return "gzip";
    case ContentEncoding::Identity: break;
  }
  return "";
}

}  // namespace prime::web
