#include "http/http_server.h"

#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <cctype>
#include <chrono>
#include <deque>
#include <filesystem>
#include <fstream>

#include "common/listen.h"

namespace holonav::http {

namespace beast = boost::beast;
namespace bhttp = beast::http;
namespace websocket = beast::websocket;
using tcp = boost::asio::ip::tcp;

std::string ContentType(const std::string& path) {
  const auto dot = path.rfind('.');
  const std::string ext = dot == std::string::npos ? "" : path.substr(dot + 1);
  if (ext == "html") return "text/html; charset=utf-8";
  if (ext == "js" || ext == "mjs") return "text/javascript; charset=utf-8";
  if (ext == "css") return "text/css; charset=utf-8";
  if (ext == "json") return "application/json";
  if (ext == "png") return "image/png";
  if (ext == "svg") return "image/svg+xml";
  if (ext == "ico") return "image/x-icon";
  if (ext == "txt") return "text/plain; charset=utf-8";
  return "application/octet-stream";
}

std::optional<std::string> DecodePath(const std::string& path) {
  std::string out;
  for (std::size_t i = 0; i < path.size(); ++i) {
    char c = path[i];
    if (c == '%') {
      if (i + 2 >= path.size() || !std::isxdigit(static_cast<unsigned char>(path[i + 1])) ||
          !std::isxdigit(static_cast<unsigned char>(path[i + 2])))
        return std::nullopt;
      c = static_cast<char>(std::stoi(path.substr(i + 1, 2), nullptr, 16));
      i += 2;
    }
    if (c == '\0') return std::nullopt;
    out.push_back(c);
  }
  return out;
}

namespace {

std::string RemoteAddress(const tcp::socket& socket) {
  beast::error_code ec;
  const auto endpoint = socket.remote_endpoint(ec);
  return ec ? "unknown" : endpoint.address().to_string();
}

}  // namespace

// ------------------------------------------------------------------------ connection limits

/// One open connection, counted against HttpServer's limits while it lives (it moves from a
/// Session to the EventClient the Session becomes).
class HttpServer::Slot {
 public:
  Slot(std::shared_ptr<OpenCounts> counts, std::string address)
      : counts_(std::move(counts)), address_(std::move(address)) {
    ++counts_->all;
    ++counts_->by_address[address_];
  }
  Slot(const Slot&) = delete;
  Slot& operator=(const Slot&) = delete;
  ~Slot() {
    --counts_->all;
    if (--counts_->by_address[address_] == 0) counts_->by_address.erase(address_);
  }

 private:
  std::shared_ptr<OpenCounts> counts_;
  std::string address_;
};

bool HttpServer::Admit(const std::string& address) const {
  if (open_->all >= options_.max_connections) return false;
  const auto it = open_->by_address.find(address);
  return it == open_->by_address.end() || it->second < options_.max_connections_per_address;
}

// ------------------------------------------------------------------------ /api/events

class HttpServer::EventClient : public std::enable_shared_from_this<EventClient> {
 public:
  EventClient(HttpServer& server, tcp::socket socket, std::unique_ptr<Slot> slot)
      : server_(server), ws_(std::move(socket)), slot_(std::move(slot)) {}

  void Start(bhttp::request<bhttp::string_body> request) {
    auto self = shared_from_this();
    ws_.async_accept(request, [self](beast::error_code ec) {
      if (ec) return self->Close();
      self->server_.events_.insert(self);
      self->Send(self->server_.api_.StateJson());
      self->Read();
    });
  }
  /// Queues a state; a slow client keeps only the newest two.
  void Send(std::string text) {
    queue_.push_back(std::move(text));
    while (queue_.size() > 2) queue_.pop_front();
    if (!writing_) Write();
  }
  void Close() {
    beast::error_code ignored;
    beast::get_lowest_layer(ws_).close(ignored);
    server_.events_.erase(shared_from_this());
  }

 private:
  void Read() {  // the page sends nothing; a read notices the close
    auto self = shared_from_this();
    ws_.async_read(buffer_, [self](beast::error_code ec, std::size_t) {
      if (ec) return self->Close();
      self->buffer_.consume(self->buffer_.size());
      self->Read();
    });
  }
  void Write() {
    if (queue_.empty()) {
      writing_ = false;
      return;
    }
    writing_ = true;
    auto self = shared_from_this();
    ws_.text(true);
    ws_.async_write(boost::asio::buffer(queue_.front()), [self](beast::error_code ec, std::size_t) {
      if (ec) return self->Close();
      self->queue_.pop_front();
      self->Write();
    });
  }

