#include "web/server.h"

#include "web/compression.h"
#include "web/static_files.h"
#include "web/work_queue.h"

// After the engine-free headers above: httplib.h pulls in <resolv.h>, whose macros break
// Eigen, and nothing in this file needs Eigen.
#include <httplib.h>

#include <arpa/inet.h>
#include <ifaddrs.h>
#include <netinet/in.h>
#include <sys/random.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <future>
#include <optional>
#include <set>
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

// ---- Request filtering: who may talk to the server at all (Host, token, Content-Type) ----

std::string lower(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(), [](unsigned char c) { return std::tolower(c); });
  return text;
}

bool all_digits(const std::string& text) {
  return std::all_of(text.begin(), text.end(), [](unsigned char c) { return std::isdigit(c); });
}

// "a.b.c.d" exactly (inet_pton takes no shorthand such as 127.1 or 0x7f.1), in canonical form.
std::optional<in_addr> parse_ipv4(const std::string& text) {
  in_addr address{};
  if (inet_pton(AF_INET, text.c_str(), &address) != 1) return std::nullopt;
  return address;
}

std::optional<in6_addr> parse_ipv6(const std::string& text) {
  in6_addr address{};
  if (inet_pton(AF_INET6, text.c_str(), &address) != 1) return std::nullopt;
  return address;
}

std::string format_ipv6(const in6_addr& address) {
  char text[INET6_ADDRSTRLEN];
  inet_ntop(AF_INET6, &address, text, sizeof text);
  return std::string("[") + text + "]";
}

std::string format_ipv4(const in_addr& address) {
  char text[INET_ADDRSTRLEN];
  inet_ntop(AF_INET, &address, text, sizeof text);
  return text;
}

// The host part of a Host header or an --allow-host value ("name", "name:port", "[v6]",
// "[v6]:port", and a bare v6 address), lower case, IP addresses in canonical form, a
// name's trailing dot dropped; nullopt when it is not of that shape.
std::optional<std::string> canonical_host(const std::string& given) {
  std::string text = lower(given);
  const auto first = text.find_first_not_of(" \t");
  if (first == std::string::npos) return std::nullopt;
  text = text.substr(first, text.find_last_not_of(" \t") - first + 1);
  if (text.front() != '[' && std::count(text.begin(), text.end(), ':') > 1) text = "[" + text + "]";
  std::string host;
  std::string rest;
  if (text.front() == '[') {
    const auto close = text.find(']');
    if (close == std::string::npos) return std::nullopt;
    const auto address = parse_ipv6(text.substr(1, close - 1));
    if (!address) return std::nullopt;
    host = format_ipv6(*address);
    rest = text.substr(close + 1);
  } else {
    const auto colon = text.find(':');
    host = text.substr(0, colon);
    if (colon != std::string::npos) rest = text.substr(colon);
    if (host.size() > 1 && host.back() == '.') host.pop_back();
    if (host.empty() || !std::all_of(host.begin(), host.end(), [](unsigned char c) {
          return std::isalnum(c) || c == '-' || c == '.' || c == '_';
        }))
      return std::nullopt;
    if (const auto address = parse_ipv4(host)) host = format_ipv4(*address);
  }
  if (!rest.empty() && (rest.front() != ':' || rest.size() > 6 || !all_digits(rest.substr(1)))) return std::nullopt;
  return host;
}

bool is_loopback_canonical(const std::string& host) {
  if (host == "localhost") return true;
  if (const auto v4 = parse_ipv4(host)) return (ntohl(v4->s_addr) >> 24) == 127;
  if (host.size() > 2 && host.front() == '[') {
    const auto v6 = parse_ipv6(host.substr(1, host.size() - 2));
    if (!v6) return false;
    if (IN6_IS_ADDR_LOOPBACK(&*v6)) return true;
    return IN6_IS_ADDR_V4MAPPED(&*v6) && v6->s6_addr[12] == 127;
  }
  return false;
}

bool is_wildcard_host(const std::string& host) { return host.empty() || host == "0.0.0.0" || host == "::" || host == "[::]"; }

std::string this_machine_name() {
  char name[256] = {};
  if (gethostname(name, sizeof name - 1) != 0 || !name[0]) return "";
  return lower(name);
}

