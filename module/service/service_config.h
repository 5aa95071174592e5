#pragma once
// The `holonav` executable's configuration: one JSON file, every key optional but "map", each
// default documented in docs/config.md. Relative paths are relative to the config file's
// folder. An unknown key, a wrong type or an out-of-range value is an error naming the key, so a
// typo never silently falls back to a default.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/result.h"
#include "service/service_options.h"

namespace holonav::service {

struct BridgeConfig {
  std::string address = "0.0.0.0";
  int port = 9090;                           ///< rosbridge's
  std::vector<std::string> allowed_origins;  ///< browser origins besides the web page's own
  std::string tls_certificate;               ///< PEM; with tls_private_key: wss:// instead of ws://
  std::string tls_private_key;
  /// Strangers' sockets (bridge::ServerOptions): a connection not paired this long after its
  /// accept is closed; connections per client address, and in all.
  double auth_timeout_s = 10.0;
  int max_connections_per_address = 8;
  int max_connections = 64;
};

struct HttpConfig {
  std::string address = "0.0.0.0";
  int port = 8080;
  std::string web_root = "web";  ///< the page's static files
  /// Where other devices reach the page, for login links ("http://192.168.1.20:8080"); empty:
  /// the address a request came to.
  std::string public_url;
  /// Idle and trickling sockets (http::HttpServerOptions): a request must arrive, and its reply
  /// be taken, this long after the server began to wait for it; connections per client
  /// address, and in all.
  double request_timeout_s = 10.0;
  int max_connections_per_address = 16;
  int max_connections = 256;
};

struct HoloNavConfig {
  ServiceOptions service;
  BridgeConfig bridge;
  HttpConfig http;
  std::string token_path = "holonav-token";  ///< the companion app's access token (mode 0600)
  /// The operator key: the web page's and the HTTP API's credential (mode 0600).
  std::string operator_key_path = "holonav-operator-key";
};

/// Parses a config document; `base_dir` resolves relative paths ("" = as given).
Result<HoloNavConfig> ConfigFromJson(const nlohmann::json& j, const std::string& base_dir);
/// Reads and parses a config file; errors name the file and the key.
Result<HoloNavConfig> LoadConfig(const std::string& path);

}  // namespace holonav::service