  HttpServer& server_;
  websocket::stream<tcp::socket> ws_;
  std::unique_ptr<Slot> slot_;
  beast::flat_buffer buffer_;
  std::deque<std::string> queue_;
  bool writing_ = false;
};

// ------------------------------------------------------------------------ HTTP session

class HttpServer::Session : public std::enable_shared_from_this<Session> {
 public:
  Session(HttpServer& server, tcp::socket socket, std::string address)
      : server_(server),
        socket_(std::move(socket)),
        address_(std::move(address)),
        slot_(std::make_unique<Slot>(server.open_, address_)),
        deadline_(socket_.get_executor()) {}

  void Start() { Read(); }

 private:
  /// The request being read, or the reply being written, has request_timeout_s from now; then
  /// the socket is closed (which ends the read or write with an error). The timer holds the
  /// session only weakly.
  void ArmDeadline() {
    deadline_.expires_after(std::chrono::duration_cast<std::chrono::steady_clock::duration>(
        std::chrono::duration<double>(server_.options_.request_timeout_s)));
    deadline_.async_wait([weak = weak_from_this()](beast::error_code ec) {
      const auto self = weak.lock();
      if (ec || !self) return;  // re-armed, cancelled, or the session is gone
      self->Close();
    });
  }

  void Read() {
    ArmDeadline();
    parser_.emplace();
    parser_->body_limit(server_.options_.max_body_bytes);
    parser_->header_limit(16 * 1024);
    auto self = shared_from_this();
    bhttp::async_read(socket_, buffer_, *parser_, [self](beast::error_code ec, std::size_t) {
      if (!self->socket_.is_open()) return;  // closed meanwhile (the deadline)
      if (ec == bhttp::error::end_of_stream || ec == boost::asio::error::eof) return self->Close();
      if (ec == bhttp::error::body_limit)
        return self->Reply(413, "text/plain", "body too large\n", false);
      if (ec)
        return self->Reply(400, "text/plain", "malformed request: " + ec.message() + "\n", false);
      self->OnRequest(self->parser_->release());
    });
  }

  /// The request as the API sees it: credentials, the client's address, the Host.
  ApiRequest ToApiRequest(const bhttp::request<bhttp::string_body>& request) const {
    ApiRequest r;
    r.method = std::string(request.method_string());
    r.target = std::string(request.target());
    r.body = request.body();
    const auto host = request.find(bhttp::field::host);
    r.host_with_port = host == request.end() ? "127.0.0.1" : std::string(host->value());
    r.host = r.host_with_port;
    if (r.host.empty() || r.host[0] != '[') r.host = r.host.substr(0, r.host.rfind(':'));
    r.address = address_;
    if (const auto a = request.find(bhttp::field::authorization); a != request.end())
      r.authorization = std::string(a->value());
    if (const auto c = request.find(bhttp::field::cookie); c != request.end())
      r.cookie = std::string(c->value());
    return r;
  }

  void OnRequest(bhttp::request<bhttp::string_body> request) {
    keep_alive_ = request.keep_alive();
    version_ = request.version();
    const std::string target(request.target());
    const std::string method(request.method_string());
    const std::string path = target.substr(0, target.find('?'));
    const auto host = request.find(bhttp::field::host);
    const auto origin = request.find(bhttp::field::origin);
    const std::string own_origin =
        host == request.end() ? "" : "http://" + std::string(host->value());
    const bool foreign_origin =
        origin != request.end() && std::string(origin->value()) != own_origin;

    if (websocket::is_upgrade(request)) {
      if (path != "/api/events") return Reply(404, "text/plain", "no websocket here\n", false);
      if (foreign_origin) return Reply(403, "text/plain", "foreign origin\n", false);
      const AccessVerdict verdict = server_.api_.Authorise(ToApiRequest(request));
      if (!verdict.granted()) {
        return Reply(verdict.kind == AccessKind::kRateLimited ? 429 : 401, "application/json",
                     "{\"error\": \"log in with the operator key first\"}", false);
      }
      deadline_.cancel();  // the operator's live view: not timed
      std::make_shared<EventClient>(server_, std::move(socket_), std::move(slot_))
          ->Start(std::move(request));
      return;
    }
    // A cross-site form may not change anything, except stop the robot (anyone may).
    if ((method == "POST" || method == "DELETE" || method == "PUT" || method == "PATCH") &&
        path != "/api/stop") {
      const auto type = request.find(bhttp::field::content_type);
      const bool json_body =
          type != request.end() && std::string(type->value()).rfind("application/json", 0) == 0;
      if (foreign_origin || (origin == request.end() && !json_body)) {
        return Reply(403, "application/json",
                     "{\"error\": \"state-changing requests come from the page's own origin, or "
                     "say Content-Type: application/json\"}",
                     keep_alive_);
      }
    }
    if (path.rfind("/api/", 0) == 0) {
      const ApiResponse r = server_.api_.Handle(ToApiRequest(request));
      return Reply(r.status, r.content_type, r.body, keep_alive_, r.headers);
    }
    if (method != "GET" && method != "HEAD") {
      return Reply(405, "text/plain", "static files take GET\n", keep_alive_);
    }
    ServeFile(path, method == "HEAD");
  }

