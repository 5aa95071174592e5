#include "http/api.h"

#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>

#include "common/steady_seconds.h"
#include "service/status_json.h"

namespace holonav::http {

namespace {

using nlohmann::json;

ApiResponse Json(int status, const json& body) {
  return {status, "application/json", body.dump(), {}};
}
ApiResponse Fail(int status, const std::string& message) {
  return Json(status, json{{"error", message}});
}

/// The floor map as a PNG: row 0 at the top (the grid's row 0 is at the bottom), map_saver's
/// grey levels (free 254, occupied 0, unknown 205).
std::string MapPng(const nav::OccupancyGrid& grid) {
  cv::Mat image(grid.height, grid.width, CV_8UC1);
  for (int y = 0; y < grid.height; ++y) {
    for (int x = 0; x < grid.width; ++x) {
      const std::int8_t v = grid.At({x, y});
      image.at<std::uint8_t>(grid.height - 1 - y, x) = v < 0 ? 205 : (v >= 65 ? 0 : 254);
    }
  }
  std::vector<std::uint8_t> png;
  cv::imencode(".png", image, png);
  return std::string(png.begin(), png.end());
}

/// A QR code of `text` as a PNG data URL (OpenCV's encoder; 8 px a module, a quiet zone of 4).
std::string QrDataUrl(const std::string& text) {
  cv::Mat modules;
  cv::QRCodeEncoder::create()->encode(text, modules);
  if (modules.empty()) return "";
  cv::Mat big;
  cv::resize(modules, big, cv::Size(), 8, 8, cv::INTER_NEAREST);
  cv::copyMakeBorder(big, big, 32, 32, 32, 32, cv::BORDER_CONSTANT, cv::Scalar(255));
  std::vector<std::uint8_t> png;
  cv::imencode(".png", big, png);
  static const char* kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out = "data:image/png;base64,";
  for (std::size_t i = 0; i < png.size(); i += 3) {
    const std::uint32_t n = (png[i] << 16) | ((i + 1 < png.size() ? png[i + 1] : 0) << 8) |
                            (i + 2 < png.size() ? png[i + 2] : 0);
    out += kAlphabet[(n >> 18) & 63];
    out += kAlphabet[(n >> 12) & 63];
    out += i + 1 < png.size() ? kAlphabet[(n >> 6) & 63] : '=';
    out += i + 2 < png.size() ? kAlphabet[n & 63] : '=';
  }
  return out;
}

/// A finite number at body[key], or an error naming the key.
Result<double> NumberField(const json& body, const std::string& key) {
  if (!body.contains(key)) return Error{key + ": missing"};
  if (!body[key].is_number()) return Error{key + ": must be a number"};
  const double v = body[key].get<double>();
  if (!std::isfinite(v)) return Error{key + ": must be finite"};
  return v;
}

/// The answer to a request without a valid credential: it says what to send, nothing more.
ApiResponse Unauthorised(AccessKind kind) {
  if (kind == AccessKind::kRateLimited)
    return Fail(429, "too many wrong keys from this address: wait a minute");
  ApiResponse r =
      Fail(401, kind == AccessKind::kRefused ? "wrong operator key"
                                             : "log in with the operator key (POST /api/login, or "
                                               "Authorization: Bearer <key>)");
  r.headers.emplace_back("WWW-Authenticate", "Bearer realm=\"holonav\"");
  return r;
}

std::string SessionCookie(const std::string& value, double max_age_s) {
  return std::string(OperatorAccess::kCookieName) + "=" + value +
         "; Path=/; HttpOnly; SameSite=Strict; Max-Age=" +
         std::to_string(static_cast<long long>(max_age_s));
}

Result<json> ParseObject(const std::string& body) {
  json j = json::parse(body, nullptr, false);
  if (j.is_discarded()) return Error{"the body is not JSON"};
  if (!j.is_object()) return Error{"the body must be a JSON object"};
  return j;
}

}  // namespace

Api::Api(service::HoloNavService& service, ApiContext context, OperatorAccess& access, Clock clock)
    : service_(service),
      context_(std::move(context)),
      access_(access),
      clock_(clock ? std::move(clock) : Clock(common::SteadySeconds)),
      map_png_(MapPng(service.Map())) {}

std::string Api::StateJson() const { return service::StatusToJson(service_.GetStatus()).dump(); }

AccessVerdict Api::Authorise(const ApiRequest& request) {
  return access_.Check(request.address, request.authorization, request.cookie, clock_());
}

ApiResponse Api::Handle(const ApiRequest& request) {
  const std::string path = request.target.substr(0, request.target.find('?'));
  try {
    if (path == "/api/stop") {  // anyone, always: a stop button is never locked
      if (request.method != "POST") return Fail(405, path + " takes POST, not " + request.method);
      service_.Stop();
      return Json(200, {{"stopped", true}});
    }
    if (path == "/api/login") return Login(request);
    const AccessVerdict verdict = Authorise(request);
    if (!verdict.granted()) return Unauthorised(verdict.kind);
    return Route(request, path);
  } catch (const std::exception& e) {  // the boundary: nothing escapes to the server
    return Fail(500, std::string("internal error: ") + e.what());
  }
}

ApiResponse Api::Login(const ApiRequest& request) {
  if (request.method != "POST") return Fail(405, "/api/login takes POST, not " + request.method);
  auto j = ParseObject(request.body);
  if (!j) return Fail(400, j.error());
  const bool has_key = j->contains("key") && (*j)["key"].is_string();
  const bool has_link = j->contains("link") && (*j)["link"].is_string();
  if (has_key == has_link) return Fail(400, "send {\"key\": ...} or {\"link\": ...}");
  const double now = clock_();
  const AccessVerdict verdict =
      has_key ? access_.Login(request.address, (*j)["key"].get<std::string>(), now)
              : access_.RedeemLink(request.address, (*j)["link"].get<std::string>(), now);
  if (!verdict.granted()) {
    if (verdict.kind == AccessKind::kRateLimited) return Unauthorised(verdict.kind);
    return Fail(401, has_key ? "wrong operator key" : "the login link is wrong, used or expired");
  }
  ApiResponse r = Json(200, {{"logged_in", true}});
  r.headers.emplace_back("Set-Cookie",
                         SessionCookie(verdict.session, access_.Options().session_lifetime_s));
  return r;
}

ApiResponse Api::Route(const ApiRequest& request, const std::string& path) {
  const std::string& method = request.method;
  const std::string& body = request.body;
  const std::string& host = request.host;
  auto only = [&](const char* allowed) {
    return Fail(405, path + " takes " + allowed + ", not " + method);
  };
  if (path == "/api/logout") {
    if (method != "POST") return only("POST");
    access_.Logout(OperatorAccess::CookieValue(request.cookie, OperatorAccess::kCookieName));
    ApiResponse r = Json(200, {{"logged_in", false}});
    r.headers.emplace_back("Set-Cookie", SessionCookie("", 0));
    return r;
  }
  if (path == "/api/login-link") {
    if (method != "POST") return only("POST");
    auto link = access_.NewLoginLink(clock_());
    if (!link) return Fail(500, link.error());
    const std::string base = context_.public_base_url.empty() ? "http://" + request.host_with_port
                                                              : context_.public_base_url;
    const std::string url = base + "/#login=" + *link;
    return Json(200, {{"url", url},
                      {"qr", QrDataUrl(url)},
                      {"expires_in_s", access_.Options().login_link_lifetime_s}});
  }
  if (path == "/api/state") {
    if (method != "GET") return only("GET");
    return {200, "application/json", StateJson(), {}};
  }
  if (path == "/api/map") {
    if (method != "GET") return only("GET");
    const nav::OccupancyGrid& m = service_.Map();
    return Json(200, {{"width", m.width},
                      {"height", m.height},
                      {"resolution", m.resolution},
                      {"origin", {m.origin.x(), m.origin.y(), m.origin.z()}},
                      {"image", "/api/map.png"}});
  }
  if (path == "/api/obstacles") {
    if (method != "GET") return only("GET");
    const auto live = service_.GetLiveObstacles();
    auto points = [](const std::vector<Eigen::Vector2d>& in) {
      json out = json::array();
      for (const Eigen::Vector2d& p : in)
        out.push_back({std::round(p.x() * 1000.0) / 1000.0, std::round(p.y() * 1000.0) / 1000.0});
      return out;
    };
    return Json(200, {{"frame", "map"},
                      {"time_s", live.time_s},
                      {"cell_m", live.resolution_m},
                      {"cells", points(live.cells)},
                      {"returns", points(live.returns)}});
  }
  if (path == "/api/map.png") {
    if (method != "GET") return only("GET");
    return {200, "image/png", map_png_, {}};
  }
  if (path == "/api/render") {
    if (method != "GET") return only("GET");
    json points = json::array();
    for (const Eigen::Vector2d& p : service_.MeshRender(4000)) {
      points.push_back({std::round(p.x() * 1000.0) / 1000.0, std::round(p.y() * 1000.0) / 1000.0});
    }
    return Json(200, {{"frame", "world"}, {"points", points}});
  }
  if (path == "/api/pair") {
    if (method != "POST") return only("POST");
    auto code = service_.GetPairingCode();
    if (!code) return Fail(409, code.error());
    const std::string url = std::string(context_.bridge_tls ? "wss://" : "ws://") + host + ":" +
                            std::to_string(context_.bridge_port) + "/?token=" + context_.token;
    return Json(200,
                {{"code", *code}, {"expires_in_s", 300}, {"url", url}, {"qr", QrDataUrl(url)}});
  }
  if (path == "/api/calibration") {
    if (method == "DELETE") {
      const Status s = service_.CancelCalibration();
      return s.ok ? Json(200, {{"cancelled", true}}) : Fail(409, s.message);
    }
    if (method != "POST") return only("POST or DELETE");
    auto j = ParseObject(body);
    if (!j) return Fail(400, j.error());
    if (!j->contains("method") || !(*j)["method"].is_string())
      return Fail(400, "method: missing (\"two-rotation\" or \"horizontal\")");
    const std::string m = (*j)["method"];
    if (m != "two-rotation" && m != "horizontal")
      return Fail(400, "method: unknown \"" + m + "\" (\"two-rotation\" or \"horizontal\")");
    const Status s = service_.Calibrate(m);
    return s.ok ? Json(202, {{"started", m}}) : Fail(409, s.message);
  }
  if (path == "/api/alignment") {
    if (method != "POST") return only("POST");
    auto j = ParseObject(body);
    if (!j) return Fail(400, j.error());
    auto x = NumberField(*j, "x"), y = NumberField(*j, "y"), yaw = NumberField(*j, "yaw");
    for (const auto* r : {&x, &y, &yaw}) {
      if (!*r) return Fail(400, r->error());
    }
    if (!service_.Map().CellAt(*x, *y)) return Fail(400, "(x, y) is outside the floor map");
    auto aligned = service_.SetInitialPose(*x, *y, *yaw);
    if (!aligned) return Fail(409, aligned.error());
    return Json(200, service::AlignmentToJson(*aligned));
  }
  if (path == "/api/goal") {
    if (method != "POST") return only("POST");
    auto j = ParseObject(body);
    if (!j) return Fail(400, j.error());
    auto x = NumberField(*j, "x"), y = NumberField(*j, "y");
    if (!x) return Fail(400, x.error());
    if (!y) return Fail(400, y.error());
    if (Status s = service_.CheckGoal(*x, *y); !s.ok) return Fail(400, s.message);
    double yaw = 0.0;
    if (j->contains("yaw") && !(*j)["yaw"].is_null()) {
      auto given = NumberField(*j, "yaw");
      if (!given) return Fail(400, given.error());
      yaw = *given;
    } else if (auto robot = service_.GetRobotPositionInMap()) {
      yaw = std::atan2(*y - robot->y(), *x - robot->x());  // face the way it came
    }
    const Status s = service_.NavigateTo(*x, *y, yaw);
    return s.ok ? Json(202, {{"goal", {*x, *y, yaw}}}) : Fail(409, s.message);
  }
  return Fail(404, "no API " + path);
}

}  // namespace holonav::http
