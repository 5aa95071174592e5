// The web page's API and HTTP server (the web issue): bodies validated before anything changes
// (400, the service's state refusals 409), static files from the web root only (no traversal,
// no listings, content types), the origin rule for state-changing requests, the body limit,
// malformed requests answered while the server goes on, and /api/events. The security model
// (docs/api.md): every request but Stop needs the operator key or its session cookie.
#include <gtest/gtest.h>

#include <array>
#include <boost/asio/connect.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <filesystem>
#include <fstream>
#include <functional>
#include <thread>

#include "http/api.h"
#include "http/http_server.h"
#include "loopback_client.h"
#include "service/sim_service.h"
#include "test_dir.h"

namespace holonav::http {
namespace {

namespace beast = boost::beast;
namespace bhttp = beast::http;
using tcp = boost::asio::ip::tcp;
using nlohmann::json;

constexpr const char* kKey = "00112233445566778899aabbccddeeff";
constexpr const char* kBearer = "Bearer 00112233445566778899aabbccddeeff";

/// A request as the operator's script sends it (the key in the Authorization header).
ApiRequest Req(const std::string& method, const std::string& target, const std::string& body = "",
               const std::string& authorization = kBearer) {
  ApiRequest r;
  r.method = method;
  r.target = target;
  r.body = body;
  r.authorization = authorization;
  return r;
}

std::unique_ptr<service::SimService> MakeSim(const std::string& name) {
  const std::string dir = holonav::testing::FreshTestDir(name);
  service::ServiceOptions options;
  options.map_yaml = std::string(HOLONAV_SHARED_DATA) + "/maps/willow-2010-02-18-0.10.yaml";
  options.calibration_path = dir + "/calibration.json";
  auto sim = service::SimService::Create(options, {});
  EXPECT_TRUE(sim.ok()) << sim.error();
  (*sim)->RunFor(1.0);
  return std::move(sim).value();
}

TEST(Api, BadBodiesAre400AndChangeNothing) {
  auto sim = MakeSim("api");
  OperatorAccess access(kKey, {});
  Api api(sim->Service(), {}, access);
  auto error_of = [](const ApiResponse& r) { return json::parse(r.body).value("error", ""); };
  const std::string before = api.StateJson();
  struct Case {
    const char* method;
    const char* path;
    const char* body;
    const char* error;
  };
  const Case cases[] = {
      {"POST", "/api/goal", "{", "not JSON"},
      {"POST", "/api/goal", "[1, 2]", "JSON object"},
      {"POST", "/api/goal", R"({"x": 30})", "y: missing"},
      {"POST", "/api/goal", R"({"x": "far", "y": 1})", "x: must be a number"},
      {"POST", "/api/goal", R"({"x": 1e6, "y": 2})", "outside the floor map"},
      {"POST", "/api/goal", R"({"x": 3, "y": 50})", "obstacle"},
      {"POST", "/api/goal", R"({"x": 33, "y": 29, "yaw": "north"})", "yaw: must be a number"},
      {"POST", "/api/calibration", R"({"method": "spin"})", "unknown"},
      {"POST", "/api/calibration", R"({})", "method: missing"},
      {"POST", "/api/alignment", R"({"x": 1, "y": 2})", "yaw: missing"},
      {"POST", "/api/alignment", R"({"x": -50, "y": 2, "yaw": 0})", "outside the floor map"},
  };
  for (const Case& c : cases) {
    const ApiResponse r = api.Handle(Req(c.method, c.path, c.body));
    EXPECT_EQ(r.status, 400) << c.path << " " << c.body;
    EXPECT_NE(error_of(r).find(c.error), std::string::npos) << c.body << ": " << error_of(r);
  }
  sim->RunFor(0.2);
  const json after = json::parse(api.StateJson());
  EXPECT_EQ(after["navigation"]["state"], "idle");
  EXPECT_EQ(after["calibration"]["state"], "none");
  EXPECT_EQ(after["alignment"]["aligned"], false);
  // Valid bodies the service refuses in its state: 409 with its reason.
  const ApiResponse goal = api.Handle(Req("POST", "/api/goal", R"({"x": 33, "y": 29})"));
  EXPECT_EQ(goal.status, 409);
  EXPECT_NE(error_of(goal).find("not calibrated"), std::string::npos);
  EXPECT_EQ(api.Handle(Req("DELETE", "/api/calibration", "")).status, 409);
  EXPECT_EQ(api.Handle(Req("POST", "/api/pair", "")).status, 409) << "no bridge in this test";
  EXPECT_EQ(api.Handle(Req("GET", "/api/nothing", "")).status, 404);
  EXPECT_EQ(api.Handle(Req("POST", "/api/state", "")).status, 405);
  EXPECT_EQ(api.Handle(Req("POST", "/api/stop", "")).status, 200);
  // The map and its image.
  const json map = json::parse(api.Handle(Req("GET", "/api/map", "")).body);
  EXPECT_EQ(map["width"], sim->Service().Map().width);
  const ApiResponse png = api.Handle(Req("GET", "/api/map.png", ""));
  EXPECT_EQ(png.content_type, "image/png");
  EXPECT_EQ(png.body.substr(1, 3), "PNG");
  EXPECT_GT(json::parse(api.Handle(Req("GET", "/api/render", "")).body)["points"].size(), 100u);
}

class HttpServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = holonav::testing::FreshTestDir("root");
    std::filesystem::create_directories(root_ + "/web/sub");
    std::ofstream(root_ + "/web/index.html") << "<!doctype html><title>t</title>";
    std::ofstream(root_ + "/web/app.js") << "'use strict';";
    std::ofstream(root_ + "/secret.txt") << "outside the web root";
    std::filesystem::create_symlink(root_ + "/secret.txt", root_ + "/web/link.txt");
    sim_ = MakeSim("server");
    access_ = std::make_unique<OperatorAccess>(kKey, OperatorAccessOptions{});
    api_ = std::make_unique<Api>(sim_->Service(), ApiContext{}, *access_);
    HttpServerOptions options;
    options.address = "127.0.0.1";
    options.port = 0;
    options.web_root = root_ + "/web";
    Configure(options);
    server_ = std::make_unique<HttpServer>(io_, options, *api_);
    ASSERT_TRUE(server_->Start().ok);
    thread_ = std::thread([this] { io_.run(); });
  }
  virtual void Configure(HttpServerOptions&) {}
  void TearDown() override {
    boost::asio::post(io_, [this] { server_->Stop(); });
    thread_.join();
  }
  /// One request over a fresh connection; `raw` sends bytes as they are.
  bhttp::response<bhttp::string_body> Request(bhttp::verb verb, const std::string& target,
                                              const std::string& body = "",
                                              const std::string& origin = "",
                                              const std::string& type = "application/json",
                                              const std::string& authorization = kBearer,
                                              const std::string& cookie = "") {
    boost::asio::io_context io;
    beast::tcp_stream stream(io);
    stream.connect(tcp::endpoint(boost::asio::ip::make_address("127.0.0.1"), server_->Port()));
    bhttp::request<bhttp::string_body> req(verb, target, 11);
    req.set(bhttp::field::host, "127.0.0.1:" + std::to_string(server_->Port()));
    if (!origin.empty()) req.set(bhttp::field::origin, origin);
    if (!type.empty()) req.set(bhttp::field::content_type, type);
    if (!authorization.empty()) req.set(bhttp::field::authorization, authorization);
    if (!cookie.empty()) req.set(bhttp::field::cookie, cookie);
    req.body() = body;
    req.prepare_payload();
    bhttp::write(stream, req);
    beast::flat_buffer buffer;
    bhttp::response<bhttp::string_body> res;
    bhttp::read(stream, buffer, res);
    return res;
  }
  std::string Raw(const std::string& bytes) {
    boost::asio::io_context io;
    tcp::socket socket(io);
    socket.connect(tcp::endpoint(boost::asio::ip::make_address("127.0.0.1"), server_->Port()));
    boost::asio::write(socket, boost::asio::buffer(bytes));
    std::string reply;
    beast::error_code ec;
    char chunk[4096];
    while (!ec) {
      const std::size_t n = socket.read_some(boost::asio::buffer(chunk), ec);
      reply.append(chunk, n);
    }
    return reply;
  }
  std::string Own() const { return "http://127.0.0.1:" + std::to_string(server_->Port()); }
  /// A TCP connection to the server from the loopback address `local` (loopback_client.h).
  tcp::socket From(boost::asio::io_context& io, const std::string& local) {
    return holonav::testing::ConnectFrom(io, local, server_->Port());
  }
  static bool ClosedByServer(boost::asio::io_context& io, tcp::socket& socket) {
    return holonav::testing::ClosedByServer(io, socket);
  }
  /// StopFrom(local) until it is answered 200 (connections closed by clients free their slots
  /// once the server has seen them close; one refused at accept is closed, and asked again).
  bool StopFromAsSoonAsAdmitted(const std::string& local) {
    for (int tries = 0; tries < 6000; ++tries) {
      try {
        if (StopFrom(local) == 200) return true;
      } catch (const boost::system::system_error&) {
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      }
    }
    return false;
  }
  /// POST /api/stop from `local`, with nothing but the request line and Host: its status.
  int StopFrom(const std::string& local) {
    boost::asio::io_context io;
    beast::tcp_stream stream(From(io, local));
    bhttp::request<bhttp::string_body> req(bhttp::verb::post, "/api/stop", 11);
    req.set(bhttp::field::host, "127.0.0.1:" + std::to_string(server_->Port()));
    req.prepare_payload();
    bhttp::write(stream, req);
    beast::flat_buffer buffer;
    bhttp::response<bhttp::string_body> res;
    bhttp::read(stream, buffer, res);
    return res.result_int();
  }

