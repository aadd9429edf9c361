#include "web/server.h"

#include "web/static_files.h"
#include "web/work_queue.h"

// After the engine-free headers above: httplib.h pulls in <resolv.h>, whose macros break
// Eigen, and nothing in this file needs Eigen.
#include <httplib.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <future>
#include <sstream>
#include <stdexcept>

namespace prime::web {

namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

void send_json(httplib::Response& res, int status, const std::string& body) {
  res.status = status;
  res.set_content(body, "application/json");
}

void send_error(httplib::Response& res, int status, const std::string& message, const std::string& field) {
  send_json(res, status, json{{"error", message}, {"field", field}, {"status", status}}.dump());
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ApiError(404, "cannot read " + path, "path");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace

struct Server::Impl {
  ServerOptions options;
  Workbench workbench;
  StaticFiles static_files;
  WorkQueue queue;
  httplib::Server http;
  int bound_port = -1;

  explicit Impl(ServerOptions o)
      : options(std::move(o)),
        workbench([&] {
          WorkbenchOptions w = options.workbench;
          w.render_workers = std::max<std::size_t>(1, options.workers);
          return w;
        }()),
        static_files(options.static_root),
        queue(options.workers, options.queue) {}

  // Runs fn on a worker of the bounded queue and waits for it; a full queue is a 503.
  template <typename Result>
  Result on_worker(std::function<Result(std::size_t)> fn) {
    auto promise = std::make_shared<std::promise<Result>>();
    std::future<Result> result = promise->get_future();
    const bool accepted = queue.try_submit([this, promise, fn = std::move(fn)](std::size_t worker) {
      try {
        if (options.before_work) options.before_work();
        promise->set_value(fn(worker));
      } catch (...) {
        promise->set_exception(std::current_exception());
      }
    });
    if (!accepted)
      throw ApiError(503, "busy: " + std::to_string(queue.workers()) + " workers and " +
                              std::to_string(queue.waiting_slots()) + " waiting slots are taken; retry shortly",
                     "");
    try {
      return result.get();
    } catch (const std::future_error&) {
      throw ApiError(503, "the server is shutting down", "");
    }
  }

  // Every route goes through here: ApiError becomes its JSON error, anything else a 500,
  // and the time spent is reported for the log line.
  httplib::Server::Handler route(std::function<void(const httplib::Request&, httplib::Response&)> handler) {
    return [this, handler = std::move(handler)](const httplib::Request& req, httplib::Response& res) {
      const auto start = Clock::now();
      try {
        handler(req, res);
      } catch (const ApiError& e) {
        send_error(res, e.status(), e.what(), e.field());
        if (e.status() == 503) res.set_header("Retry-After", std::to_string(options.retry_after_s));
      } catch (const std::exception& e) {
        send_error(res, 500, std::string("internal error: ") + e.what(), "");
      }
      const double ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
      char timing[48];
      std::snprintf(timing, sizeof timing, "total;dur=%.2f", ms);
      res.set_header("Server-Timing", timing);
    };
  }

  void install_routes() {
    http.Get("/api/health", route([this](const httplib::Request&, httplib::Response& res) {
               json health = workbench.health();
               health["queue"] = {{"workers", queue.workers()}, {"waiting_slots", queue.waiting_slots()},
                                  {"waiting", queue.waiting()}};
               send_json(res, 200, health.dump());
             }));
    http.Get("/api/params", route([this](const httplib::Request&, httplib::Response& res) {
               send_json(res, 200, workbench.params_json());
             }));
    // Both may load scenes: on a worker, never on the HTTP thread (a page of scenes
    // summarised already is answered at once).
    http.Get("/api/scenes", route([this](const httplib::Request& req, httplib::Response& res) {
               if (const auto page = workbench.cached_scenes(req.params)) return send_json(res, 200, page->dump());
               send_json(res, 200, on_worker<std::string>([this, &req](std::size_t) { return workbench.scenes(req.params).dump(); }));
             }));
    http.Get(R"(/api/scenes/([^/]+))", route([this](const httplib::Request& req, httplib::Response& res) {
               const std::string id = req.matches[1].str();
               send_json(res, 200, *on_worker<std::shared_ptr<const std::string>>(
                                       [this, &id](std::size_t) { return workbench.scene_json(id); }));
             }));
    http.Post("/api/predict", route([this](const httplib::Request& req, httplib::Response& res) {
                const PredictRequest request = workbench.parse_predict(req.body);
                auto document = workbench.cached_prediction(request);
                const bool cached = document != nullptr;
                if (!document)
                  document = on_worker<std::shared_ptr<const std::string>>(
                      [this, &request](std::size_t) { return workbench.predict(request); });
                res.set_header("X-Prime-Cache", cached ? "hit" : "miss");
                send_json(res, 200, *document);
              }));
    for (const auto& [pattern, format] : {std::pair{"/api/figure.svg", FigureFormat::Svg}, std::pair{"/api/figure.png", FigureFormat::Png}}) {
      http.Get(pattern, route([this, format = format](const httplib::Request& req, httplib::Response& res) {
                 const FigureRequest request = workbench.parse_figure(req.params, format);
                 auto payload = workbench.cached_figure(request);
                 if (!payload)
                   payload = on_worker<std::shared_ptr<const Payload>>(
                       [this, &request](std::size_t worker) { return workbench.figure(request, worker); });
                 res.status = 200;
                 res.set_content(payload->body, payload->content_type.c_str());
               }));
    }
    // Starts (or finds) a failure job: a POST, since it sets work going; it runs on the queue.
    http.Post("/api/failures", route([this](const httplib::Request& req, httplib::Response& res) {
                json started = workbench.start_failures(
                    req.body, [this](std::function<void(std::size_t)> task) { return queue.try_submit(std::move(task)); });
                send_json(res, started["reused"].get<bool>() ? 200 : 202, started.dump());
              }));
    http.Get(R"(/api/jobs/([^/]+))", route([this](const httplib::Request& req, httplib::Response& res) {
               send_json(res, 200, workbench.job(req.matches[1].str()).dump());
             }));
    http.Get(R"(/api/.*)", route([](const httplib::Request& req, httplib::Response&) {
               throw ApiError(404, "no API route " + req.path, "path");
             }));
    http.Get(R"(/.*)", route([this](const httplib::Request& req, httplib::Response& res) {
               const StaticFile file = static_files.resolve(req.path);
               res.status = 200;
               res.set_content(read_file(file.path), file.content_type.c_str());
               res.set_header("Cache-Control", "no-cache");
             }));
    // Errors raised by httplib itself (no route, body too large, bad request line) come
    // here with an empty body: give them the same JSON shape.
    http.set_error_handler(httplib::Server::HandlerWithResponse([this](const httplib::Request&, httplib::Response& res) {
      if (!res.body.empty()) return httplib::Server::HandlerResponse::Unhandled;
      std::string message = "HTTP " + std::to_string(res.status);
      std::string field;
      if (res.status == 400) message = "bad request";
      else if (res.status == 413) {
        message = "request body larger than " + std::to_string(options.max_body_bytes) + " bytes";
        field = "body";
      } else if (res.status == 404) {
        message = "no such route";
        field = "path";
      }
      send_error(res, res.status, message, field);
      return httplib::Server::HandlerResponse::Handled;
    }));
    if (options.log_requests) {
      http.set_logger([](const httplib::Request& req, const httplib::Response& res) {
        const std::string timing = res.get_header_value("Server-Timing");
        const auto eq = timing.find("dur=");
        std::fprintf(stderr, "%s %s %d %zu B %s ms\n", req.method.c_str(), req.path.c_str(), res.status, res.body.size(),
                     eq == std::string::npos ? "-" : timing.c_str() + eq + 4);
      });
    }
  }
};

Server::Server(ServerOptions options) : impl_(std::make_unique<Impl>(std::move(options))) {
  auto& http = impl_->http;
  http.set_tcp_nodelay(true);
  http.set_payload_max_length(impl_->options.max_body_bytes);
  const std::size_t threads = impl_->options.http_threads
                                  ? impl_->options.http_threads
                                  : std::max<std::size_t>(1, impl_->options.workers) + impl_->options.queue + 8;
  http.new_task_queue = [threads] { return new httplib::ThreadPool(threads); };
  http.set_keep_alive_timeout(2);
  impl_->install_routes();
}

Server::~Server() {
  stop();
  impl_->workbench.stop();  // first: a failure job on a worker ends at its next sample
  impl_->queue.stop();
}

int Server::bind() {
  auto& o = impl_->options;
  if (o.port == 0) {
    impl_->bound_port = impl_->http.bind_to_any_port(o.host);
  } else if (impl_->http.bind_to_port(o.host, o.port)) {
    impl_->bound_port = o.port;
  } else {
    impl_->bound_port = -1;
  }
  if (impl_->bound_port < 0)
    throw std::runtime_error("cannot listen on " + o.host + ":" + std::to_string(o.port) +
                             " (in use, or not an address of this machine)");
  return impl_->bound_port;
}

void Server::run() {
  if (impl_->bound_port < 0) bind();
  impl_->http.listen_after_bind();
  impl_->workbench.stop();
  impl_->queue.stop();
}

void Server::stop() { impl_->http.stop(); }

int Server::port() const { return impl_->bound_port; }

std::string Server::url() const {
  const std::string& host = impl_->options.host;
  const std::string shown = host == "0.0.0.0" ? "127.0.0.1" : host;
  return "http://" + shown + ":" + std::to_string(impl_->bound_port) + "/";
}

Workbench& Server::workbench() { return impl_->workbench; }

}  // namespace prime::web
