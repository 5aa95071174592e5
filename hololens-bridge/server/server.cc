#include "server/server.h"

#include <algorithm>
#include <boost/asio/ssl.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/strand.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/ssl.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <deque>
#include <optional>

#include "common/listen.h"

namespace holonav::bridge {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = boost::asio::ip::tcp;

namespace {

/// The value of `key` in a URL's query string ("/?token=abc&x=1" -> "abc").
std::string QueryValue(const std::string& target, const std::string& key) {
  const auto q = target.find('?');
  if (q == std::string::npos) return "";
  std::size_t pos = q + 1;
  while (pos < target.size()) {
    const auto amp = target.find('&', pos);
    const std::string pair =
        target.substr(pos, amp == std::string::npos ? std::string::npos : amp - pos);
    const auto eq = pair.find('=');
    if (eq != std::string::npos && pair.substr(0, eq) == key) return pair.substr(eq + 1);
    if (amp == std::string::npos) break;
    pos = amp + 1;
  }
  return "";
}

}  // namespace

/// One client, over a plain socket (ws://) or TLS (wss://): everything else is the same.
class BridgeServer::Connection : public std::enable_shared_from_this<Connection> {
 public:
  virtual ~Connection() = default;
  virtual void Start() = 0;
  /// A publish message in both dialects (`ros2` may be empty when no client speaks ROS 2).
  virtual void Offer(const std::string& topic, const std::string& ros1,
                     const std::string& ros2) = 0;
  virtual bool Ros2() const = 0;
  virtual void Close() = 0;
  /// Messages waiting to be written (replies and subscriptions), not counting one in flight.
  virtual std::size_t Pending() const = 0;
  /// The client's IP address ("unknown" when the socket could not tell).
  virtual const std::string& Address() const = 0;
};

template <class NextLayer>
class BasicConnection : public BridgeServer::Connection {
 public:
  /// Plain: the accepted socket.
  BasicConnection(BridgeServer& server, tcp::socket socket)
      : server_(server),
        ws_(std::move(socket)),
        address_(RemoteAddress()),
        session_(MakeAccess(), false),
        pairing_deadline_(server.io_) {}
  /// TLS: the socket and the server's TLS context.
  BasicConnection(BridgeServer& server, tcp::socket socket, boost::asio::ssl::context& tls)
      : server_(server),
        ws_(std::move(socket), tls),
        address_(RemoteAddress()),
        session_(MakeAccess(), false),
        pairing_deadline_(server.io_) {}

  void Start() override {
    auto self = Self();
    // Not paired by auth_timeout_s: closed (the timer holds the connection only weakly).
    pairing_deadline_.expires_after(std::chrono::duration_cast<std::chrono::steady_clock::duration>(
        std::chrono::duration<double>(server_.options_.auth_timeout_s)));
    pairing_deadline_.async_wait(
        [weak = std::weak_ptr<BasicConnection>(self)](beast::error_code ec) {
          const auto connection = weak.lock();
          if (ec || !connection || connection->closed_ || connection->session_.Authorised()) return;
          connection->Close();
        });
    if constexpr (kTls) {
      ws_.next_layer().async_handshake(boost::asio::ssl::stream_base::server,
                                       [self](beast::error_code ec) {
                                         if (ec) return self->Close();  // not TLS, or refused
                                         self->ReadRequest();
                                       });
    } else {
      ReadRequest();
    }
  }

  void Offer(const std::string& topic, const std::string& ros1, const std::string& ros2) override {
    if (closed_) return;
    session_.OfferSerialised(topic, session_.Ros2() && !ros2.empty() ? ros2 : ros1,
                             server_.clock_());
    Pump();
  }
  bool Ros2() const override { return session_.Ros2(); }

  std::size_t Pending() const override { return replies_.size() + session_.Pending(); }
  const std::string& Address() const override { return address_; }

  void Close() override {
    if (closed_) return;
    closed_ = true;
    pairing_deadline_.cancel();
    beast::error_code ignored;
    beast::get_lowest_layer(ws_).close(ignored);
    if (server_.device_owner_ == &session_) server_.device_owner_ = nullptr;
    server_.connections_.erase(shared_from_this());
  }

 private:
  static constexpr bool kTls = !std::is_same_v<NextLayer, tcp::socket>;

  std::shared_ptr<BasicConnection> Self() {
    return std::static_pointer_cast<BasicConnection>(shared_from_this());
  }
  std::string RemoteAddress() {
    beast::error_code ec;
    const auto endpoint = beast::get_lowest_layer(ws_).remote_endpoint(ec);
    return ec ? "unknown" : endpoint.address().to_string();
  }
  void ReadRequest() {
    auto self = Self();
    http::async_read(ws_.next_layer(), buffer_, request_,
                     [self](beast::error_code ec, std::size_t) {
                       if (ec) return self->Close();
                       self->OnRequest();
                     });
  }