  std::string root_;
  std::unique_ptr<service::SimService> sim_;
  std::unique_ptr<OperatorAccess> access_;
  std::unique_ptr<Api> api_;
  boost::asio::io_context io_;
  std::unique_ptr<HttpServer> server_;
  std::thread thread_;
};

TEST_F(HttpServerTest, StaticFilesFromTheWebRootOnlyWithTheirTypes) {
  auto index = Request(bhttp::verb::get, "/");
  EXPECT_EQ(index.result_int(), 200);
  EXPECT_EQ(index[bhttp::field::content_type], "text/html; charset=utf-8");
  EXPECT_EQ(Request(bhttp::verb::get, "/app.js")[bhttp::field::content_type],
            "text/javascript; charset=utf-8");
  for (const char* target : {"/../secret.txt", "/%2e%2e/secret.txt", "/sub/../../secret.txt",
                             "/link.txt", "/sub", "/sub/", "/missing.html"}) {
    const auto r = Request(bhttp::verb::get, target);
    EXPECT_EQ(r.result_int(), 404) << target;
    EXPECT_EQ(r.body().find("outside the web root"), std::string::npos) << target;
  }
  EXPECT_EQ(Request(bhttp::verb::get, "/%zz").result_int(), 400);
  EXPECT_EQ(Request(bhttp::verb::post, "/index.html", "{}", Own()).result_int(), 405);
}

