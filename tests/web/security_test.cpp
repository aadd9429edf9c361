// Who may talk to `prime serve` at all, checked before any route runs: the Host allow-list
// that closes DNS rebinding (loopback names and addresses, the bound address, --allow-host
// names), JSON-only POSTs and no CORS preflight, so a page elsewhere cannot make the server
// work, and the access token that serving off loopback requires (header, or the cookie the
// one-time /?token= URL sets).
#include "tests/web/web_client.h"

#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cctype>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

using nlohmann::json;
using prime::web::Server;
using prime::web::ServerOptions;
using prime::web::testing::Reply;
using prime::web::testing::TestServer;
using prime::web::testing::test_options;

const std::string kToken = "correct-horse-battery-staple-42";

// Sends one request exactly as written (every header chosen by the test, none added) over
// IPv4 or IPv6 loopback and reads the answer until the server closes the connection.
// status 0: no connection.
Reply send_raw(int port, const std::string& request, int family = AF_INET) {
  Reply reply;
  const int fd = ::socket(family, SOCK_STREAM, 0);
  if (fd < 0) return reply;
  int connected = -1;
  if (family == AF_INET6) {
    sockaddr_in6 address{};
    address.sin6_family = AF_INET6;
    address.sin6_port = htons(static_cast<std::uint16_t>(port));
    address.sin6_addr = in6addr_loopback;
    connected = ::connect(fd, reinterpret_cast<sockaddr*>(&address), sizeof address);
  } else {
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_port = htons(static_cast<std::uint16_t>(port));
    address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    connected = ::connect(fd, reinterpret_cast<sockaddr*>(&address), sizeof address);
  }
  if (connected != 0 || ::send(fd, request.data(), request.size(), 0) < 0) {
    ::close(fd);
    return reply;
  }
  std::string response;
  char buffer[4096];
  for (ssize_t n; (n = ::recv(fd, buffer, sizeof buffer, 0)) > 0;) response.append(buffer, static_cast<std::size_t>(n));
  ::close(fd);
  if (response.size() < 12) return reply;
  reply.status = std::stoi(response.substr(9, 3));
  const auto head_end = response.find("\r\n\r\n");
  const std::string head = response.substr(0, head_end);
  reply.body = head_end == std::string::npos ? "" : response.substr(head_end + 4);
  for (std::size_t line = head.find("\r\n"); line != std::string::npos;) {
    const std::size_t next = head.find("\r\n", line + 2);
    const std::string field = head.substr(line + 2, next == std::string::npos ? std::string::npos : next - line - 2);
    const auto colon = field.find(':');
    if (colon != std::string::npos)
      reply.headers.emplace(field.substr(0, colon), field.substr(field.find_first_not_of(' ', colon + 1)));
    line = next;
  }
  reply.content_type = reply.header("Content-Type");
  return reply;
}

// A request with the given Host header (none when host is empty) and extra header lines.
Reply request(int port, const std::string& method, const std::string& target, const std::string& host,
              const std::string& extra_headers = "", const std::string& body = "", int family = AF_INET) {
  std::string text = method + " " + target + " HTTP/1.1\r\n";
  if (!host.empty()) text += "Host: " + host + "\r\n";
  text += extra_headers;
  if (!body.empty()) text += "Content-Length: " + std::to_string(body.size()) + "\r\n";
  text += "Connection: close\r\n\r\n" + body;
  return send_raw(port, text, family);
}

void expect_json_error(const Reply& reply, int status, const std::string& field) {
  EXPECT_EQ(reply.status, status) << reply.body;
  EXPECT_NE(reply.content_type.find("application/json"), std::string::npos) << reply.content_type;
  const json body = json::parse(reply.body, nullptr, false);
  ASSERT_TRUE(body.is_object()) << reply.body;
  EXPECT_FALSE(body.value("error", std::string()).empty()) << reply.body;
  EXPECT_EQ(body.value("field", std::string("(none)")), field) << reply.body;
  EXPECT_EQ(body.value("status", 0), status) << reply.body;
}

std::string port_suffix(const TestServer& server) { return ":" + std::to_string(server.port()); }

// ---- Host allow-list: loopback names and addresses, with or without a port ----