  Access MakeAccess() {
    Access access;
    access.check_token = [this](const std::string& token) {
      return server_.pairing_.CheckToken(address_, token, server_.clock_()) ==
             AccessVerdict::kGranted;
    };
    access.exchange_code = [this](const std::string& code) {
      return server_.pairing_.ExchangeCode(address_, code, server_.clock_());
    };
    access.claim_device = [this](const void* session) {
      if (server_.device_owner_ && server_.device_owner_ != session) return false;
      server_.device_owner_ = session;
      return true;
    };
    access.latched = [this](const std::string& topic) -> std::optional<nlohmann::json> {
      const auto it = server_.latched_.find(topic);
      if (it == server_.latched_.end()) return std::nullopt;
      return it->second;
    };
    access.ros_time = server_.ros_time_;
    return access;
  }

  void OnRequest() {
    const auto origin = request_.find(http::field::origin);
    if (origin != request_.end()) {
      const std::string value(origin->value());
      bool allowed = false;
      for (const std::string& o : server_.options_.allowed_origins) allowed |= o == value;
      if (!allowed) return Refuse(http::status::forbidden, "origin " + value + " is not allowed");
    }
    if (!websocket::is_upgrade(request_))
      return Refuse(http::status::bad_request, "a websocket upgrade is expected");
    const std::string token = QueryValue(std::string(request_.target()), "token");
    if (!token.empty()) {
      const AccessVerdict verdict = server_.pairing_.CheckToken(address_, token, server_.clock_());
      if (verdict == AccessVerdict::kRateLimited)
        return Refuse(http::status::too_many_requests, "too many attempts");
      if (verdict == AccessVerdict::kRefused)
        return Refuse(http::status::unauthorized, "wrong token");
      session_ = Session(MakeAccess(), true);
    }
    ws_.read_message_max(Session::MaxMessageBytes("/hololens/mesh") + 1024);
    auto self = Self();
    ws_.async_accept(request_, [self](beast::error_code ec) {
      if (ec) return self->Close();
      self->Read();
    });
  }

  void Refuse(http::status status, const std::string& why) {
    auto response = std::make_shared<http::response<http::string_body>>(status, request_.version());
    response->set(http::field::content_type, "text/plain");
    response->body() = why + "\n";
    response->prepare_payload();
    auto self = Self();
    http::async_write(ws_.next_layer(), *response,
                      [self, response](beast::error_code, std::size_t) { self->Close(); });
  }

  void Read() {
    auto self = Self();
    ws_.async_read(buffer_, [self](beast::error_code ec, std::size_t) {
      if (ec) return self->Close();  // closed, or a protocol violation Beast refused
      const double received =
          std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
              .count();
      const std::string text = beast::buffers_to_string(self->buffer_.data());
      self->buffer_.consume(self->buffer_.size());
      self->QueueReplies(self->session_.Handle(text, self->server_.clock_()));
      for (Inbound& in : self->session_.TakeInbound()) {
        in.frame_received_s = received;
        if (self->server_.on_inbound_) self->server_.on_inbound_(in);
      }
      self->Read();
    });
  }

  /// Replies to the client's own requests (status, auth): bounded, the oldest dropped.
  void QueueReplies(std::vector<std::string> messages) {
    for (auto& m : messages) replies_.push_back(std::move(m));
    while (replies_.size() > server_.options_.max_outgoing_queue) replies_.pop_front();
    Pump();
  }

  /// Starts the next write when none is in flight: replies first, then the session's oldest
  /// waiting publish message. The message being written lives in in_flight_, which nothing
  /// else touches until its write completes (a queue that drops old messages can never free
  /// the buffer Beast is writing from).
  void Pump() {
    if (writing_ || closed_) return;
    std::optional<std::string> next;
    if (!replies_.empty()) {
      next = std::move(replies_.front());
      replies_.pop_front();
    } else {
      next = session_.TakeNext();
    }
    if (!next) return;
    in_flight_ = std::move(*next);
    writing_ = true;
    auto self = Self();
    ws_.text(true);
    ws_.async_write(boost::asio::buffer(in_flight_), [self](beast::error_code ec, std::size_t) {
      self->writing_ = false;
      if (ec) return self->Close();
      self->Pump();
    });
  }