TEST_F(HttpServerTest, StateChangesComeFromThePagesOwnOrigin) {
  const std::string goal = R"({"x": 33, "y": 29})";
  EXPECT_EQ(Request(bhttp::verb::post, "/api/goal", goal, "http://evil.example").result_int(), 403);
  EXPECT_EQ(Request(bhttp::verb::post, "/api/goal", goal, "", "text/plain").result_int(), 403)
      << "a cross-site form (no Origin, no JSON type) is refused";
  EXPECT_EQ(Request(bhttp::verb::post, "/api/goal", goal, Own()).result_int(), 409)
      << "accepted, and refused by the service (not calibrated)";
  EXPECT_EQ(Request(bhttp::verb::get, "/api/state", "", "http://evil.example").result_int(), 200)
      << "reading with the key is allowed";
  // Stop from anywhere, in any form, without a credential.
  EXPECT_EQ(Request(bhttp::verb::post, "/api/stop", "", "http://evil.example", "text/plain", "")
                .result_int(),
            200);
  EXPECT_EQ(Request(bhttp::verb::post, "/api/stop", "", "", "", "").result_int(), 200);
}

// Someone on the same Wi-Fi with curl: no key, a wrong key, a guessed cookie.
TEST_F(HttpServerTest, WithoutTheKeyEveryCallButStopIs401AndLeaksNothing) {
  struct Call {
    bhttp::verb verb;
    const char* target;
    const char* body;
  };
  const Call calls[] = {{bhttp::verb::get, "/api/state", ""},
                        {bhttp::verb::get, "/api/map", ""},
                        {bhttp::verb::get, "/api/map.png", ""},
                        {bhttp::verb::get, "/api/render", ""},
                        {bhttp::verb::get, "/api/obstacles", ""},
                        {bhttp::verb::post, "/api/pair", ""},
                        {bhttp::verb::post, "/api/calibration", R"({"method": "two-rotation"})"},
                        {bhttp::verb::delete_, "/api/calibration", ""},
                        {bhttp::verb::post, "/api/alignment", R"({"x": 40, "y": 45, "yaw": 0})"},
                        {bhttp::verb::post, "/api/goal", R"({"x": 33, "y": 29})"},
                        {bhttp::verb::post, "/api/login-link", ""},
                        {bhttp::verb::get, "/api/nothing", ""}};
  const std::string before = api_->StateJson();
  for (const Call& c : calls) {
    for (const std::string& cookie : {std::string(), std::string("holonav_session=") + kKey}) {
      const auto r = Request(c.verb, c.target, c.body, "", "application/json", "", cookie);
      EXPECT_EQ(r.result_int(), 401) << c.target << " cookie '" << cookie << "'";
      const json body = json::parse(r.body(), nullptr, false);
      ASSERT_TRUE(body.is_object()) << r.body();
      EXPECT_EQ(body.size(), 1u) << "only {\"error\": ...}: " << r.body();
      EXPECT_TRUE(body.contains("error"));
      EXPECT_EQ(r.body().find(kKey), std::string::npos);
    }
  }
  EXPECT_EQ(api_->StateJson(), before) << "nothing changed";
  // Wrong keys are counted: after 5 the address is refused unchecked, even with the right one.
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(Request(bhttp::verb::get, "/api/state", "", "", "", "Bearer 0000").result_int(), 401);
  }
  EXPECT_EQ(Request(bhttp::verb::get, "/api/state").result_int(), 429);
  EXPECT_EQ(Request(bhttp::verb::post, "/api/login", std::string(R"({"key": ")") + kKey + "\"}", "",
                    "application/json", "")
                .result_int(),
            429);
  EXPECT_EQ(Request(bhttp::verb::post, "/api/stop", "", "", "", "").result_int(), 200)
      << "Stop still works";
}