// Each host as given, "HOST:" with the server's port appended.
void expect_served(const TestServer& server, const std::vector<std::string>& hosts) {
  for (std::string host : hosts) {
    if (host.back() == ':') host += std::to_string(server.port());
    const Reply reply = request(server.port(), "GET", "/api/health", host);
    EXPECT_EQ(reply.status, 200) << "Host: " << host << "\n" << reply.body;
  }
}

void expect_refused(const TestServer& server, const std::vector<std::string>& hosts) {
  for (const std::string& host : hosts) {
    SCOPED_TRACE("Host: " + host);
    expect_json_error(request(server.port(), "GET", "/api/health", host), 403, "Host");
  }
}

TEST(HostAllowList, LocalhostIsServedWithOrWithoutPort) {
  TestServer server;
  expect_served(server, {"localhost", "localhost:", "LocalHost:", "localhost."});
}

TEST(HostAllowList, Ipv4LoopbackIsServed) {
  TestServer server;
  expect_served(server, {"127.0.0.1", "127.0.0.1:", "127.1.2.3:", "127.255.255.254:"});
}

TEST(HostAllowList, Ipv6LoopbackIsServed) {
  TestServer server;
  expect_served(server, {"[::1]", "[::1]:", "[0:0:0:0:0:0:0:1]:", "[::ffff:127.0.0.1]:"});
}

// What a DNS-rebinding page sends: its own name, which now points at 127.0.0.1.
TEST(HostAllowList, ForeignNameIsRefusedWith403) {
  TestServer server;
  expect_refused(server, {"evil.example", "evil.example:8080", "EVIL.example:" + std::to_string(server.port())});
}

TEST(HostAllowList, LookAlikesOfLoopbackNamesAreRefused) {
  TestServer server;
  expect_refused(server, {"127.0.0.1.evil.example", "localhost.evil.example", "evillocalhost", "localhost2", "[::2]",
                          "128.0.0.1"});
}

// Forms some resolvers read as 127.0.0.1 but that are names to the allow-list.
TEST(HostAllowList, ShorthandIpv4FormsAreRefused) {
  TestServer server;
  expect_refused(server, {"127.1", "0x7f000001", "2130706433", "0177.0.0.1"});
}

TEST(HostAllowList, OtherMachinesAddressesAreRefused) {
  TestServer server;
  expect_refused(server, {"10.1.2.3", "192.168.0.7:8080", "[fd00::5]"});
}

TEST(HostAllowList, MalformedHostIsRefused) {
  TestServer server;
  expect_refused(server, {"[::1]evil", "[::1", "::1x", "localhost:http", "local host", "localhost:123456", "a/b"});
}

TEST(HostAllowList, MissingHostHeaderIsABadRequest) {
  TestServer server;
  expect_json_error(request(server.port(), "GET", "/api/health", ""), 400, "Host");
  expect_json_error(send_raw(server.port(), "GET /api/health HTTP/1.0\r\n\r\n"), 400, "Host");
  // An empty Host is no Host.
  expect_json_error(send_raw(server.port(), "GET / HTTP/1.1\r\nHost:\r\nConnection: close\r\n\r\n"), 400, "Host");
}

TEST(HostAllowList, TwoHostHeadersAreABadRequest) {
  TestServer server;
  expect_json_error(send_raw(server.port(), "GET /api/health HTTP/1.1\r\nHost: localhost\r\nHost: evil.example\r\n"
                                            "Connection: close\r\n\r\n"),
                    400, "Host");
}

// Every route and the static files, known paths or not: a foreign Host never reaches them.
TEST(HostAllowList, ForeignHostIsRefusedOnEveryRouteAndStaticFile) {
  TestServer server;
  const std::string good = "127.0.0.1" + port_suffix(server);
  ASSERT_EQ(request(server.port(), "GET", "/", good).status, 200);
  ASSERT_EQ(request(server.port(), "GET", "/app.js", good).status, 200);
  for (const char* path : {"/", "/index.html", "/app.js", "/style.css", "/no-such-file.js", "/api/health",
                           "/api/params", "/api/scenes?limit=1", "/api/scenes/anything", "/api/figure.svg",
                           "/api/figure.png", "/api/failures", "/api/jobs/1", "/api/no-such-route"}) {
    SCOPED_TRACE(path);
    const Reply reply = request(server.port(), "GET", path, "evil.example" + port_suffix(server));
    expect_json_error(reply, 403, "Host");
    EXPECT_EQ(reply.body.find("<html"), std::string::npos);
    EXPECT_EQ(request(server.port(), "HEAD", path, "evil.example").status, 403);
  }
  expect_json_error(request(server.port(), "POST", "/api/predict", "evil.example",
                            "Content-Type: application/json\r\n", "{\"scene\": \"x\"}"),
                    403, "Host");
}

