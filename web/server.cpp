#include "web/server.h"

#include "web/compression.h"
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

// Types whose bodies shrink when compressed (PNG is compressed already).
bool compressible(const std::string& content_type) {
  return content_type.rfind("text/", 0) == 0 || content_type.rfind("application/json", 0) == 0 ||
         content_type.rfind("application/javascript", 0) == 0 || content_type.rfind("image/svg+xml", 0) == 0;
}

// Compresses the reply with the measured policy of web/compression.h and hands it to httplib
// as a sized content provider: httplib compresses plain bodies itself (Brotli at quality 11,
// seconds for a large reply) but never a sized provider's output.
void encode_reply(const httplib::Request& req, httplib::Response& res) {
  const std::string content_type = res.get_header_value("Content-Type");
  if (res.body.empty() || !compressible(content_type)) return;
  const ContentEncoding encoding = choose_encoding(req.get_header_value("Accept-Encoding"), res.body.size());
  auto body = std::make_shared<const std::string>(compress(res.body, encoding));
  res.body.clear();
  res.set_header("Vary", "Accept-Encoding");
  if (encoding != ContentEncoding::Identity) res.set_header("Content-Encoding", content_encoding_name(encoding));
  res.set_content_provider(body->size(), content_type.c_str(),
                           [body](std::size_t offset, std::size_t length, httplib::DataSink& sink) {
                             return sink.write(body->data() + offset, length);
                           });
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
      const auto compress_start = Clock::now();
      encode_reply(req, res);
      const auto end = Clock::now();
      char timing[80];
      std::snprintf(timing, sizeof timing, "total;dur=%.2f, compress;dur=%.2f",
                    std::chrono::duration<double, std::milli>(end - start).count(),
                    std::chrono::duration<double, std::milli>(end - compress_start).count());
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
    http.Get("/api/scenes", route([this](const httplib::Request& req, httplib::Response& res) {
               send_json(res, 200, workbench.scenes(req.params).dump());
             }));
    http.Get(R"(/api/scenes/([^/]+))", route([this](const httplib::Request& req, httplib::Response& res) {
               send_json(res, 200, *workbench.scene_json(req.matches[1].str()));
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
    http.Get("/api/failures", route([this](const httplib::Request& req, httplib::Response& res) {
               json started = workbench.start_failures(req.params);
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
      // A route's own reply (plain body, or compressed into a sized provider) stands.
      if (!res.body.empty() || res.content_length_ > 0) return httplib::Server::HandlerResponse::Unhandled;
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
        // Bytes on the wire: a compressed reply travels as a sized provider, its body empty.
        const std::size_t bytes = res.body.empty() ? res.content_length_ : res.body.size();
        const std::string total = eq == std::string::npos ? "-" : timing.substr(eq + 4, timing.find(',', eq) - eq - 4);
        std::fprintf(stderr, "%s %s %d %zu B %s ms\n", req.method.c_str(), req.path.c_str(), res.status, bytes,
                     total.c_str());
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
  impl_->queue.stop();
  impl_->workbench.stop();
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
  impl_->queue.stop();
  impl_->workbench.stop();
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