TEST_F(HttpServerTest, TheKeyLogsInABrowserWithAStrictHttpOnlyCookie) {
  const auto wrong =
      Request(bhttp::verb::post, "/api/login", R"({"key": "nope"})", Own(), "application/json", "");
  EXPECT_EQ(wrong.result_int(), 401);
  EXPECT_EQ(wrong.find(bhttp::field::set_cookie), wrong.end());
  const auto login =
      Request(bhttp::verb::post, "/api/login", std::string(R"({"key": ")") + kKey + "\"}", Own(),
              "application/json", "");
  ASSERT_EQ(login.result_int(), 200) << login.body();
  const std::string set_cookie(login[bhttp::field::set_cookie]);
  EXPECT_NE(set_cookie.find("HttpOnly"), std::string::npos) << set_cookie;
  EXPECT_NE(set_cookie.find("SameSite=Strict"), std::string::npos) << set_cookie;
  EXPECT_EQ(set_cookie.find(kKey), std::string::npos) << "the cookie is a session, not the key";
  const std::string cookie = set_cookie.substr(0, set_cookie.find(';'));
  EXPECT_EQ(Request(bhttp::verb::get, "/api/state", "", Own(), "", "", cookie).result_int(), 200);
  // A login link for another device: once, and only with a credential.
  const auto link =
      Request(bhttp::verb::post, "/api/login-link", "", Own(), "application/json", "", cookie);
  ASSERT_EQ(link.result_int(), 200) << link.body();
  const std::string url = json::parse(link.body())["url"];
  EXPECT_EQ(url.rfind(Own() + "/#login=", 0), 0u) << url;
  const std::string secret = url.substr(url.find('=') + 1);
  const std::string body = R"({"link": ")" + secret + "\"}";
  EXPECT_EQ(
      Request(bhttp::verb::post, "/api/login", body, Own(), "application/json", "").result_int(),
      200);
  EXPECT_EQ(
      Request(bhttp::verb::post, "/api/login", body, Own(), "application/json", "").result_int(),
      401)
      << "a login link works once";
  // Logging out ends the session.
  EXPECT_EQ(Request(bhttp::verb::post, "/api/logout", "", Own(), "application/json", "", cookie)
                .result_int(),
            200);
  EXPECT_EQ(Request(bhttp::verb::get, "/api/state", "", Own(), "", "", cookie).result_int(), 401);
}