TEST(HostAllowList, NamesGivenWithAllowHostAreServed) {
  ServerOptions options = test_options();
  options.allowed_hosts = {"workbench.example.org", "Team-Box:8443", "fd00::5"};
  TestServer server(options);
  for (const char* host : {"workbench.example.org", "workbench.example.org:443", "WORKBENCH.Example.org",
                           "team-box", "team-box:80", "[fd00::5]", "[fd00:0::5]:8080", "localhost"}) {
    EXPECT_EQ(request(server.port(), "GET", "/api/health", host).status, 200) << host;
  }
  for (const char* host : {"sub.workbench.example.org", "example.org", "workbench.example.org.evil.example",
                           "team-box2", "[fd00::6]"})
    expect_json_error(request(server.port(), "GET", "/api/health", host), 403, "Host");
}

TEST(HostAllowList, MalformedAllowedHostStopsTheServerFromStarting) {
  for (const char* bad : {"", "two words", "[fd00::5", "name:port", "evil.example/path"}) {
    ServerOptions options = test_options();
    options.allowed_hosts = {bad};
    EXPECT_THROW(Server{options}, std::runtime_error) << "'" << bad << "'";
  }
}

// A real IPv6 connection to a server bound to ::1, Host [::1]:port.
TEST(HostAllowList, ServesIpv6LoopbackConnections) {
  const int probe = ::socket(AF_INET6, SOCK_STREAM, 0);
  sockaddr_in6 any{};
  any.sin6_family = AF_INET6;
  any.sin6_addr = in6addr_loopback;
  const bool has_ipv6 = probe >= 0 && ::bind(probe, reinterpret_cast<sockaddr*>(&any), sizeof any) == 0;
  if (probe >= 0) ::close(probe);
  if (!has_ipv6) GTEST_SKIP() << "this machine has no IPv6 loopback (::1)";
  ServerOptions options = test_options();
  options.host = "::1";
  TestServer server(options);
  EXPECT_EQ(server.server().url(), "http://[::1]:" + std::to_string(server.port()) + "/");
  const Reply reply =
      request(server.port(), "GET", "/api/health", "[::1]" + port_suffix(server), "", "", AF_INET6);
  EXPECT_EQ(reply.status, 200) << reply.body;
  expect_json_error(request(server.port(), "GET", "/api/health", "evil.example", "", "", AF_INET6), 403, "Host");
}

// ---- POSTs are JSON; no CORS ----

TEST(JsonOnly, PostOfAnyOtherContentTypeIs415) {
  TestServer server;
  const std::string host = "127.0.0.1" + port_suffix(server);
  // What a form or a no-preflight fetch() from another site can send.
  for (const char* type : {"text/plain", "text/plain; charset=utf-8", "application/x-www-form-urlencoded",
                           "multipart/form-data; boundary=x", "application/jsonx", "application/json-seq",
                           "text/json"}) {
    SCOPED_TRACE(type);
    expect_json_error(request(server.port(), "POST", "/api/predict", host, std::string("Content-Type: ") + type + "\r\n",
                              "{\"scene\": \"x\"}"),
                      415, "Content-Type");
  }
  expect_json_error(request(server.port(), "POST", "/api/predict", host, "", "{\"scene\": \"x\"}"), 415,
                    "Content-Type");
}

TEST(JsonOnly, JsonContentTypesReachTheRoute) {
  TestServer server;
  for (const char* type : {"application/json", "application/json; charset=utf-8", "Application/JSON"}) {
    SCOPED_TRACE(type);
    // "[1]" is valid JSON but not a request: the route's own 400 proves the filter let it pass.
    expect_json_error(server.post("/api/predict", "[1]", type), 400, "body");
  }
}

// Reads one whole response (head and Content-Length body) from a connected socket.
std::string read_one_response(int fd) {
  std::string response;
  char c;
  while (response.find("\r\n\r\n") == std::string::npos && ::recv(fd, &c, 1, 0) == 1) response += c;
  const auto at = response.find("Content-Length: ");
  std::size_t length = at == std::string::npos ? 0 : std::stoul(response.substr(at + 16));
  for (; length > 0 && ::recv(fd, &c, 1, 0) == 1; --length) response += c;
  return response;
}

