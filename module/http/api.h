#pragma once
// The web page's JSON API (docs/api.md), as plain request -> response over the service: the
// HTTP server (http_server.h) does the sockets, this does the meaning. Bodies are validated
// before anything changes: a malformed body, an unknown method, a goal outside the map or in an
// obstacle -> 400 {"error": ...}; the service refusing in its state -> 409 {"error": ...}.
//   GET    /api/state        the service's status (status_json.h)
//   GET    /api/map          the floor map's metadata; GET /api/map.png its image
//   GET    /api/render       the HoloLens mesh's walls, top-down, world frame (alignment overlay)
//   POST   /api/pair         a new pairing code and the companion app's connection URL
//   POST   /api/calibration  {"method": "two-rotation" | "horizontal"}
//   DELETE /api/calibration  cancel
//   POST   /api/alignment    {"x", "y", "yaw"}: the robot's pose on the map, as a guess
//   POST   /api/goal         {"x", "y", "yaw"?}: yaw defaults to the direction from the robot
//   POST   /api/stop

#include <nlohmann/json.hpp>
#include <string>

#include "service/holonav_service.h"

namespace holonav::http {

struct ApiResponse {
  int status = 200;
  std::string content_type = "application/json";
  std::string body;
};

/// What the API needs besides the service: how the companion app reaches the bridge.
struct ApiContext {
  unsigned short bridge_port = 9090;
  bool bridge_tls = false;  ///< wss:// instead of ws://
  std::string token;        ///< the companion app's access token (in the pairing QR code)
};

class Api {
 public:
  Api(service::HoloNavService& service, ApiContext context);
  /// One request; `target` is the path with its query, `host` the robot's name as the client
  /// reached it (the Host header without the port: the companion app's URL uses it). Never
  /// throws.
  ApiResponse Handle(const std::string& method, const std::string& target, const std::string& body,
                     const std::string& host = "127.0.0.1");
  /// The status as /api/events sends it.
  std::string StateJson() const;

 private:
  ApiResponse Route(const std::string& method, const std::string& path, const std::string& body,
                    const std::string& host);
  service::HoloNavService& service_;
  ApiContext context_;
  std::string map_png_;  ///< encoded once
};

}  // namespace holonav::http