  BridgeServer& server_;
  websocket::stream<NextLayer> ws_;
  std::string address_;
  Session session_;
  beast::flat_buffer buffer_;
  http::request<http::string_body> request_;
  std::deque<std::string> replies_;
  std::string in_flight_;  ///< the message being written (see Pump)
  bool writing_ = false;
  bool closed_ = false;
  boost::asio::steady_timer pairing_deadline_;  ///< ServerOptions::auth_timeout_s
};

BridgeServer::BridgeServer(boost::asio::io_context& io, const ServerOptions& options,
                           Pairing& pairing, Clock clock,
                           std::function<void(const Inbound&)> on_inbound)
    : io_(io),
      options_(options),
      pairing_(pairing),
      clock_(std::move(clock)),
      on_inbound_(std::move(on_inbound)),
      acceptor_(io) {}

BridgeServer::~BridgeServer() { Stop(); }

Status BridgeServer::Start() {
  beast::error_code ec;
  if (!options_.tls_certificate.empty() || !options_.tls_private_key.empty()) {
    if (options_.tls_certificate.empty() || options_.tls_private_key.empty())
      return Status::Failure("bridge: TLS needs both a certificate and a private key");
    tls_ = std::make_unique<boost::asio::ssl::context>(boost::asio::ssl::context::tls_server);
    tls_->set_options(boost::asio::ssl::context::default_workarounds |
                      boost::asio::ssl::context::no_sslv2 | boost::asio::ssl::context::no_sslv3 |
                      boost::asio::ssl::context::no_tlsv1 | boost::asio::ssl::context::no_tlsv1_1);
    tls_->use_certificate_chain_file(options_.tls_certificate, ec);
    if (ec) {
      return Status::Failure("bridge: TLS certificate " + options_.tls_certificate + ": " +
                             ec.message());
    }
    tls_->use_private_key_file(options_.tls_private_key, boost::asio::ssl::context::pem, ec);
    if (ec) {
      return Status::Failure("bridge: TLS private key " + options_.tls_private_key + ": " +
                             ec.message());
    }
  }
  auto port = common::Listen(acceptor_, options_.address, options_.port, "bridge");
  if (!port) return Status::Failure(port.error());
  port_ = *port;
  Accept();
  return Status::Ok();
}

void BridgeServer::Accept() {
  acceptor_.async_accept([this](beast::error_code ec, tcp::socket socket) {
    if (ec) return;  // stopped
    if (!Admit(socket)) {
      beast::error_code ignored;
      socket.close(ignored);  // too many at once: nothing read, nothing answered
      return Accept();
    }
    std::shared_ptr<Connection> connection;
    if (tls_) {
      connection = std::make_shared<BasicConnection<beast::ssl_stream<tcp::socket>>>(
          *this, std::move(socket), *tls_);
    } else {
      connection = std::make_shared<BasicConnection<tcp::socket>>(*this, std::move(socket));
    }
    connections_.insert(connection);
    connection->Start();
    Accept();
  });
}

bool BridgeServer::Admit(const tcp::socket& socket) const {
  if (connections_.size() >= options_.max_connections) return false;
  beast::error_code ec;
  const auto endpoint = socket.remote_endpoint(ec);
  const std::string address = ec ? "unknown" : endpoint.address().to_string();
  std::size_t from_address = 0;
  for (const auto& c : connections_) from_address += c->Address() == address;
  return from_address < options_.max_connections_per_address;
}

void BridgeServer::Broadcast(const std::string& topic, const nlohmann::json& msg) {
  if (connections_.empty()) return;
  // Serialised once per dialect in use.
  const std::string ros1 = Session::PublishMessage(topic, msg);
  bool any_ros2 = false;
  for (const auto& c : connections_) any_ros2 |= c->Ros2();
  const std::string ros2 = any_ros2 ? Session::PublishMessage(topic, ToRos2Stamps(msg)) : "";
  for (const auto& c :
       std::vector<std::shared_ptr<Connection>>(connections_.begin(), connections_.end())) {
    c->Offer(topic, ros1, ros2);
  }
}

void BridgeServer::Latch(const std::string& topic, const nlohmann::json& msg) {
  latched_[topic] = msg;
  Broadcast(topic, msg);
}

std::size_t BridgeServer::Connections() const { return connections_.size(); }

std::size_t BridgeServer::MaxPending() const {
  std::size_t most = 0;
  for (const auto& c : connections_) most = std::max(most, c->Pending());
  return most;
}

void BridgeServer::Stop() {
  beast::error_code ignored;
  acceptor_.close(ignored);
  for (const auto& c :
       std::vector<std::shared_ptr<Connection>>(connections_.begin(), connections_.end()))
    c->Close();
}

}  // namespace holonav::bridge