  void ServeFile(const std::string& path, bool head_only) {
    auto decoded = DecodePath(path);
    if (!decoded || decoded->empty() || (*decoded)[0] != '/')
      return Reply(400, "text/plain", "bad path\n", keep_alive_);
    const std::string relative = *decoded == "/" ? "index.html" : decoded->substr(1);
    namespace fs = std::filesystem;
    std::error_code ec;
    const fs::path full = fs::weakly_canonical(fs::path(server_.canonical_root_) / relative, ec);
    const std::string full_string = full.string();
    const bool inside = !ec && full_string.rfind(server_.canonical_root_ + "/", 0) == 0;
    if (!inside || !fs::is_regular_file(full, ec))
      return Reply(404, "text/plain", "not found\n", keep_alive_);
    std::ifstream in(full, std::ios::binary);
    std::string body((std::istreambuf_iterator<char>(in)), {});
    Reply(200, ContentType(full_string), head_only ? std::string() : std::move(body), keep_alive_);
  }

  void Reply(int status, const std::string& type, std::string body, bool keep_alive,
             const std::vector<std::pair<std::string, std::string>>& headers = {}) {
    auto response = std::make_shared<bhttp::response<bhttp::string_body>>(
        static_cast<bhttp::status>(status), version_ ? version_ : 11);
    response->set(bhttp::field::server, "holonav");
    response->set(bhttp::field::content_type, type);
    response->set(bhttp::field::cache_control, "no-cache");
    response->set("X-Content-Type-Options", "nosniff");
    response->set("X-Frame-Options", "DENY");
    response->set("Referrer-Policy", "no-referrer");  // the #key never leaves in a Referer
    for (const auto& [name, value] : headers) response->insert(name, value);
    response->keep_alive(keep_alive);
    response->body() = std::move(body);
    response->prepare_payload();
    ArmDeadline();
    auto self = shared_from_this();
    bhttp::async_write(socket_, *response, [self, response](beast::error_code ec, std::size_t) {
      if (ec || !response->keep_alive()) return self->Close();
      self->Read();
    });
  }

  void Close() {
    deadline_.cancel();
    beast::error_code ignored;
    socket_.shutdown(tcp::socket::shutdown_send, ignored);
    socket_.close(ignored);
  }

  HttpServer& server_;
  tcp::socket socket_;
  beast::flat_buffer buffer_;
  std::optional<bhttp::request_parser<bhttp::string_body>> parser_;
  std::string address_;
  std::unique_ptr<Slot> slot_;          ///< this connection, counted (moves to its EventClient)
  boost::asio::steady_timer deadline_;  ///< HttpServerOptions::request_timeout_s
  bool keep_alive_ = false;
  unsigned version_ = 11;
};

// ------------------------------------------------------------------------------ server

HttpServer::HttpServer(boost::asio::io_context& io, const HttpServerOptions& options, Api& api)
    : io_(io), options_(options), api_(api), acceptor_(io), timer_(io) {}

HttpServer::~HttpServer() = default;

Status HttpServer::Start() {
  std::error_code fs_error;
  const auto root = std::filesystem::canonical(options_.web_root, fs_error);
  if (fs_error || !std::filesystem::is_directory(root))
    return Status::Failure("http: the web root " + options_.web_root + " is not a folder");
  canonical_root_ = root.string();
  auto port = common::Listen(acceptor_, options_.address, options_.port, "http");
  if (!port) return Status::Failure(port.error());
  port_ = *port;
  Accept();
  Tick();
  return Status::Ok();
}

void HttpServer::Accept() {
  acceptor_.async_accept([this](beast::error_code ec, tcp::socket socket) {
    if (ec) return;  // stopped
    std::string address = RemoteAddress(socket);
    if (!Admit(address)) {
      beast::error_code ignored;
      socket.close(ignored);  // too many at once: nothing read, nothing answered
      return Accept();
    }
    std::make_shared<Session>(*this, std::move(socket), std::move(address))->Start();
    Accept();
  });
}

void HttpServer::Tick() {
  if (stopped_) return;
  timer_.expires_after(std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(options_.events_period_s)));
  timer_.async_wait([this](beast::error_code ec) {
    if (ec) return;
    PushState();
    Tick();
  });
}

void HttpServer::PushState() {
  if (events_.empty()) return;
  const std::string state = api_.StateJson();
  for (const auto& c : std::vector<std::shared_ptr<EventClient>>(events_.begin(), events_.end()))
    c->Send(state);
}

void HttpServer::Stop() {
  stopped_ = true;
  beast::error_code ignored;
  acceptor_.close(ignored);
  timer_.cancel();
  for (const auto& c : std::vector<std::shared_ptr<EventClient>>(events_.begin(), events_.end()))
    c->Close();
}

}  // namespace holonav::http
