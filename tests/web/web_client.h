#pragma once
// An in-process workbench server on an ephemeral loopback port, and the HTTP calls the
// web tests make against it. Includes httplib.h: a test file that also needs Eigen must
// include the engine headers first (httplib's <resolv.h> breaks Eigen).
#include "web/server.h"

#include <httplib.h>
#include <nlohmann/json.hpp>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <memory>
#include <string>
#include <thread>

namespace prime::web::testing {

struct Reply {
  int status = 0;
  std::string body;
  std::string content_type;
  httplib::Headers headers;
  nlohmann::json json() const { return nlohmann::json::parse(body); }
  std::string header(const std::string& name) const {
    const auto it = headers.find(name);
    return it == headers.end() ? std::string() : it->second;
  }
};

inline ServerOptions test_options() {
  ServerOptions options;
  options.host = "127.0.0.1";
  options.port = 0;
  options.static_root = std::string(PRIME_SOURCE_DIR) + "/static";
  options.workbench.data_root = std::string(PRIME_SOURCE_DIR) + "/samples";
  options.log_requests = false;
  return options;
}

class TestServer {
 public:
  explicit TestServer(ServerOptions options = test_options()) : server_(std::make_unique<Server>(std::move(options))) {
    port_ = server_->bind();
    thread_ = std::thread([this] { server_->run(); });
  }
  ~TestServer() {
    server_->stop();
    thread_.join();
  }
  int port() const { return port_; }
  Server& server() { return *server_; }

  Reply get(const std::string& path) const { return convert(client().Get(path.c_str())); }
  Reply post(const std::string& path, const std::string& body, const std::string& type = "application/json") const {
    return convert(client().Post(path.c_str(), body, type.c_str()));
  }
  Reply post_json(const std::string& path, const nlohmann::json& body) const { return post(path, body.dump()); }

  // The request line exactly as given (no client-side encoding or normalisation).
  Reply raw_get(const std::string& target) const {
    const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_port = htons(static_cast<std::uint16_t>(port_));
    address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    Reply reply;
    if (::connect(fd, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0) {
      ::close(fd);
      return reply;
    }
    const std::string request = "GET " + target + " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n";
    if (::send(fd, request.data(), request.size(), 0) < 0) {
      ::close(fd);
      return reply;
    }
    std::string response;
    char buffer[4096];
    for (ssize_t n; (n = ::recv(fd, buffer, sizeof buffer, 0)) > 0;) response.append(buffer, static_cast<std::size_t>(n));
    ::close(fd);
    if (response.size() > 12) reply.status = std::stoi(response.substr(9, 3));
    const auto body_at = response.find("\r\n\r\n");
    if (body_at != std::string::npos) reply.body = response.substr(body_at + 4);
    const auto type_at = response.find("Content-Type: ");
    if (type_at != std::string::npos && type_at < body_at)
      reply.content_type = response.substr(type_at + 14, response.find("\r\n", type_at) - type_at - 14);
    return reply;
  }

 private:
  httplib::Client client() const {
    httplib::Client c("127.0.0.1", port_);
    c.set_read_timeout(120, 0);
    return c;
  }
  static Reply convert(const httplib::Result& result) {
    Reply reply;
    if (!result) return reply;
    reply.status = result->status;
    reply.body = result->body;
    reply.content_type = result->get_header_value("Content-Type");
    reply.headers = result->headers;
    return reply;
  }

  std::unique_ptr<Server> server_;
  int port_ = 0;
  std::thread thread_;
};

// The id of the first scene the server lists.
inline std::string first_scene_id(const TestServer& server) {
  return server.get("/api/scenes?limit=1").json()["scenes"][0]["id"].get<std::string>();
}

}  // namespace prime::web::testing
