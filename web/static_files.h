#pragma once
// Serving the page: files below one root folder only. A request path is refused when it
// has a ".." segment, a backslash or NUL, is absolute after the leading slash, or resolves
// (symbolic links included) outside the root.
#include <optional>
#include <string>

namespace prime::web {

struct StaticFile {
  std::string path;          // canonical file path below the root
  std::string content_type;  // "text/html; charset=utf-8", "text/javascript"...
};

// "text/javascript" for .js/.mjs, "text/css", "image/svg+xml", "image/png",
// "application/json", "text/html"; "application/octet-stream" otherwise.
std::string content_type_for(const std::string& path);

class StaticFiles {
 public:
  // Empty root: no static files (every lookup answers 404).
  explicit StaticFiles(const std::string& root);
  const std::string& root() const { return root_; }

  // request_path as decoded by the HTTP layer ("/", "/app.js", "/css/style.css");
  // "/" and folders give their index.html. Throws ApiError 400 for a refused path and 404
  // when no such file exists.
  StaticFile resolve(const std::string& request_path) const;

 private:
  std::string root_;  // canonical, empty when absent
};

}  // namespace prime::web
