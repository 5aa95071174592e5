#pragma once
// The web page's HTTP server (Boost.Beast on Asio, on the io_context it is given):
//   - /api/... -> Api (api.h); /api/events upgrades to a websocket that receives the state
//     (GET /api/state's JSON) at once, on every change (PushState) and every events_period_s;
//   - anything else: a static file under web_root. Paths are percent-decoded, then refused
//     with 404 when they leave web_root (.., symlinks out of it) or name a folder (no listings);
//     "/" is index.html; content types by extension.
//   - Every /api/ request carries the operator's credential (the API checks it: api.h), and so
//     does the /api/events upgrade (401 without it), except POST /api/stop.
//   - State-changing requests (POST, DELETE) and /api/events come from the page's own origin
//     only: an Origin header must equal http://<Host>; without one (curl), a POST or DELETE
//     must say Content-Type: application/json, which a cross-site form cannot. POST /api/stop
//     is taken from anywhere.
//   - Bodies are limited to max_body_bytes (413); a malformed request gets 400 and the server
//     goes on.
//   - A connection holds a socket only while it is used: each request must arrive whole, and
//     its reply be taken, within request_timeout_s of when the server began to wait for it
//     (a kept-alive connection's wait for its next request included), or the connection is
//     closed; one address may hold max_connections_per_address connections at once
//     (max_connections in all), and one beyond is closed at its accept. /api/events clients
//     (the operator's, authenticated) are not timed. So a stranger's idle or trickling
//     connections cannot use up the process's file descriptors, and POST /api/stop always
//     finds a socket.

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/steady_timer.hpp>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>

#include "common/result.h"
#include "http/api.h"

namespace holonav::http {

struct HttpServerOptions {
  std::string address = "0.0.0.0";
  unsigned short port = 8080;  ///< 0 picks a free port (tests)
  std::string web_root = "web";
  std::size_t max_body_bytes = 64 * 1024;
  double events_period_s = 0.2;  ///< live state to /api/events clients (5 Hz)
  /// Seconds for a request to arrive whole (from the accept, or from the reply before it on a
  /// kept-alive connection) and for its reply to be written; then the connection is closed.
  double request_timeout_s = 10.0;
  /// Connections one client address may hold at once (a browser opens up to 6), and all.
  std::size_t max_connections_per_address = 16;
  std::size_t max_connections = 256;
};

class HttpServer {
 public:
  HttpServer(boost::asio::io_context& io, const HttpServerOptions& options, Api& api);
  ~HttpServer();
  /// Binds and listens; an error names the address (a port in use) or a missing web root.
  Status Start();
  unsigned short Port() const { return port_; }
  /// Sends the state to every /api/events client now (the io_context's thread).
  void PushState();
  void Stop();

  class Session;
  class EventClient;

 private:
  void Accept();
  void Tick();
  /// Whether a connection from `address` may be taken now (the limits above; EventClients
  /// are counted while they last, as their Sessions were).
  bool Admit(const std::string& address) const;
  /// Open connections, in all and per address: shared with each connection's Slot, which
  /// may outlive the server in an io_context's queue.
  struct OpenCounts {
    std::map<std::string, std::size_t> by_address;
    std::size_t all = 0;
  };
  class Slot;
  friend class Session;
  friend class EventClient;

  boost::asio::io_context& io_;
  HttpServerOptions options_;
  Api& api_;
  boost::asio::ip::tcp::acceptor acceptor_;
  boost::asio::steady_timer timer_;
  unsigned short port_ = 0;
  std::string canonical_root_;
  std::set<std::shared_ptr<EventClient>> events_;
  std::shared_ptr<OpenCounts> open_ = std::make_shared<OpenCounts>();
  bool stopped_ = false;
};

/// The content type for a file name's extension.
std::string ContentType(const std::string& path);
/// Percent-decodes a URL path; empty on a malformed escape or a NUL.
std::optional<std::string> DecodePath(const std::string& path);

}  // namespace holonav::http
