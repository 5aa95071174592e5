#pragma once
// The rosbridge v2 websocket server for the companion app (Boost.Beast on Asio), one thread:
// everything runs on the io_context it is given.
//   - The upgrade request is read first: a browser's Origin that is not allowed is refused
//     (403), and a token in the URL (ws://robot:9090/?token=...) pairs the connection at once;
//     otherwise the client sends {"op": "auth", ...} (protocol/session.h).
//   - Text and binary frames are accepted; Beast reassembles fragmented messages (ROS# sends
//     JSON in binary frames split into 1024-byte continuation frames).
//   - Outgoing: one write in flight per connection, from a buffer nothing else touches; a
//     subscription's messages wait in its own queue of queue_length (session.h: a slow client
//     loses old messages, never memory); replies to the client's requests wait in a queue of
//     max_outgoing_queue.
//   - With a certificate and a private key (PEM files) every connection is TLS (wss://),
//     TLS 1.2 or newer; a plain ws:// client is then dropped at the handshake.
//   - Strangers hold no sockets: a connection not paired (token or pairing code) within
//     auth_timeout_s of its accept is closed, and one address may hold at most
//     max_connections_per_address connections (max_connections in all); a connection beyond
//     either is closed at its accept, before anything is read. (Without them, idle
//     connections from one laptop on the Wi-Fi stayed open without end: enough of them would
//     use up the process's file descriptors, the web page's and its Stop included.)
// Messages a session accepts are handed to `on_inbound` on the io_context's thread.

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/ssl/context.hpp>
#include <functional>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "common/result.h"
#include "protocol/pairing.h"
#include "protocol/session.h"

namespace holonav::bridge {

template <class NextLayer>
class BasicConnection;

struct ServerOptions {
  std::string address = "0.0.0.0";
  unsigned short port = 9090;                ///< rosbridge's; 0 picks a free port (tests)
  std::vector<std::string> allowed_origins;  ///< browser origins allowed; none: browsers refused
  std::size_t max_outgoing_queue = 256;      ///< replies (status, auth) waiting per connection
  std::string tls_certificate;  ///< PEM certificate chain: with tls_private_key, wss://
  std::string tls_private_key;  ///< PEM private key
  /// Seconds from a connection's accept to its pairing (TLS handshake, upgrade request and
  /// token or auth op all counted); then it is closed. 10 s: a companion app pairs in well
  /// under a second on a LAN, a person typing a pairing code types it before connecting.
  double auth_timeout_s = 10.0;
  /// Connections one client address may hold at once (a companion app holds one, a laptop
  /// with Foxglove and a viewer a few), and all addresses together.
  std::size_t max_connections_per_address = 8;
  std::size_t max_connections = 64;
};

class BridgeServer {
 public:
  using Clock = std::function<double()>;
  BridgeServer(boost::asio::io_context& io, const ServerOptions& options, Pairing& pairing,
               Clock clock, std::function<void(const Inbound&)> on_inbound);
  ~BridgeServer();

  /// Binds and listens; an error names the address (e.g. the port is in use).
  Status Start();
  unsigned short Port() const { return port_; }
  /// Offers a message on an outgoing topic to every subscribed connection (ROS 2 clients get it
  /// with ROS 2 stamps).
  void Broadcast(const std::string& topic, const nlohmann::json& msg);
  /// The same, and kept: every later subscriber gets it at once (a latched topic: /map).
  void Latch(const std::string& topic, const nlohmann::json& msg);
  /// The clock of the outgoing stamps, for /rosapi/get_time (before Start; default: wall).
  void SetRosTime(std::function<double()> ros_time) { ros_time_ = std::move(ros_time); }
  std::size_t Connections() const;
  /// The most messages waiting on any one connection (the io_context's thread; tests).
  std::size_t MaxPending() const;
  void Stop();

  class Connection;

 private:
  void Accept();
  /// Whether a just-accepted socket may stay: under max_connections, and its address under
  /// max_connections_per_address.
  bool Admit(const boost::asio::ip::tcp::socket& socket) const;
  friend class Connection;
  template <class NextLayer>
  friend class BasicConnection;
  std::unique_ptr<boost::asio::ssl::context> tls_;  ///< set when TLS is configured

  boost::asio::io_context& io_;
  ServerOptions options_;
  Pairing& pairing_;
  Clock clock_;
  std::function<void(const Inbound&)> on_inbound_;
  boost::asio::ip::tcp::acceptor acceptor_;
  unsigned short port_ = 0;
  std::set<std::shared_ptr<Connection>> connections_;
  std::map<std::string, nlohmann::json> latched_;
  std::function<double()> ros_time_;
  const void* device_owner_ = nullptr;
};

}  // namespace holonav::bridge