TEST_F(HttpServerTest, OversizedAndMalformedRequestsAreAnsweredAndTheServerGoesOn) {
  const auto big = Request(bhttp::verb::post, "/api/goal", std::string(70000, ' '), Own());
  EXPECT_EQ(big.result_int(), 413);
  EXPECT_NE(Raw("NOT HTTP AT ALL\r\n\r\n").find("400"), std::string::npos);
  EXPECT_NE(Raw("GET / HTTP/1.1\r\nContent-Length: zebra\r\n\r\n").find("400"), std::string::npos);
  const auto bad = Request(bhttp::verb::post, "/api/goal", "{\"x\":", Own());
  EXPECT_EQ(bad.result_int(), 400);
  EXPECT_NE(json::parse(bad.body())["error"].get<std::string>().find("not JSON"),
            std::string::npos);
  EXPECT_EQ(Request(bhttp::verb::get, "/api/state").result_int(), 200) << "still serving";
}

// Someone on the Wi-Fi opens connections and sends nothing, or a request a byte at a time that
// never ends, or keeps a connection open after a reply: each is closed request_timeout_s after
// the server began to wait (before, they stayed open without end, a socket each), and Stop
// answers meanwhile.
class HttpServerDeadlineTest : public HttpServerTest {
 protected:
  void Configure(HttpServerOptions& options) override { options.request_timeout_s = 2.0; }
};

TEST_F(HttpServerDeadlineTest, SilentTricklingAndIdleConnectionsAreClosed) {
  boost::asio::io_context io;
  tcp::socket silent = From(io, "127.0.0.1");
  tcp::socket trickling = From(io, "127.0.0.1");
  boost::asio::write(trickling, boost::asio::buffer(std::string("GET / HTTP/1.1\r\nHost: x\r\n")));
  tcp::socket kept_alive = From(io, "127.0.0.1");  // one request, then nothing more
  boost::asio::write(kept_alive,
                     boost::asio::buffer(std::string(
                         "POST /api/stop HTTP/1.1\r\nHost: x\r\nContent-Length: 0\r\n\r\n")));
  EXPECT_EQ(StopFrom("127.0.0.2"), 200) << "meanwhile, Stop answers";
  EXPECT_TRUE(ClosedByServer(io, silent));
  EXPECT_TRUE(ClosedByServer(io, trickling));
  EXPECT_TRUE(ClosedByServer(io, kept_alive));  // after its 200
  EXPECT_EQ(StopFrom("127.0.0.1"), 200);
}

// One address may hold max_connections_per_address connections: a stranger's flood from one
// laptop leaves Stop (and the page) to everyone else, and theirs beyond the limit is closed at
// its accept.
class HttpServerPerAddressTest : public HttpServerTest {
 protected:
  void Configure(HttpServerOptions& options) override {
    options.request_timeout_s = 600.0;  // the strangers hold their sockets for the whole test
    options.max_connections_per_address = 3;
  }
};

