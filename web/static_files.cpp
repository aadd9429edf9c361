#include "web/static_files.h"

#include "web/api_error.h"

#include <algorithm>
#include <cctype>
#include <filesystem>

namespace prime::web {

namespace fs = std::filesystem;

std::string content_type_for(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".html" || ext == ".htm") return "text/html; charset=utf-8";
  if (ext == ".js" || ext == ".mjs") return "text/javascript; charset=utf-8";
  if (ext == ".css") return "text/css; charset=utf-8";
  if (ext == ".svg") return "image/svg+xml";
  if (ext == ".png") return "image/png";
  if (ext == ".json") return "application/json";
  if (ext == ".txt") return "text/plain; charset=utf-8";
  if (ext == ".ico") return "image/x-icon";
  return "application/octet-stream";
}

StaticFiles::StaticFiles(const std::string& root) {
  std::error_code ec;
  if (root.empty() || !fs::is_directory(root, ec)) return;
  root_ = fs::canonical(root, ec).string();
  if (ec) root_.clear();
}

StaticFile StaticFiles::resolve(const std::string& request_path) const {
  if (request_path.empty() || request_path[0] != '/') throw ApiError(400, "static paths start with '/'", "path");
  if (request_path.find('\0') != std::string::npos || request_path.find('\\') != std::string::npos)
    throw ApiError(400, "refused path: backslash or NUL", "path");
  std::string relative = request_path.substr(1);
  if (!relative.empty() && relative[0] == '/') throw ApiError(400, "refused path: absolute", "path");
  // Any ".." segment is refused outright, even one that would stay inside the root.
  for (std::size_t p = 0; p <= relative.size();) {
    std::size_t q = relative.find('/', p);
    if (q == std::string::npos) q = relative.size();
    if (relative.compare(p, q - p, "..") == 0 && q - p == 2) throw ApiError(400, "refused path: '..'", "path");
    p = q + 1;
  }
  if (root_.empty()) throw ApiError(404, "no static folder is being served", "path");
  fs::path candidate = fs::path(root_) / relative;
  std::error_code ec;
  if (relative.empty() || relative.back() == '/' || fs::is_directory(candidate, ec)) candidate /= "index.html";
  const fs::path resolved = fs::weakly_canonical(candidate, ec);
  if (ec) throw ApiError(404, "no such file: " + request_path, "path");
  const std::string resolved_text = resolved.string();
  // The root plus a separator, so "/srv/static-other" does not pass for "/srv/static".
  if (resolved_text.rfind(root_ + "/", 0) != 0) throw ApiError(400, "refused path: outside the static folder", "path");
  if (!fs::is_regular_file(resolved, ec)) throw ApiError(404, "no such file: " + request_path, "path");
  return {resolved_text, content_type_for(resolved_text)};
}

}  // namespace prime::web
