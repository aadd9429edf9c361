#pragma once
// prime serve's HTTP side: cpp-httplib routes that map requests onto the Workbench, a
// bounded queue in front of the expensive routes, static files, JSON errors and a log
// line per request. Routes and JSON mapping only: the work itself is the engine's.
#include "web/runs.h"
#include "web/workbench.h"

#include <cstddef>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace prime::web {

struct ServerOptions {
  std::string host = "127.0.0.1";  // loopback unless asked otherwise
  int port = 8080;                 // 0: any free port (see Server::port)
  std::string static_root;         // the page's folder; empty: API only
  std::size_t workers = 2;         // threads running prediction and rendering
  std::size_t queue = 8;           // requests waiting for a worker before 503
  std::size_t http_threads = 0;    // 0: workers + queue + 8 (browsers hold keep-alive connections)
  std::size_t max_body_bytes = 1 << 20;
  int retry_after_s = 1;
  bool log_requests = true;        // one line per request on stderr
  // Host header values answered besides the loopback ones (localhost, 127.0.0.0/8, [::1])
  // and the bound address (for 0.0.0.0 or ::, this machine's name and addresses); any
  // other Host gets 403, which closes DNS rebinding. "name" or "name:port", any port.
  std::vector<std::string> allowed_hosts;
  // Non-empty: every request must carry it, as `Authorization: token T` or in the cookie
  // that opening /?token=T sets. Required when host is not a loopback address.
  std::string access_token;
  // Runs on the worker before each queued task: lets tests hold a worker busy.
  std::function<void()> before_work;
  WorkbenchOptions workbench;
  // Finished evaluation runs to browse (prime serve --runs); null: none.
  std::shared_ptr<const RunIndex> runs;
  // GET /api/models: the settings the loaded models cover (web/served_models.h); null: not reported.
  nlohmann::json models;
};

// True for the names and addresses that only this machine reaches: localhost,
// 127.0.0.0/8 and ::1 (with or without brackets).
bool is_loopback_host(const std::string& host);

// 24 bytes from the kernel's CSPRNG (getrandom), as 48 hex digits.
std::string new_access_token();

class Server {
 public:
  // Indexes the dataset; throws std::runtime_error when it holds no scene, when host is not
  // loopback and no access token is set, or for a malformed allowed host or token.
  explicit Server(ServerOptions options);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  // Binds host:port (any free port when port is 0) and returns the port; throws
  // std::runtime_error when the address cannot be bound.
  int bind();
  // Serves until stop(); then finishes the running work and returns.
  void run();
  // Safe from any thread (not from a signal handler: set a flag there and call this).
  void stop();

  int port() const;
  // The URL that reaches the server from where it is meant to be used: the bound address,
  // or this machine's name when bound to every address, with ?token=... in token mode.
  std::string url() const;
  // url() first, then one per address of this machine when bound to every address.
  std::vector<std::string> urls() const;
  Workbench& workbench();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace prime::web