// A refused POST's body is skipped, never parsed as a request of its own: on the same
// connection the next answer is the next real request's.
TEST(JsonOnly, RefusedBodyIsNotAnsweredAsARequest) {
  TestServer server;
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(static_cast<std::uint16_t>(server.port()));
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::connect(fd, reinterpret_cast<sockaddr*>(&address), sizeof address), 0);
  const std::string hidden = "GET /api/health HTTP/1.1\r\nHost: localhost\r\n\r\n";
  const std::string refused = "POST /api/predict HTTP/1.1\r\nHost: localhost\r\nContent-Type: text/plain\r\n"
                              "Content-Length: " + std::to_string(hidden.size()) + "\r\n\r\n" + hidden;
  ASSERT_GT(::send(fd, refused.data(), refused.size(), 0), 0);
  const std::string first = read_one_response(fd);
  const std::string next = "GET /api/params HTTP/1.1\r\nHost: localhost\r\nConnection: close\r\n\r\n";
  ASSERT_GT(::send(fd, next.data(), next.size(), 0), 0);
  std::string rest;
  char buffer[4096];
  for (ssize_t n; (n = ::recv(fd, buffer, sizeof buffer, 0)) > 0;) rest.append(buffer, static_cast<std::size_t>(n));
  ::close(fd);
  EXPECT_EQ(first.substr(0, 12), "HTTP/1.1 415") << first;
  EXPECT_EQ(rest.substr(0, 12), "HTTP/1.1 200") << rest.substr(0, 200);
  EXPECT_NE(rest.find("\"params\""), std::string::npos) << "the second answer is not /api/params'";
  EXPECT_EQ(rest.find("\"scenes\""), std::string::npos) << "the request hidden in the body was answered";
  EXPECT_EQ(rest.find("HTTP/1.1 ", 1), std::string::npos) << rest.substr(0, 400);
}

TEST(NoCors, PreflightIsRefusedWithoutCorsHeaders) {
  TestServer server;
  const Reply reply = request(server.port(), "OPTIONS", "/api/predict", "127.0.0.1" + port_suffix(server),
                              "Origin: http://evil.example\r\nAccess-Control-Request-Method: POST\r\n"
                              "Access-Control-Request-Headers: content-type\r\n");
  expect_json_error(reply, 405, "method");
  EXPECT_FALSE(reply.header("Allow").empty());
  for (const auto& [name, value] : reply.headers) EXPECT_NE(name.rfind("Access-Control-", 0), 0u) << name;
}

TEST(NoCors, NoRouteSendsCorsHeadersToAnotherOrigin) {
  TestServer server;
  const std::string host = "127.0.0.1" + port_suffix(server);
  for (const char* path : {"/", "/api/health", "/api/params", "/api/scenes?limit=1", "/api/no-such-route"}) {
    const Reply reply = request(server.port(), "GET", path, host, "Origin: http://evil.example\r\n");
    EXPECT_NE(reply.status, 0) << path;
    for (const auto& [name, value] : reply.headers) EXPECT_NE(name.rfind("Access-Control-", 0), 0u) << path << ": " << name;
  }
}

// ---- The access token ----

TEST(AccessToken, NonLoopbackAddressWithoutTokenRefusesToStart) {
  for (const char* host : {"0.0.0.0", "::", "", "192.0.2.10", "workbench.example.org"}) {
    ServerOptions options = test_options();
    options.host = host;
    try {
      Server server(options);
      ADD_FAILURE() << "started on '" << host << "' without a token";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("access token"), std::string::npos) << e.what();
    }
  }
  for (const char* host : {"127.0.0.1", "localhost", "::1", "127.0.0.5"}) {
    ServerOptions options = test_options();
    options.host = host;
    EXPECT_NO_THROW(Server{options}) << host;
  }
}

TEST(AccessToken, TooShortOrUnsafeTokenRefusesToStart) {
  for (const char* token : {"short", "fifteen-chars15", "has spaces in it here", "semi;colon;in;the;token", "quote\"dquote\"dquote"}) {
    ServerOptions options = test_options();
    options.access_token = token;
    EXPECT_THROW(Server{options}, std::runtime_error) << token;
  }
}