// This machine's addresses other than loopback and IPv6 link-local ones (those need a zone).
std::vector<std::string> this_machine_addresses() {
  std::vector<std::string> addresses;
  ifaddrs* list = nullptr;
  if (getifaddrs(&list) != 0) return addresses;
  for (const ifaddrs* entry = list; entry; entry = entry->ifa_next) {
    if (!entry->ifa_addr) continue;
    std::string text;
    if (entry->ifa_addr->sa_family == AF_INET) {
      text = format_ipv4(reinterpret_cast<const sockaddr_in*>(entry->ifa_addr)->sin_addr);
    } else if (entry->ifa_addr->sa_family == AF_INET6) {
      const in6_addr& a = reinterpret_cast<const sockaddr_in6*>(entry->ifa_addr)->sin6_addr;
      if (IN6_IS_ADDR_LINKLOCAL(&a)) continue;
      text = format_ipv6(a);
    } else {
      continue;
    }
    if (!is_loopback_canonical(text) && std::find(addresses.begin(), addresses.end(), text) == addresses.end())
      addresses.push_back(text);
  }
  freeifaddrs(list);
  return addresses;
}

// Equal without an early exit, so the time taken says nothing about where a guess differs.
bool equal_in_constant_time(const std::string& given, const std::string& secret) {
  unsigned char difference = given.size() == secret.size() ? 0 : 1;
  for (std::size_t i = 0; i < secret.size(); ++i)
    difference |= static_cast<unsigned char>(secret[i] ^ (i < given.size() ? given[i] : 0));
  return difference == 0;
}

bool is_token_character(unsigned char c) { return std::isalnum(c) || c == '-' || c == '_' || c == '.' || c == '~'; }

// `Authorization: token T` (as Jupyter) or `Authorization: Bearer T`.
std::string token_from_authorization(const httplib::Request& req) {
  const std::string header = req.get_header_value("Authorization");
  const auto space = header.find(' ');
  if (space == std::string::npos) return "";
  const std::string scheme = lower(header.substr(0, space));
  if (scheme != "token" && scheme != "bearer") return "";
  const auto value = header.find_first_not_of(' ', space);
  return value == std::string::npos ? "" : header.substr(value);
}

std::vector<std::string> cookie_values(const httplib::Request& req, const std::string& name) {
  std::vector<std::string> values;
  const auto [begin, end] = req.headers.equal_range("Cookie");
  for (auto it = begin; it != end; ++it) {
    std::istringstream pairs(it->second);
    for (std::string pair; std::getline(pairs, pair, ';');) {
      const auto start = pair.find_first_not_of(' ');
      const auto eq = pair.find('=');
      if (start == std::string::npos || eq == std::string::npos) continue;
      if (pair.substr(start, eq - start) == name) values.push_back(pair.substr(eq + 1));
    }
  }
  return values;
}

std::string percent_encode(const std::string& text, const char* also_kept) {
  static const char* hex = "0123456789ABCDEF";
  std::string out;
  for (const unsigned char c : text) {
    if (std::isalnum(c) || std::strchr("-._~", c) || (c && std::strchr(also_kept, c))) {
      out += static_cast<char>(c);
    } else {
      out += '%';
      out += hex[c >> 4];
      out += hex[c & 15];
    }
  }
  return out;
}

// Where /path?token=T&rest sends the browser once the cookie is set: the same request
// without the token (one leading slash, so it cannot become another site's //host URL).
std::string location_without_token(const httplib::Request& req) {
  std::string path = req.path;
  const auto first = path.find_first_not_of('/');
  path = "/" + (first == std::string::npos ? std::string() : path.substr(first));
  std::string location = percent_encode(path, "/!$&'()*+,;=:@");
  char separator = '?';
  for (const auto& [name, value] : req.params) {
    if (name == "token") continue;
    location += separator + percent_encode(name, "") + "=" + percent_encode(value, "");
    separator = '&';
  }
  return location;
}

bool is_json_media_type(const std::string& content_type) {
  const std::string type = lower(content_type.substr(0, content_type.find(';')));
  const auto first = type.find_first_not_of(" \t");
  if (first == std::string::npos) return false;
  return type.substr(first, type.find_last_not_of(" \t") - first + 1) == "application/json";
}


// The options a server may start with: a token of URL-safe characters long enough not to
// be guessed, well-formed allowed hosts, and a token whenever the address is not loopback.
ServerOptions checked_access(ServerOptions options) {
  const std::string& token = options.access_token;
  if (!token.empty() && (token.size() < 16 || !std::all_of(token.begin(), token.end(), is_token_character)))
    throw std::runtime_error("the access token needs at least 16 characters of A-Z a-z 0-9 - _ . ~");
  for (const std::string& name : options.allowed_hosts)
    if (!canonical_host(name))
      throw std::runtime_error("allowed host '" + name + "' is not a host name or address (NAME, NAME:PORT or [IPv6])");
  const auto host = canonical_host(options.host);
  const bool loopback = host && is_loopback_canonical(*host);
  if (!loopback && token.empty())
    throw std::runtime_error("refusing to serve on " + options.host +
                             " without an access token: other machines can reach that address and would read "
                             "every scene of " + options.workbench.data_root);
  return options;
}