TEST_F(HttpServerPerAddressTest, OneAddressCannotTakeEverySocket) {
  boost::asio::io_context io;
  std::vector<tcp::socket> strangers;
  for (int i = 0; i < 3; ++i) strangers.push_back(From(io, "127.0.0.1"));
  tcp::socket fourth = From(io, "127.0.0.1");  // accepted after the three (one queue, in order)
  EXPECT_TRUE(ClosedByServer(io, fourth)) << "a fourth from the same address";
  EXPECT_EQ(StopFrom("127.0.0.2"), 200) << "another address is served";
  strangers.clear();
  EXPECT_TRUE(StopFromAsSoonAsAdmitted("127.0.0.1"));
}

// And max_connections in all: a last guard for the process's file descriptors (then everyone
// waits, Stop too, until a connection closes: each is closed in request_timeout_s).
class HttpServerTotalTest : public HttpServerTest {
 protected:
  void Configure(HttpServerOptions& options) override {
    options.request_timeout_s = 600.0;
    options.max_connections = 3;
  }
};

TEST_F(HttpServerTotalTest, NoMoreThanMaxConnectionsAreHeld) {
  boost::asio::io_context io;
  std::vector<tcp::socket> held;
  for (const char* local : {"127.0.0.3", "127.0.0.4", "127.0.0.5"}) held.push_back(From(io, local));
  tcp::socket beyond = From(io, "127.0.0.6");
  EXPECT_TRUE(ClosedByServer(io, beyond)) << "beyond max_connections in all";
  held.clear();
  EXPECT_TRUE(StopFromAsSoonAsAdmitted("127.0.0.6"));
}

TEST_F(HttpServerTest, EventsStreamTheStateToThePageOnly) {
  namespace websocket = beast::websocket;
  boost::asio::io_context io;
  auto open = [&](const std::string& origin, beast::error_code& ec,
                  const std::string& authorization = kBearer) {
    auto ws = std::make_unique<websocket::stream<tcp::socket>>(io);
    ws->next_layer().connect(
        tcp::endpoint(boost::asio::ip::make_address("127.0.0.1"), server_->Port()));
    ws->set_option(
        websocket::stream_base::decorator([origin, authorization](websocket::request_type& req) {
          req.set(bhttp::field::origin, origin);
          if (!authorization.empty()) req.set(bhttp::field::authorization, authorization);
        }));
    ws->handshake("127.0.0.1:" + std::to_string(server_->Port()), "/api/events", ec);
    return ws;
  };
  beast::error_code ec;
  open("http://evil.example", ec);
  EXPECT_TRUE(ec) << "a foreign page may not watch the robot";
  open(Own(), ec, "");
  EXPECT_TRUE(ec) << "nor may anyone without the key";
  auto ws = open(Own(), ec);
  ASSERT_FALSE(ec) << ec.message();
  for (int i = 0; i < 3; ++i) {  // at once, then at 5 Hz
    beast::flat_buffer buffer;
    ws->read(buffer);
    const json state = json::parse(beast::buffers_to_string(buffer.data()));
    EXPECT_TRUE(state.contains("calibration"));
    EXPECT_TRUE(state.contains("navigation"));
  }
}

TEST(OperatorAccess, LoginLinksExpireAndSessionsAreBounded) {
  OperatorAccessOptions options;
  options.max_sessions = 3;
  OperatorAccess access(kKey, options);
  auto link = access.NewLoginLink(0.0);
  ASSERT_TRUE(link.ok());
  EXPECT_EQ(link->size(), 32u);
  EXPECT_EQ(access.RedeemLink("a", *link, 301.0).kind, AccessKind::kRefused) << "expired";
  std::vector<std::string> sessions;
  for (int i = 0; i < 5; ++i) sessions.push_back(access.Login("a", kKey, 400.0 + i).session);
  EXPECT_EQ(access.Sessions(), 3u);
  EXPECT_FALSE(access.Check("a", "", "holonav_session=" + sessions[0], 410.0).granted())
      << "the oldest was logged out";
  EXPECT_TRUE(access.Check("a", "", "x=1; holonav_session=" + sessions[4], 410.0).granted());
  EXPECT_FALSE(
      access.Check("a", "", "holonav_session=" + sessions[4], 400.0 + 13 * 3600.0).granted())
      << "sessions expire";
  EXPECT_EQ(access.Check("b", "Basic abc", "", 0.0).kind, AccessKind::kMissing);
}

}  // namespace
}  // namespace holonav::http