TEST(AccessToken, NewTokensAreLongRandomHex) {
  const std::string a = prime::web::new_access_token();
  const std::string b = prime::web::new_access_token();
  EXPECT_EQ(a.size(), 48u);
  EXPECT_EQ(a.find_first_not_of("0123456789abcdef"), std::string::npos) << a;
  EXPECT_NE(a, b);
}

ServerOptions token_options() {
  ServerOptions options = test_options();
  options.access_token = kToken;
  return options;
}

TEST(AccessToken, EveryRouteAndStaticFileNeedsIt) {
  TestServer server(token_options());
  const std::string host = "127.0.0.1" + port_suffix(server);
  for (const char* path : {"/", "/app.js", "/api/health", "/api/scenes?limit=1", "/api/figure.svg", "/api/no-such-route"}) {
    SCOPED_TRACE(path);
    const Reply reply = request(server.port(), "GET", path, host);
    expect_json_error(reply, 401, "token");
    EXPECT_FALSE(reply.header("WWW-Authenticate").empty());
    expect_json_error(request(server.port(), "GET", path, host, "Authorization: token wrong-" + kToken + "\r\n"), 401,
                      "token");
    expect_json_error(request(server.port(), "GET", path, host, "Authorization: token " + kToken.substr(1) + "\r\n"), 401,
                      "token");
  }
  // Without the token a POST is refused before its Content-Type is even looked at.
  expect_json_error(request(server.port(), "POST", "/api/predict", host, "Content-Type: text/plain\r\n", "{}"), 401,
                    "token");
}

TEST(AccessToken, AuthorizationHeaderGrantsAccess) {
  TestServer server(token_options());
  const std::string host = "localhost" + port_suffix(server);
  for (const std::string scheme : {"token", "Token", "Bearer"}) {
    const Reply reply = request(server.port(), "GET", "/api/health", host, "Authorization: " + scheme + " " + kToken + "\r\n");
    EXPECT_EQ(reply.status, 200) << scheme << ": " << reply.body;
  }
  const Reply page = request(server.port(), "GET", "/", host, "Authorization: token " + kToken + "\r\n");
  EXPECT_EQ(page.status, 200);
  EXPECT_NE(page.body.find("<"), std::string::npos);
  // With the token, POSTs are still JSON only.
  expect_json_error(request(server.port(), "POST", "/api/predict", host,
                            "Authorization: token " + kToken + "\r\nContent-Type: text/plain\r\n", "{}"),
                    415, "Content-Type");
}

TEST(AccessToken, TokenDoesNotLiftTheHostCheck) {
  TestServer server(token_options());
  expect_json_error(request(server.port(), "GET", "/api/health", "evil.example", "Authorization: token " + kToken + "\r\n"),
                    403, "Host");
}

// As Jupyter: /?token=T sets an HttpOnly cookie and redirects to the same URL without the
// token; from then on the cookie alone grants access, so links and downloads just work.
TEST(AccessToken, OneTimeUrlSetsACookieAndDropsTheTokenFromTheUrl) {
  TestServer server(token_options());
  const std::string host = "127.0.0.1" + port_suffix(server);
  const Reply redirect = request(server.port(), "GET", "/?token=" + kToken, host);
  ASSERT_EQ(redirect.status, 302) << redirect.body;
  EXPECT_EQ(redirect.header("Location"), "/");
  const std::string cookie = redirect.header("Set-Cookie");
  const std::string name = "prime_token_" + std::to_string(server.port());
  EXPECT_EQ(cookie.rfind(name + "=" + kToken + ";", 0), 0u) << cookie;
  EXPECT_NE(cookie.find("HttpOnly"), std::string::npos) << cookie;
  EXPECT_NE(cookie.find("SameSite="), std::string::npos) << cookie;
  EXPECT_NE(cookie.find("Path=/"), std::string::npos) << cookie;

  const std::string with_cookie = "Cookie: other=1; " + name + "=" + kToken + "\r\n";
  EXPECT_EQ(request(server.port(), "GET", "/", host, with_cookie).status, 200);
  EXPECT_EQ(request(server.port(), "GET", "/api/scenes?limit=1", host, with_cookie).status, 200);
  EXPECT_EQ(request(server.port(), "POST", "/api/predict", host, with_cookie + "Content-Type: application/json\r\n", "[1]")
                .status,
            400);
  expect_json_error(request(server.port(), "GET", "/api/health", host, "Cookie: " + name + "=x" + kToken + "\r\n"), 401,
                    "token");
  // A cookie named for another port is another server's.
  expect_json_error(request(server.port(), "GET", "/api/health", host, "Cookie: prime_token_1=" + kToken + "\r\n"), 401,
                    "token");
}