std::set<std::string> answered_host_names(const ServerOptions& options) {
  std::set<std::string> names;
  for (const std::string& name : options.allowed_hosts) names.insert(*canonical_host(name));
  if (is_wildcard_host(options.host)) {
    if (const std::string name = this_machine_name(); !name.empty()) names.insert(name);
    for (const std::string& address : this_machine_addresses()) names.insert(address);
  } else if (const auto host = canonical_host(options.host)) {
    names.insert(*host);
  }
  return names;
}

}  // namespace

struct Server::Impl {
  ServerOptions options;
  Workbench workbench;
  StaticFiles static_files;
  WorkQueue queue;
  httplib::Server http;
  int bound_port = -1;
  // Host names answered besides the loopback ones, in canonical form (canonical_host).
  std::set<std::string> answered_hosts = answered_host_names(options);

  explicit Impl(ServerOptions o)
      : options(std::move(o)),
        workbench([&] {
          WorkbenchOptions w = options.workbench;
          w.render_workers = std::max<std::size_t>(1, options.workers);
          return w;
        }()),
        static_files(options.static_root),
        queue(options.workers, options.queue) {}

  const RunIndex& runs() const {
    static const RunIndex none;
    return options.runs ? *options.runs : none;
  }

  // Runs fn on a worker of the bounded queue and waits for it; a full queue is a 503. The
  // request's time budget (limits.request_time_s) runs from here: past it the answer is a
  // 504 at once, and the work is cancelled at its next check point, or dropped unrun when
  // it is still waiting. fn therefore owns copies of what it reads (the HTTP thread may
  // have answered and moved on when it runs).
  template <typename Result>
  Result on_worker(std::function<Result(std::size_t, const pipeline::Cancellation&)> fn) {
    const double budget_s = options.workbench.limits.request_time_s;
    const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(budget_s));
    auto cancellation = std::make_shared<pipeline::Cancellation>(deadline);
    auto promise = std::make_shared<std::promise<Result>>();
    std::future<Result> result = promise->get_future();
    const bool accepted = queue.try_submit([this, promise, cancellation, fn = std::move(fn)](std::size_t worker) {
      try {
        if (options.before_work) options.before_work();
        cancellation->check("it reached a worker");
        promise->set_value(fn(worker, *cancellation));
      } catch (...) {
        promise->set_exception(std::current_exception());
      }
    });
    if (!accepted)
      throw ApiError(503, "busy: " + std::to_string(queue.workers()) + " workers and " +
                              std::to_string(queue.waiting_slots()) + " waiting slots are taken; retry shortly",
                     "");
    const auto timed_out = [&] {
      cancellation->cancel();
      char budget[32];
      std::snprintf(budget, sizeof budget, "%g", budget_s);
      return ApiError(504, std::string("the request ran past its time budget of ") + budget +
                               " s (limits.request_time_s) and was cancelled",
                      "");
    };
    if (result.wait_until(deadline) != std::future_status::ready) throw timed_out();
    try {
      return result.get();
    } catch (const pipeline::Cancelled&) {
      throw timed_out();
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

  // Every request passes here before routing (API routes, static files, unknown paths): a
  // Host outside the allow-list, a missing access token, a CORS preflight or a POST that is
  // not JSON never reaches a handler. Each refusal is a JSON error.
  httplib::Server::HandlerResponse filter_request(const httplib::Request& req, httplib::Response& res) {
    using Verdict = httplib::Server::HandlerResponse;
    const auto refuse = [&res](int status, const std::string& message, const std::string& field) {
      send_error(res, status, message, field);
      return Verdict::Handled;
    };
    const std::size_t hosts = req.get_header_value_count("Host");
    if (hosts != 1)
      return refuse(400, hosts ? "more than one Host header" : "a request needs a Host header (HTTP/1.1)", "Host");
    const std::string host_header = req.get_header_value("Host");
    const auto host = canonical_host(host_header);
    if (!host || !(is_loopback_canonical(*host) || answered_hosts.count(*host)))
      return refuse(403,
                    "Host '" + host_header +
                        "' is not served here: this workbench answers to loopback names (localhost, 127.0.0.1, "
                        "[::1]), the address it is bound to and the names given with --allow-host",
                    "Host");
    if (req.method == "OPTIONS") {
      res.set_header("Allow", "GET, HEAD, POST");
      return refuse(405, "OPTIONS is refused: the API sends no CORS headers and answers its own page only", "method");
    }
    if (!options.access_token.empty()) {
      const std::string cookie = cookie_name();
      if ((req.method == "GET" || req.method == "HEAD") && req.has_param("token")) {
        if (!equal_in_constant_time(req.get_param_value("token"), options.access_token))
          return refuse(401, "wrong access token in ?token=", "token");
        // The one-time URL: keep the token in an HttpOnly cookie, drop it from the address bar.
        res.status = 302;
        res.set_header("Set-Cookie", cookie + "=" + options.access_token + "; Path=/; HttpOnly; SameSite=Lax");
        res.set_header("Location", location_without_token(req));
        res.set_header("Cache-Control", "no-store");
        return Verdict::Handled;
      }
      bool granted = equal_in_constant_time(token_from_authorization(req), options.access_token);
      for (const std::string& value : cookie_values(req, cookie))
        granted = equal_in_constant_time(value, options.access_token) || granted;
      if (!granted) {
        res.set_header("WWW-Authenticate", "token");
        return refuse(401,
                      "this workbench needs its access token: open the URL that prime serve printed "
                      "(/?token=...), or send the header 'Authorization: token ...'",
                      "token");
      }
    }
    if (req.method == "POST" && !is_json_media_type(req.get_header_value("Content-Type")))
      return refuse(415,
                    "POST bodies are JSON: send 'Content-Type: application/json' (got '" +
                        req.get_header_value("Content-Type") + "')",
                    "Content-Type");
    return Verdict::Unhandled;
  }

  // Per port: browsers share cookies between the ports of one host.
  std::string cookie_name() const { return "prime_token_" + std::to_string(bound_port); }

  void install_routes() {
    http.Get("/api/health", route([this](const httplib::Request&, httplib::Response& res) {
               json health = workbench.health();
               health["queue"] = {{"workers", queue.workers()}, {"waiting_slots", queue.waiting_slots()},
                                  {"waiting", queue.waiting()}};
               health["limits"] = limits_json(options.workbench.limits);
               send_json(res, 200, health.dump());
             }));
    http.Get("/api/params", route([this](const httplib::Request&, httplib::Response& res) {
               send_json(res, 200, workbench.params_json());
             }));
    // Both may load scenes: on a worker, never on the HTTP thread (a page of scenes
    // summarised already is answered at once).
    http.Get("/api/scenes", route([this](const httplib::Request& req, httplib::Response& res) {
               if (const auto page = workbench.cached_scenes(req.params)) return send_json(res, 200, page->dump());
               send_json(res, 200, on_worker<std::string>([this, query = req.params](std::size_t, const pipeline::Cancellation&) {
                           return workbench.scenes(query).dump();
                         }));
             }));
    http.Get(R"(/api/scenes/([^/]+))", route([this](const httplib::Request& req, httplib::Response& res) {
               const std::string id = req.matches[1].str();
               send_json(res, 200, *on_worker<std::shared_ptr<const std::string>>(
                                       [this, id](std::size_t, const pipeline::Cancellation&) { return workbench.scene_json(id); }));
             }));
    http.Get(R"(/api/scenes/([^/]+)/samples)", route([this](const httplib::Request& req, httplib::Response& res) {
               const std::string id = req.matches[1].str();
               send_json(res, 200, on_worker<std::string>([this, id, params = req.params](std::size_t, const pipeline::Cancellation&) {
                                     return workbench.scene_samples(id, params).dump();
                                   }));
             }));
    http.Get("/api/methods", route([this](const httplib::Request&, httplib::Response& res) {
               send_json(res, 200, workbench.methods().dump());
             }));
    http.Post("/api/predict", route([this](const httplib::Request& req, httplib::Response& res) {
                const PredictRequest request = workbench.parse_predict(req.body);
                auto document = workbench.cached_prediction(request);
                const bool cached = document != nullptr;
                if (!document)
                  document = on_worker<std::shared_ptr<const std::string>>(
                      [this, request](std::size_t, const pipeline::Cancellation& cancellation) {
                        return workbench.predict(request, &cancellation);
                      });
                res.set_header("X-Prime-Cache", cached ? "hit" : "miss");
                send_json(res, 200, *document);
              }));
    http.Post("/api/forecast", route([this](const httplib::Request& req, httplib::Response& res) {
                const Workbench::ForecastRequest request = workbench.parse_forecast(req.body);
                const auto document = on_worker<std::shared_ptr<const std::string>>(
                    [this, request](std::size_t, const pipeline::Cancellation& cancellation) {
                      return workbench.forecast(request, &cancellation);
                    });
                send_json(res, 200, *document);
              }));
    for (const auto& [pattern, format] : {std::pair{"/api/figure.svg", FigureFormat::Svg}, std::pair{"/api/figure.png", FigureFormat::Png}}) {
      http.Get(pattern, route([this, format = format](const httplib::Request& req, httplib::Response& res) {
                 const FigureRequest request = workbench.parse_figure(req.params, format);
                 auto payload = workbench.cached_figure(request);
                 if (!payload)
                   payload = on_worker<std::shared_ptr<const Payload>>(
                       [this, request](std::size_t worker, const pipeline::Cancellation& cancellation) {
                         return workbench.figure(request, worker, &cancellation);
                       });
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
    // Finished runs (prime serve --runs): loaded at start, answered on the HTTP thread.
    http.Get("/api/runs", route([this](const httplib::Request&, httplib::Response& res) { send_json(res, 200, runs().list().dump()); }));
    http.Get(R"(/api/runs/([^/]+))", route([this](const httplib::Request& req, httplib::Response& res) {
               send_json(res, 200, runs().run(req.matches[1].str()).dump());
             }));
    http.Get(R"(/api/runs/([^/]+)/samples)", route([this](const httplib::Request& req, httplib::Response& res) {
               send_json(res, 200, runs().samples(req.matches[1].str(), req.params).dump());
             }));
    http.Get(R"(/api/runs/([^/]+)/histogram)", route([this](const httplib::Request& req, httplib::Response& res) {
               send_json(res, 200, runs().histogram(req.matches[1].str(), req.params).dump());
             }));
    http.Get(R"(/api/runs/([^/]+)/sample)", route([this](const httplib::Request& req, httplib::Response& res) {
               send_json(res, 200, runs().sample(req.matches[1].str(), req.params).dump());
             }));
    http.Get(R"(/api/runs/([^/]+)/compare/([^/]+))", route([this](const httplib::Request& req, httplib::Response& res) {
               send_json(res, 200, runs().compare(req.matches[1].str(), req.matches[2].str(), req.params).dump());
             }));
    http.Get("/api/models", route([this](const httplib::Request&, httplib::Response& res) {
               if (options.models.is_null()) throw ApiError(404, "this server does not report its models", "path");
               send_json(res, 200, options.models.dump());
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

bool is_loopback_host(const std::string& host) {
  const auto canonical = canonical_host(host);
  return canonical && is_loopback_canonical(*canonical);
}

std::string new_access_token() {
  unsigned char bytes[24];
  std::size_t filled = 0;
  while (filled < sizeof bytes) {
    const ssize_t n = getrandom(bytes + filled, sizeof bytes - filled, 0);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw std::runtime_error(std::string("cannot read random bytes for an access token: ") + std::strerror(errno));
    filled += static_cast<std::size_t>(n);
  }
  static const char* hex = "0123456789abcdef";
  std::string token;
  for (const unsigned char b : bytes) {
    token += hex[b >> 4];
    token += hex[b & 15];
  }
  return token;
}

Server::Server(ServerOptions options) : impl_(std::make_unique<Impl>(checked_access(std::move(options)))) {
  auto& http = impl_->http;
  http.set_tcp_nodelay(true);
  http.set_payload_max_length(impl_->options.max_body_bytes);
  const std::size_t threads = impl_->options.http_threads
                                  ? impl_->options.http_threads
                                  : std::max<std::size_t>(1, impl_->options.workers) + impl_->options.queue + 8;
  http.new_task_queue = [threads] { return new httplib::ThreadPool(threads); };
  http.set_keep_alive_timeout(2);
  http.set_pre_routing_handler([impl = impl_.get()](const httplib::Request& req, httplib::Response& res) {
    return impl->filter_request(req, res);
  });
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

std::string Server::url() const { return urls().front(); }

std::vector<std::string> Server::urls() const {
  const ServerOptions& o = impl_->options;
  std::vector<std::string> hosts;
  if (is_wildcard_host(o.host)) {
    const std::string name = this_machine_name();
    hosts.push_back(name.empty() ? "127.0.0.1" : name);
    for (const std::string& address : this_machine_addresses()) hosts.push_back(address);
  } else {
    hosts.push_back(canonical_host(o.host).value_or(o.host));
  }
  std::vector<std::string> urls;
  for (const std::string& host : hosts)
    urls.push_back("http://" + host + ":" + std::to_string(impl_->bound_port) + "/" +
                   (o.access_token.empty() ? "" : "?token=" + o.access_token));
  return urls;
}

Workbench& Server::workbench() { return impl_->workbench; }

}  // namespace prime::web
