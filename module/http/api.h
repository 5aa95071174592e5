#pragma once
// The web page's JSON API (docs/api.md), as plain request -> response over the service: the
// HTTP server (http_server.h) does the sockets, this does the meaning. Bodies are validated
// before anything changes: a malformed body, an unknown method, a goal outside the map or in an
// obstacle -> 400 {"error": ...}; the service refusing in its state -> 409 {"error": ...}.
// Every request but POST /api/stop and POST /api/login needs the operator's credential
// (operator_access.h): without it 401 {"error": ...} (429 when the address is rate-limited) and
// nothing changes or is read.
//   POST   /api/login        {"key": K} or {"link": L}: a session cookie (HttpOnly,
//                            SameSite=Strict); no credential needed
//   POST   /api/logout       ends the session
//   POST   /api/login-link   a one-time login link (5 minutes) and its QR code, for another device
//   GET    /api/state        the service's status (status_json.h)
//   GET    /api/map          the floor map's metadata; GET /api/map.png its image
//   GET    /api/render       the HoloLens mesh's walls, top-down, world frame (alignment overlay)
//   POST   /api/pair         a new pairing code and the companion app's connection URL
//   POST   /api/calibration  {"method": "two-rotation" | "horizontal"}
//   DELETE /api/calibration  cancel
//   POST   /api/alignment    {"x", "y", "yaw"}: the robot's pose on the map, as a guess
//   POST   /api/goal         {"x", "y", "yaw"?}: yaw defaults to the direction from the robot
//   POST   /api/stop         anyone, always: a stop button is never locked

#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "http/operator_access.h"
#include "service/holonav_service.h"

namespace holonav::http {

struct ApiRequest {
  std::string method = "GET";
  std::string target;  ///< the path with its query
  std::string body;
  /// The robot's name as the client reached it: the Host header without the port (the
  /// companion app's URL uses it).
  std::string host = "127.0.0.1";
  std::string host_with_port = "127.0.0.1";  ///< the Host header as sent (login links use it)
  std::string address = "127.0.0.1";         ///< the client's IP address (rate limits)
  std::string authorization;                 ///< the Authorization header, if any
  std::string cookie;                        ///< the Cookie header, if any
};

struct ApiResponse {
  int status = 200;
  std::string content_type = "application/json";
  std::string body;
  std::vector<std::pair<std::string, std::string>> headers;  ///< e.g. Set-Cookie
};

/// What the API needs besides the service: how the companion app reaches the bridge.
struct ApiContext {
  unsigned short bridge_port = 9090;
  bool bridge_tls = false;  ///< wss:// instead of ws://
  std::string token;        ///< the companion app's access token (in the pairing QR code)
  /// Where other devices reach the page ("http://192.168.1.20:8080"), for login links; empty:
  /// the Host the request came to.
  std::string public_base_url;
};

class Api {
 public:
  using Clock = std::function<double()>;
  /// `access` checks the operator's credential; `clock` (seconds, monotonic) times sessions,
  /// login links and rate limits (default: the steady clock). Both outlive the Api.
  Api(service::HoloNavService& service, ApiContext context, OperatorAccess& access,
      Clock clock = {});
  /// One request. Never throws.
  ApiResponse Handle(const ApiRequest& request);
  /// The credential check alone (the /api/events websocket's upgrade asks it).
  AccessVerdict Authorise(const ApiRequest& request);
  /// The status as /api/events sends it.
  std::string StateJson() const;

 private:
  ApiResponse Route(const ApiRequest& request, const std::string& path);
  ApiResponse Login(const ApiRequest& request);
  service::HoloNavService& service_;
  ApiContext context_;
  OperatorAccess& access_;
  Clock clock_;
  std::string map_png_;  ///< encoded once
};

}  // namespace holonav::http
