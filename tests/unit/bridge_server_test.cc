// The bridge over a real loopback websocket: pairing in the URL or by message, ROS#-style
// fragmented binary frames, the converted pose back to a subscriber, refusals, and strangers'
// connections (closed when they do not pair; a few per address).
#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <boost/asio/connect.hpp>
#include <boost/asio/ssl.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/ssl.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <future>
#include <mutex>
#include <thread>

#include "loopback_client.h"
#include "server/server.h"
#include "test_dir.h"

namespace holonav::bridge {
namespace {

namespace beast = boost::beast;
namespace websocket = beast::websocket;
using tcp = boost::asio::ip::tcp;
using nlohmann::json;

class BridgeServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string path = holonav::testing::FreshTestDir("pairing") + "/bridge-server-token";
    std::remove(path.c_str());
    pairing_.emplace(*Pairing::Open({path, 300.0, 5}));
    ServerOptions options;
    options.address = "127.0.0.1";
    options.port = 0;
    options.allowed_origins = {"http://127.0.0.1:8080"};
    // The crowds below all come from 127.0.0.1 (the limits' own tests set them lower).
    options.max_connections_per_address = options.max_connections = 512;
    Configure(options);
    server_ = std::make_unique<BridgeServer>(
        io_, options, *pairing_, [] { return Now(); },
        [this](const Inbound& in) {
          // What the service does with a device pose: publish it back, converted.
          if (in.kind == Inbound::Kind::kDevicePose)
            server_->Broadcast("/holonav/device_pose", PoseStampedToJson(in.pose));
        });
    ASSERT_TRUE(server_->Start().ok);
    thread_ = std::thread([this] { io_.run(); });
  }
  virtual void Configure(ServerOptions&) {}
  void TearDown() override {
    boost::asio::post(io_, [this] { server_->Stop(); });
    io_.stop();
    thread_.join();
  }
  static double Now() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
  }
  /// A connected client; the handshake's error is returned in `error`. From `local` (a
  /// loopback address, 127.0.0.x: each a client address of its own to the server) if given.
  std::unique_ptr<websocket::stream<tcp::socket>> Connect(const std::string& target,
                                                          beast::error_code& error,
                                                          const std::string& origin = "",
                                                          const std::string& local = "") {
    auto ws = std::make_unique<websocket::stream<tcp::socket>>(client_io_);
    if (local.empty()) {
      tcp::resolver resolver(client_io_);
      boost::asio::connect(ws->next_layer(),
                           resolver.resolve("127.0.0.1", std::to_string(server_->Port())));
    } else {
      ws->next_layer() = RawFrom(local);
    }
    ws->set_option(websocket::stream_base::decorator([origin](websocket::request_type& req) {
      if (!origin.empty()) req.set(beast::http::field::origin, origin);
    }));
    ws->handshake("127.0.0.1", target, error);
    return ws;
  }
  static std::string Pose(double secs, std::size_t padding = 0) {
    json j = {
        {"op", "publish"},
        {"topic", "/hololens/pose"},
        {"msg",
         {{"header", {{"stamp", {{"secs", secs}, {"nsecs", 0}}}, {"frame_id", "holonav_unity"}}},
          {"pose",
           {{"position", {{"x", 1}, {"y", 2}, {"z", 3}}},
            {"orientation", {{"x", 0}, {"y", 0}, {"z", 0}, {"w", 1}}}}}}}};
    if (padding) j["msg"]["padding"] = std::string(padding, 'p');  // extra keys are tolerated
    return j.dump();
  }
  /// A TCP connection to the server from the loopback address `local` that sends nothing.
  tcp::socket RawFrom(const std::string& local) {
    return holonav::testing::ConnectFrom(client_io_, local, server_->Port());
  }
  bool ClosedByServer(tcp::socket& socket) {
    return holonav::testing::ClosedByServer(client_io_, socket);
  }
  /// Waits until the server holds `n` connections (the server notices accepts and closes on
  /// its own thread); false after 60 s.
  bool WaitForConnections(std::size_t n);
  static json Read(websocket::stream<tcp::socket>& ws) {
    beast::flat_buffer buffer;
    ws.read(buffer);
    return json::parse(beast::buffers_to_string(buffer.data()));
  }

  boost::asio::io_context io_, client_io_;
  std::optional<Pairing> pairing_;
  std::unique_ptr<BridgeServer> server_;
  std::thread thread_;
  std::mutex mutex_;
  std::vector<PoseStamped> received_;  ///< device poses the server accepted
};