TEST(AccessToken, OneTimeUrlKeepsTheOtherQueryParameters) {
  TestServer server(token_options());
  const std::string host = "127.0.0.1" + port_suffix(server);
  const Reply redirect = request(server.port(), "GET", "/api/scenes?limit=1&token=" + kToken + "&filter=a%20b", host);
  ASSERT_EQ(redirect.status, 302) << redirect.body;
  const std::string location = redirect.header("Location");
  EXPECT_EQ(location.rfind("/api/scenes?", 0), 0u) << location;
  EXPECT_NE(location.find("limit=1"), std::string::npos) << location;
  EXPECT_NE(location.find("filter=a%20b"), std::string::npos) << location;
  EXPECT_EQ(location.find("token"), std::string::npos) << location;
  // A path that looks like another site (//evil.example) stays on this one.
  const Reply offsite = request(server.port(), "GET", "//evil.example/?token=" + kToken, host);
  ASSERT_EQ(offsite.status, 302);
  EXPECT_EQ(offsite.header("Location").rfind("//", 0), std::string::npos) << offsite.header("Location");
}

TEST(AccessToken, WrongOneTimeUrlSetsNoCookie) {
  TestServer server(token_options());
  const Reply reply = request(server.port(), "GET", "/?token=" + kToken + "x", "127.0.0.1" + port_suffix(server));
  expect_json_error(reply, 401, "token");
  EXPECT_TRUE(reply.header("Set-Cookie").empty());
}

TEST(AccessToken, UrlCarriesTheTokenAndTheBoundAddress) {
  TestServer open_server;
  EXPECT_EQ(open_server.server().url(), "http://127.0.0.1:" + std::to_string(open_server.port()) + "/");
  EXPECT_EQ(open_server.get("/api/health").status, 200);
  TestServer server(token_options());
  const std::string url = server.server().url();
  EXPECT_EQ(url, "http://127.0.0.1:" + std::to_string(server.port()) + "/?token=" + kToken);
  // The printed URL is the one-time URL that lets a browser in.
  EXPECT_EQ(request(server.port(), "GET", url.substr(url.find('/', 7)), url.substr(7, url.find('/', 7) - 7)).status, 302);
}

// Bound to every address: the URL names this machine (what another machine can reach), and
// that name is served, with the token.
TEST(AccessToken, EveryAddressServesThisMachinesNameWithTheToken) {
  ServerOptions options = token_options();
  options.host = "0.0.0.0";
  TestServer server(options);
  const std::string auth = "Authorization: token " + kToken + "\r\n";
  expect_json_error(request(server.port(), "GET", "/api/health", "evil.example", auth), 403, "Host");
  char name[256] = {};
  ASSERT_EQ(gethostname(name, sizeof name - 1), 0);
  std::string machine = name;
  for (char& c : machine) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  const std::vector<std::string> urls = server.server().urls();
  ASSERT_FALSE(urls.empty());
  EXPECT_EQ(urls.front(), "http://" + machine + ":" + std::to_string(server.port()) + "/?token=" + kToken);
  std::set<std::string> distinct(urls.begin(), urls.end());
  EXPECT_EQ(distinct.size(), urls.size());
  for (const std::string& url : urls) EXPECT_EQ(url.find("127.0.0.1"), std::string::npos) << url;
  EXPECT_EQ(request(server.port(), "GET", "/api/health", machine + port_suffix(server), auth).status, 200);
  expect_json_error(request(server.port(), "GET", "/api/health", machine + port_suffix(server)), 401, "token");
  // Every other URL printed names an address of this machine that is answered too.
  for (std::size_t i = 1; i < urls.size(); ++i) {
    const std::string authority = urls[i].substr(7, urls[i].find('/', 7) - 7);
    EXPECT_EQ(request(server.port(), "GET", "/api/health", authority, auth).status, 200) << authority;
  }
}

}  // namespace