TEST_F(BridgeServerTest, RosSharpStyleBinaryFragmentsComeBackConverted) {
  beast::error_code ec;
  auto ws = Connect("/?token=" + pairing_->Token(), ec);
  ASSERT_FALSE(ec) << ec.message();
  ws->write(boost::asio::buffer(
      std::string(R"({"op":"subscribe","topic":"/holonav/device_pose","id":"s1"})")));
  ws->write(boost::asio::buffer(std::string(
      R"({"op":"advertise","topic":"/hololens/pose","type":"geometry_msgs/PoseStamped"})")));
  // ROS#: JSON in binary frames split into 1024-byte continuation frames.
  ws->binary(true);
  ws->auto_fragment(true);
  ws->write_buffer_bytes(1024);
  ws->write(boost::asio::buffer(Pose(100.5, 3000)));
  const json reply = Read(*ws);
  EXPECT_EQ(reply["op"], "publish");
  EXPECT_EQ(reply["topic"], "/holonav/device_pose");
  EXPECT_EQ(reply["msg"]["pose"]["position"]["x"], 3.0);  // Unity (1, 2, 3) -> REP-103 (3, -1, 2)
  EXPECT_EQ(reply["msg"]["pose"]["position"]["y"], -1.0);
  EXPECT_EQ(reply["msg"]["header"]["stamp"]["secs"], 100);
}

TEST_F(BridgeServerTest, UnpairedClientsAuthWithAMessageOrAreRefused) {
  beast::error_code ec;
  auto ws = Connect("/", ec);
  ASSERT_FALSE(ec) << ec.message();
  ws->write(boost::asio::buffer(Pose(1)));
  json reply = Read(*ws);
  EXPECT_EQ(reply["op"], "status");
  EXPECT_NE(reply["msg"].get<std::string>().find("not paired"), std::string::npos);
  const std::string code = *pairing_->NewCode(Now());
  ws->write(boost::asio::buffer(json{{"op", "auth"}, {"pairing_code", code}}.dump()));
  reply = Read(*ws);
  EXPECT_EQ(reply["token"], pairing_->Token());
  // Still connected and served.
  ws->write(boost::asio::buffer(std::string(R"({"op":"teleport"})")));
  reply = Read(*ws);
  EXPECT_EQ(reply["level"], "error");
}

/// Runs `f` on the server's thread and returns its result.
template <class F>
auto OnServer(boost::asio::io_context& io, F f) {
  std::promise<decltype(f())> result;
  boost::asio::post(io, [&] { result.set_value(f()); });
  return result.get_future().get();
}

bool BridgeServerTest::WaitForConnections(std::size_t n) {
  for (int tries = 0; tries < 6000; ++tries) {
    if (OnServer(io_, [&] { return server_->Connections(); }) == n) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

// Someone on the Wi-Fi opens connections and says nothing, or upgrades and never pairs: each
// is closed after auth_timeout_s (before, they stayed open without end, a socket each). A
// client that paired stays, idle or not.
class BridgeServerPairingDeadlineTest : public BridgeServerTest {
 protected:
  void Configure(ServerOptions& options) override { options.auth_timeout_s = 3.0; }
};

TEST_F(BridgeServerPairingDeadlineTest, AStrangerWhoDoesNotPairIsClosedAndAPairedClientStays) {
  beast::error_code ec;
  auto paired = Connect("/?token=" + pairing_->Token(), ec);
  ASSERT_FALSE(ec) << ec.message();
  auto upgraded = Connect("/", ec);  // upgraded, never sends auth
  ASSERT_FALSE(ec) << ec.message();
  tcp::socket silent = RawFrom("127.0.0.1");  // not even an upgrade request
  EXPECT_TRUE(ClosedByServer(silent));
  EXPECT_TRUE(ClosedByServer(upgraded->next_layer()));
  ASSERT_TRUE(WaitForConnections(1));
  paired->write(boost::asio::buffer(std::string(R"({"op":"ping"})")));
  EXPECT_EQ(Read(*paired)["level"], "error") << "the paired client is served still";
}

// One address may hold max_connections_per_address sockets, all addresses max_connections: a
// stranger's flood from one laptop leaves room for the companion app on another address, and
// theirs is closed at its accept.
class BridgeServerPerAddressTest : public BridgeServerTest {
 protected:
  void Configure(ServerOptions& options) override {
    options.auth_timeout_s = 600.0;  // the strangers hold their sockets for the whole test
    options.max_connections_per_address = 3;
    options.max_connections = 5;
  }
};

TEST_F(BridgeServerPerAddressTest, OneAddressCannotTakeEverySocket) {
  std::vector<tcp::socket> strangers;
  for (int i = 0; i < 3; ++i) strangers.push_back(RawFrom("127.0.0.1"));
  ASSERT_TRUE(WaitForConnections(3));
  tcp::socket fourth = RawFrom("127.0.0.1");
  EXPECT_TRUE(ClosedByServer(fourth)) << "a fourth from the same address";
  beast::error_code ec;
  Connect("/?token=" + pairing_->Token(), ec, "", "127.0.0.1");
  EXPECT_TRUE(ec) << "even with the token: that address has its three";
  auto app = Connect("/?token=" + pairing_->Token(), ec, "", "127.0.0.2");
  ASSERT_FALSE(ec) << "another address is served: " << ec.message();
  app->write(boost::asio::buffer(std::string(R"({"op":"ping"})")));
  EXPECT_EQ(Read(*app)["level"], "error");
  tcp::socket fifth = RawFrom("127.0.0.3");
  ASSERT_TRUE(WaitForConnections(5));
  tcp::socket sixth = RawFrom("127.0.0.4");
  EXPECT_TRUE(ClosedByServer(sixth)) << "beyond max_connections in all";
  strangers.clear();  // they leave: their address may connect again
  ASSERT_TRUE(WaitForConnections(2));
  Connect("/?token=" + pairing_->Token(), ec, "", "127.0.0.1");
  EXPECT_FALSE(ec) << ec.message();
}

// A subscriber that never reads, beside 20 that do: the server keeps at most its queue_length
// for it (the oldest dropped), never frees a message Beast is writing (the old Queue() did: a
// use-after-free under ASan), and the readers get every message's newest state.
TEST_F(BridgeServerTest, ASubscriberThatNeverReadsCostsItsQueueLengthAndNothingElse) {
  beast::error_code ec;
  auto stalled = Connect("/?token=" + pairing_->Token(), ec);
  ASSERT_FALSE(ec) << ec.message();
  stalled->write(boost::asio::buffer(
      std::string(R"({"op":"subscribe","topic":"/holonav/device_pose","queue_length":3})")));
  std::vector<std::unique_ptr<websocket::stream<tcp::socket>>> readers;
  for (int i = 0; i < 20; ++i) {
    readers.push_back(Connect("/?token=" + pairing_->Token(), ec));
    ASSERT_FALSE(ec) << ec.message();
    readers.back()->write(
        boost::asio::buffer(std::string(R"({"op":"subscribe","topic":"/holonav/device_pose"})")));
  }
  // Every subscription is in place once a reply to a later request came back on each.
  for (auto* ws : {stalled.get()}) {
    ws->write(boost::asio::buffer(std::string(R"({"op":"ping"})")));
    EXPECT_EQ(Read(*ws)["level"], "error");
  }
  for (auto& ws : readers) {
    ws->write(boost::asio::buffer(std::string(R"({"op":"ping"})")));
    EXPECT_EQ(Read(*ws)["level"], "error");
  }
  // 400 messages of 64 KiB: 25 MiB, far more than the stalled socket's kernel buffers hold.
  const std::string padding(64 * 1024, 'x');
  constexpr int kMessages = 400;
  std::atomic<int> next{0};
  std::vector<std::thread> threads;
  std::atomic<int> done_readers{0};
  for (auto& ws : readers) {
    threads.emplace_back([&, w = ws.get()] {
      for (;;) {
        const json m = Read(*w);
        if (m["msg"]["i"] == kMessages - 1) break;
      }
      ++done_readers;
    });
  }
  std::size_t most_pending = 0;
  for (int i = 0; i < kMessages; ++i) {
    most_pending = std::max(
        most_pending, OnServer(io_, [&] {
          server_->Broadcast("/holonav/device_pose", json{{"i", next++}, {"padding", padding}});
          return server_->MaxPending();
        }));
  }
  for (auto& t : threads) t.join();
  EXPECT_EQ(done_readers, 20) << "every reader got the last message";
  EXPECT_LE(most_pending, 3u) << "the stalled subscriber holds at most its queue_length";
  EXPECT_EQ(OnServer(io_, [&] { return server_->Connections(); }), 21u);
}

// A client that disconnects while a large message is being written to it, and 200 clients that
// connect and drop at once while messages are broadcast: the server stays up and serves a new
// client.
TEST_F(BridgeServerTest, ClientsDroppingMidWriteAndInCrowdsLeaveTheServerServing) {
  beast::error_code ec;
  {
    auto ws = Connect("/?token=" + pairing_->Token(), ec);
    ASSERT_FALSE(ec) << ec.message();
    ws->write(
        boost::asio::buffer(std::string(R"({"op":"subscribe","topic":"/holonav/device_pose"})")));
    ws->write(boost::asio::buffer(std::string(R"({"op":"ping"})")));
    Read(*ws);
    const std::string big(4 * 1024 * 1024, 'b');
    OnServer(io_, [&] {
      server_->Broadcast("/holonav/device_pose", json{{"i", 0}, {"padding", big}});
      return 0;
    });
    beast::get_lowest_layer(*ws).close();  // mid-write: 4 MiB do not fit the socket's buffers
  }
  std::vector<std::unique_ptr<tcp::socket>> crowd;
  for (int i = 0; i < 200; ++i) {
    auto ws = Connect("/?token=" + pairing_->Token(), ec);
    ASSERT_FALSE(ec) << i << ": " << ec.message();
    ws->write(
        boost::asio::buffer(std::string(R"({"op":"subscribe","topic":"/holonav/device_pose"})")));
    crowd.push_back(std::make_unique<tcp::socket>(std::move(ws->next_layer())));
  }
  for (int i = 0; i < 50; ++i) {
    OnServer(io_, [&] {
      server_->Broadcast("/holonav/device_pose",
                         json{{"i", i}, {"padding", std::string(8192, 'c')}});
      return 0;
    });
    if (i == 25) crowd.clear();  // all 200 drop at once, abruptly
  }
  // The server notices each close on its own; wait for it, not for a time.
  for (int tries = 0; OnServer(io_, [&] { return server_->Connections(); }) > 0; ++tries) {
    ASSERT_LT(tries, 6000) << "connections left: " << server_->Connections();
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  auto fresh = Connect("/?token=" + pairing_->Token(), ec);
  ASSERT_FALSE(ec) << ec.message();
  fresh->write(
      boost::asio::buffer(std::string(R"({"op":"subscribe","topic":"/holonav/device_pose"})")));
  fresh->write(boost::asio::buffer(Pose(5.0)));
  EXPECT_EQ(Read(*fresh)["msg"]["header"]["stamp"]["secs"], 5);
}

TEST_F(BridgeServerTest, WrongTokensAndForeignOriginsAreRefusedAndTheServerGoesOn) {
  beast::error_code ec;
  Connect("/?token=00000000000000000000000000000000", ec);
  EXPECT_TRUE(ec);  // 401
  Connect("/?token=" + pairing_->Token(), ec, "http://evil.example");
  EXPECT_TRUE(ec);  // 403
  auto good = Connect("/?token=" + pairing_->Token(), ec, "http://127.0.0.1:8080");
  EXPECT_FALSE(ec) << ec.message();
}

}  // namespace
}  // namespace holonav::bridge

#include "geometry/rigid_transform.h"

namespace holonav::bridge {
namespace {

TEST(UnityFrames, RosToUnityInvertsUnityToRos) {
  const Eigen::Vector3d p(0.3, -1.2, 2.5);
  EXPECT_LT((UnityToRos(RosToUnity(p)) - p).norm(), 1e-15);
  const Eigen::Quaterniond q = geometry::RotationOf(
      geometry::RotationZ(0.7) * geometry::RotationY(-0.4) * geometry::RotationX(1.1));
  EXPECT_LT(geometry::AngleBetween(UnityToRos(RosToUnity(q)), q), 1e-12);
}

}  // namespace
}  // namespace holonav::bridge

namespace holonav::bridge {
namespace {

// wss://: a certificate made for the test (openssl, self-signed for 127.0.0.1).
class BridgeServerTlsTest : public BridgeServerTest {
 protected:
  void SetUp() override {
    dir_ = holonav::testing::FreshTestDir("tls");
    const std::string command =
        "openssl req -x509 -newkey rsa:2048 -nodes -days 1 -subj /CN=127.0.0.1 -keyout " + dir_ +
        "/key.pem -out " + dir_ + "/cert.pem 2>/dev/null";
    ASSERT_EQ(std::system(command.c_str()), 0) << command;
    BridgeServerTest::SetUp();
  }
  void Configure(ServerOptions& options) override {
    options.tls_certificate = dir_ + "/cert.pem";
    options.tls_private_key = dir_ + "/key.pem";
  }
  std::string dir_;
};

TEST_F(BridgeServerTlsTest, WssCarriesTheProtocolAndPlainClientsAreDropped) {
  // A TLS client that trusts only the test's certificate.
  boost::asio::ssl::context tls(boost::asio::ssl::context::tls_client);
  tls.load_verify_file(dir_ + "/cert.pem");
  tls.set_verify_mode(boost::asio::ssl::verify_peer);
  websocket::stream<beast::ssl_stream<tcp::socket>> ws(client_io_, tls);
  tcp::resolver resolver(client_io_);
  boost::asio::connect(beast::get_lowest_layer(ws),
                       resolver.resolve("127.0.0.1", std::to_string(server_->Port())));
  ws.next_layer().handshake(boost::asio::ssl::stream_base::client);
  ws.handshake("127.0.0.1", "/?token=" + pairing_->Token());
  ws.write(
      boost::asio::buffer(std::string(R"({"op":"subscribe","topic":"/holonav/device_pose"})")));
  ws.write(boost::asio::buffer(Pose(7.0)));
  beast::flat_buffer buffer;
  ws.read(buffer);
  const json reply = json::parse(beast::buffers_to_string(buffer.data()));
  EXPECT_EQ(reply["topic"], "/holonav/device_pose");
  EXPECT_EQ(reply["msg"]["header"]["stamp"]["secs"], 7);

  // A plain ws:// client gets no upgrade, and the TLS client is still served.
  beast::error_code ec;
  auto plain = Connect("/?token=" + pairing_->Token(), ec);
  EXPECT_TRUE(ec) << "a plain client must not be upgraded on a wss:// server";
  ws.write(boost::asio::buffer(Pose(8.0)));
  buffer.clear();
  ws.read(buffer);
  EXPECT_EQ(json::parse(beast::buffers_to_string(buffer.data()))["msg"]["header"]["stamp"]["secs"],
            8);
}

TEST(BridgeServerTls, AMissingCertificateIsAClearError) {
  boost::asio::io_context io;
  auto pairing = Pairing::Open({holonav::testing::FreshTestDir() + "/bridge-tls-token", 300.0, 5});
  ASSERT_TRUE(pairing.ok());
  ServerOptions options;
  options.port = 0;
  options.tls_certificate = "/nonexistent/cert.pem";
  options.tls_private_key = "/nonexistent/key.pem";
  BridgeServer server(
      io, options, pairing.value(), [] { return 0.0; }, nullptr);
  const Status s = server.Start();
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.message.find("/nonexistent/cert.pem"), std::string::npos) << s.message;
}

}  // namespace
}  // namespace holonav::bridge
