// holonav-demo: the paper's demonstration (Fig. 7) played as a script on the whole simulated
// system, through the web page's HTTP API as a user's taps would drive it:
//   pair (the page's code, exchanged by the simulated companion app over the websocket),
//   calibrate (two-rotation), align from a rough guess, navigate down willow's long corridor,
//   turn at the corner and enter a room;
// then prints a report against the truth the simulation knows.
//   holonav-demo [--report report.json] [--speed X] [--seed N] [--map M.yaml] [--state-dir D]
//                [--obstacles N]
// --speed: times the wall clock (default 10; 1 = real time). --obstacles: N people cross the
// route and two boxes the map does not have stand on it (RouteObstacles). Report keys: reached,
// goal_error_m, goal_error_deg, collisions, localization_error_max_m (and _at: [x, y, robot time]),
// localization_error_rms_m, calibration_error_mm, calibration_error_mrad, alignment_error_m,
// alignment_error_deg, duration_s (robot time), navigation_s (robot time from the first goal
// to the end), collision_at ([x, y, yaw, robot time] of the first, or null), collision (the
// base's velocity just before, robot frame; a box or a person nearest, and how near),
// wall_s. Exit status: 0 all targets met (goal within 0.10 m and 5 deg, no collision, localization
// error <= 10 cm), 1 not, 2 bad usage.

#include <atomic>
#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <mutex>
#include <optional>
#include <random>
#include <thread>

#include "common/atomic_file.h"
#include "geometry/rigid_transform.h"
#include "map/map_io.h"
#include "planning/grid_planner.h"
#include "tools/args.h"
#include "tools/sim_system.h"
#include "tools/tool_main.h"

namespace holonav {
namespace {

namespace beast = boost::beast;
namespace bhttp = beast::http;
using Eigen::Isometry3d;
using Eigen::Vector2d;
using Eigen::Vector3d;
using nlohmann::json;

constexpr const char* kTool = "holonav-demo";
constexpr const char* kUsage =
    "usage: holonav-demo [--report report.json] [--speed X] [--seed N] [--map M.yaml] "
    "[--state-dir D] [--obstacles N] [--trace] [--trace-period S]\n"
    "  --obstacles N: N people cross the route and two boxes the map does not have stand on it\n"
    "  --trace: to stderr, each robot second (or S, 0.1-10; implies --trace): where the robot\n"
    "    is, its velocity, state and why it waits, and what stands within 3 m\n";

/// One JSON request to the page's API, as the browser sends it (with its session cookie, when
/// it has one; a Set-Cookie in the answer replaces it).
Result<json> Call(unsigned short port, std::string* cookie, bhttp::verb verb,
                  const std::string& target, const json& body = nullptr) {
  try {
    boost::asio::io_context io;
    beast::tcp_stream stream(io);
    boost::asio::ip::tcp::resolver resolver(io);
    stream.connect(resolver.resolve("127.0.0.1", std::to_string(port)));
    bhttp::request<bhttp::string_body> request(verb, target, 11);
    request.set(bhttp::field::host, "127.0.0.1:" + std::to_string(port));
    request.set(bhttp::field::origin, "http://127.0.0.1:" + std::to_string(port));
    request.set(bhttp::field::content_type, "application/json");
    if (!cookie->empty()) request.set(bhttp::field::cookie, *cookie);
    if (!body.is_null()) request.body() = body.dump();
    request.prepare_payload();
    bhttp::write(stream, request);
    beast::flat_buffer buffer;
    bhttp::response<bhttp::string_body> response;
    bhttp::read(stream, buffer, response);
    if (const auto set = response.find(bhttp::field::set_cookie); set != response.end()) {
      const std::string value(set->value());
      *cookie = value.substr(0, value.find(';'));  // "holonav_session=..."
    }
    json j = json::parse(response.body(), nullptr, false);
    if (response.result_int() >= 300) {
      return Error{target + ": " + std::to_string(response.result_int()) + " " +
                   (j.is_object() ? j.value("error", response.body()) : response.body())};
    }
    return j;
  } catch (const std::exception& e) {
    return Error{target + ": " + e.what()};
  }
}

/// How far the floor map is free from p along the unit direction (up to max_m).
double FreeRun(const nav::OccupancyGrid& map, const Vector2d& p, const Vector2d& dir,
               double max_m) {
  for (double d = 0.0; d <= max_m; d += 0.5 * map.resolution) {
    const Vector2d q = p + d * dir;
    const auto c = map.CellAt(q.x(), q.y());
    if (!c || map.At(*c) != nav::kFree) return d;
  }
  return max_m;
}

/// `--obstacles N`: N people crossing the Fig. 7 route where it is at least 2.2 m across (0.5-1.4
/// m/s, waiting 1-4 s at the side; every second one stops in the middle of the way for 3-6 s,
/// and again on the way back), and two boxes the map does not
/// have: one against the side of the route's narrowest passage of 1.8 m or more (a doorway),
/// leaving 1.5 m of it, and one at the side of the first corridor, likewise. The route is the
/// grid planner's on the floor map.
Result<sim::SiteObstaclesOptions> RouteObstacles(const std::string& map_yaml, int people,
                                                 std::uint64_t seed) {
  auto map = nav::LoadMapServerMap(map_yaml);
  if (!map) return Error{"cannot load the floor map: " + map.error()};
  nav::CostmapOptions co;
  co.inscribed_radius_m = 0.35;
  nav::Costmap costmap(*map, co);
  nav::GridPlanner planner(costmap);
  const Vector2d stops[] = {{40.0, 45.0}, {33.0, 29.0}, {25.0, 18.0}};
  std::vector<Vector2d> route;
  for (int leg = 0; leg < 2; ++leg) {
    const nav::Plan plan = planner.PlanPath(stops[leg], stops[leg + 1]);
    if (!plan.found()) return Error{"--obstacles: the route has no path: " + plan.reason};
    for (std::size_t i = 0; i + 1 < plan.path.size(); ++i) {  // every 0.1 m
      const Vector2d a = plan.path[i], b = plan.path[i + 1];
      for (double t = 0.0; t < (b - a).norm(); t += 0.1)
        route.push_back(a + t * (b - a).normalized());
    }
  }
  if (route.size() < 80) return Error{"--obstacles: the route is too short"};
  auto normal_at = [&](std::size_t i) {
    const Vector2d d = (route[std::min(i + 5, route.size() - 1)] - route[i >= 5 ? i - 5 : 0]);
    return Vector2d(-d.y(), d.x()).normalized();
  };
  sim::SiteObstaclesOptions out;
  // The narrowest passage at least 1.8 m wide (2 m from either end: a doorway), and a box
  // against its left side leaving 1.5 m of it (the robot's 0.70 m with its padding, the marks'
  // 0.10 m padding, willow's ragged 0.10 m cells and a margin): half-blocked, not closed.
  std::size_t narrow = 0;
  double narrowest = INFINITY;
  for (std::size_t i = 20; i + 20 < route.size(); ++i) {
    const Vector2d n = normal_at(i);
    const double w = FreeRun(*map, route[i], n, 3.0) + FreeRun(*map, route[i], -n, 3.0);
    if (w >= 1.8 && w < narrowest) {
      narrowest = w;
      narrow = i;
    }
  }
  if (narrow > 0) {
    const Vector2d n = normal_at(narrow);
    const double left = FreeRun(*map, route[narrow], n, 3.0);
    const double across = std::min(0.5 * narrowest, narrowest - 1.5);
    const Vector2d d(n.y(), -n.x());
    out.boxes.push_back({route[narrow] + (left - 0.5 * across - 0.02) * n, 0.6, across,
                         std::atan2(d.y(), d.x()), 0.9});
  }
  // A box at the side of the first corridor, where it leaves 1.5 m.
  for (std::size_t i = route.size() / 4; i < route.size() / 2; i += 5) {
    const Vector2d n = normal_at(i);
    const double left = FreeRun(*map, route[i], n, 3.0), right = FreeRun(*map, route[i], -n, 3.0);
    if (left + right - 0.5 < 1.5 || (route[i] - route[narrow]).norm() < 3.0) continue;
    const Vector2d d(n.y(), -n.x());
    out.boxes.push_back({route[i] + (left - 0.27) * n, 0.8, 0.5, std::atan2(d.y(), d.x()), 1.1});
    break;
  }
  std::mt19937_64 rng(seed * 7919 + 17);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int k = 0; k < people; ++k) {
    // Where the way is at least 2.2 m across (a corridor, a hall): a person at its side leaves
    // the robot room to pass. (Crossing a narrower passage, a person pacing from wall to wall
    // would close it for good: a blockage by design, which the unit tests have.)
    std::size_t i = 0;
    double left = 0.0, right = 0.0;
    for (int attempt = 0; attempt < 1000 && left + right < 2.2; ++attempt) {
      i = 30 + static_cast<std::size_t>(unit(rng) * (route.size() - 60));
      left = FreeRun(*map, route[i], normal_at(i), 2.5);
      right = FreeRun(*map, route[i], -normal_at(i), 2.5);
    }
    if (left + right < 2.2) return Error{"--obstacles: the route has no place 2.2 m across"};
    const Vector2d n = normal_at(i);
    sim::Walker w;
    const Vector2d a = route[i] + std::max(0.0, left - 0.3) * n;
    const Vector2d b = route[i] - std::max(0.0, right - 0.3) * n;
    w.waypoints = k % 2 == 1 ? std::vector<Vector2d>{a, route[i], b} : std::vector<Vector2d>{a, b};
    w.speed_mps = 0.5 + 0.9 * unit(rng);
    w.pause_s = k % 2 == 1 ? 3.0 + 3.0 * unit(rng) : 1.0 + 3.0 * unit(rng);
    w.start_s = 40.0 * unit(rng);
    out.walkers.push_back(w);
  }
  if (Status st = out.Validate(); !st.ok) return Error{"--obstacles: " + st.message};
  return out;
}

int Main(int argc, char** argv) {
  auto args = tools::Args::Parse(
      argc, argv, 1, {"report", "speed", "seed", "map", "state-dir", "obstacles", "trace-period"},
      {"headless", "help", "trace"});
  if (!args) return tools::Usage(kTool, args.error(), kUsage);
  if (args->Has("help")) {
    std::printf("%s", kUsage);
    return 0;
  }
  auto speed = args->Number("speed", 10.0);
  if (!speed || *speed <= 0.0 || *speed > 100.0)
    return tools::Usage(kTool, "--speed must be in (0, 100]", kUsage);
  auto seed = args->Integer("seed", 1);
  if (!seed || *seed < 0) return tools::Usage(kTool, "--seed must be >= 0", kUsage);
  // Each trace_period_s of robot time: where, state, why waiting.
  const bool trace = args->Has("trace") || args->Has("trace-period");
  auto trace_period_s = args->Number("trace-period", 1.0);
  if (!trace_period_s || !(*trace_period_s >= 0.1 && *trace_period_s <= 10.0))
    return tools::Usage(kTool, "--trace-period must be in [0.1, 10] (robot seconds)", kUsage);
  auto obstacles = args->Integer("obstacles", 0);
  if (!obstacles || *obstacles < 0 || *obstacles > 50)
    return tools::Usage(kTool, "--obstacles must be in [0, 50]", kUsage);
  const std::string state_dir =
      args->Get("state-dir", (std::filesystem::temp_directory_path() / "holonav-demo").string());
  std::error_code ec;
  std::filesystem::remove_all(state_dir, ec);  // a fresh robot: no calibration, no token
  std::filesystem::create_directories(state_dir, ec);
  if (ec) return tools::Fail(kTool, "cannot create " + state_dir + ": " + ec.message());

  auto config = service::ConfigFromJson(
      {{"map", args->Get("map", HOLONAV_DEFAULT_MAP)},
       {"calibration_file", state_dir + "/calibration.json"},
       {"token_file", state_dir + "/token"},
       {"operator_key_file", state_dir + "/operator-key"},
       {"bridge", {{"address", "127.0.0.1"}, {"port", 0}}},
       {"http", {{"address", "127.0.0.1"}, {"port", 0}, {"web_root", HOLONAV_WEB_ROOT}}}},
      "");
  if (!config) return tools::Usage(kTool, config.error(), kUsage);
  tools::SimSystemOptions options;
  options.config = *config;
  options.sim.seed = static_cast<std::uint64_t>(*seed);
  options.sim.real_time = *speed == 1.0;
  options.sim.time_scale = *speed;
  options.companion_waits_for_code = true;
  if (*obstacles > 0) {
    auto placed =
        RouteObstacles(options.config.service.map_yaml, static_cast<int>(*obstacles), *seed);
    if (!placed) return tools::Fail(kTool, placed.error());
    options.sim.obstacles = *placed;
    for (std::size_t k = 0; trace && k < placed->walkers.size(); ++k) {  // who walks where
      const sim::Walker& w = placed->walkers[k];
      std::string at;
      for (const Vector2d& p : w.waypoints)
        at += " (" + std::to_string(p.x()) + ", " + std::to_string(p.y()) + ")";
      std::fprintf(stderr, "walker %zu at%s, %.2f m/s, pause %.1f s, from %.1f s\n", k, at.c_str(),
                   w.speed_mps, w.pause_s, w.start_s);
    }
  }
  auto started = tools::SimSystem::Start(options);
  if (!started) return tools::Fail(kTool, started.error());
  tools::SimSystem& system = **started;
  sim::SimWorld& world = system.Sim().World();
  const unsigned short port = system.HttpPort();
  const auto wall_start = std::chrono::steady_clock::now();
  const double robot_start = world.pepper.Now();

  // Ground truth by device stamp, and the localization error of every foot pose while driving.
  std::mutex truth_mutex;
  std::map<double, Isometry3d> truth_at;
  system.SetMeasurementTap([&](const sim::DeviceMeasurement& m) {
    std::lock_guard<std::mutex> lock(truth_mutex);
    truth_at[m.sample.stamp] = m.true_map_T_foot;
    while (truth_at.size() > 2000) truth_at.erase(truth_at.begin());
  });
  std::atomic<bool> driving{false};
  double max_error = 0.0, sum_sq = 0.0;
  Eigen::Vector3d max_error_at = Eigen::Vector3d::Constant(NAN);  // where (map x, y), robot time
  std::size_t count = 0;                // ok poses matched to the truth (scored)
  std::size_t emitted = 0, not_ok = 0;  // every pose while driving, and those not ok
  system.Service().AddFootPoseListener([&](const localization::FootPose& foot) {
    if (!driving) return;
    std::lock_guard<std::mutex> lock(truth_mutex);
    ++emitted;
    if (foot.state != localization::LocalizationState::kOk) {
      ++not_ok;
      return;
    }
    // The stamp crossed the websocket as secs/nsecs: match the nearest within 1 ms.
    auto it = truth_at.lower_bound(foot.device_stamp - 1e-3);
    if (it == truth_at.end() || std::abs(it->first - foot.device_stamp) > 1e-3) return;
    const double e = (foot.map_T_foot.translation() - it->second.translation()).head<2>().norm();
    if (e > max_error) {
      const Eigen::Vector3d p = it->second.translation();
      max_error_at = Eigen::Vector3d(p.x(), p.y(), world.pepper.Now());
    }
    max_error = std::max(max_error, e);
    sum_sq += e * e;
    ++count;
  });

  // The distance (m) from a map point to the nearest box on the floor (people included) at time
  // t, and that box's index in BoxesAt (-1: none).
  auto nearest_box = [&](const Vector2d& p, double t) {
    std::pair<double, int> nearest{INFINITY, -1};
    const auto boxes = system.Sim().Site().Obstacles().BoxesAt(t);
    for (std::size_t i = 0; i < boxes.size(); ++i) {
      const sim::BoxObstacle& b = boxes[i];
      const Vector2d q = p - b.centre;
      const double c = std::cos(b.yaw_rad), s = std::sin(b.yaw_rad);
      const Vector2d in_box(std::abs(c * q.x() + s * q.y()) - 0.5 * b.length_m,
                            std::abs(-s * q.x() + c * q.y()) - 0.5 * b.width_m);
      const double d = in_box.cwiseMax(0.0).norm();
      if (d < nearest.first) nearest = {d, static_cast<int>(i)};
    }
    return nearest;
  };
  // Where and when the base first touched something (x, y, yaw, robot time), its velocity then
  // (vx, vy, wz, robot frame: backing or driving on) and what stood nearest (a box or a person),
  // for the report.
  std::optional<Eigen::Vector4d> collision_at;
  json collision_detail = nullptr;
  std::vector<double> velocity_before{0.0, 0.0, 0.0};  // the last step's (a touch stops the base)
  world.pepper.AddStepListener([&](double now) {
    if (!collision_at && world.pepper.CollisionCount() == 0)
      velocity_before = world.pepper.getRobotVelocity();
    if (!collision_at && world.pepper.CollisionCount() > 0) {
      const Vector3d p = geometry::ToPlanar(world.pepper.TrueMapTFoot());
      collision_at = Eigen::Vector4d(p.x(), p.y(), p.z(), now);
      const auto [distance, index] = nearest_box(p.head<2>(), now);
      const int boxes = static_cast<int>(system.Sim().Site().Obstacles().Options().boxes.size());
      collision_detail = {{"velocity", velocity_before},
                          {"nearest", index < 0       ? "none"
                                      : index < boxes ? "box"
                                                      : "person"},
                          {"nearest_m", distance}};
    }
  });
  std::atomic<bool> stop{false};
  std::thread robot([&] {
    while (!stop) system.Step();
  });
  // The page logs in with the key from the tablet's URL fragment (#key=...), as Pepper's tablet
  // does; everything after goes with the session cookie.
  std::string cookie;
  if (auto login =
          Call(port, &cookie, bhttp::verb::post, "/api/login", {{"key", system.OperatorKey()}});
      !login || cookie.empty()) {
    stop = true;
    robot.join();
    return tools::Fail(kTool,
                       "login: " + (login ? std::string("no session cookie") : login.error()));
  }
  auto state = [&] { return Call(port, &cookie, bhttp::verb::get, "/api/state"); };
  // Robot seconds the navigation spent waiting while driving, by why (the page's reason, as
  // polled: each poll's reason holds until the next, 0.5 robot s at --speed 10).
  // And how far it drove (the true foot's path, from poll to poll).
  std::map<std::string, double> waited_s;
  double polled_at = NAN, driven_m = 0.0;
  std::string waiting_for;
  Vector2d polled_where = Vector2d::Constant(NAN);
  auto note_waiting = [&](const json& s) {
    const double now = world.pepper.Now();
    const Vector2d where = geometry::ToPlanar(world.pepper.TrueMapTFoot()).head<2>();
    if (driving && !waiting_for.empty() && !std::isnan(polled_at))
      waited_s[waiting_for] += now - polled_at;
    if (driving && !std::isnan(polled_where.x())) driven_m += (where - polled_where).norm();
    polled_at = now;
    polled_where = where;
    std::string why;
    if (const auto n = s.find("navigation"); n != s.end() && n->is_object())
      if (const auto w = n->find("waiting"); w != n->end() && w->is_string()) why = *w;
    auto starts = [&](const char* prefix) { return why.rfind(prefix, 0) == 0; };
    waiting_for = why.empty()                                      ? ""
                  : starts("looking")                              ? "looking"
                  : starts("waiting: giving way")                  ? "giving way"
                  : starts("waiting: backing away")                ? "backing away"
                  : why.find("the way around is") != why.npos      ? "way round"
                  : starts("waiting: the base lasers have not up") ? "sensors"
                                                                   : "way closed";
  };
  auto wait_for = [&](const std::function<bool(const json&)>& done, double robot_seconds) {
    const double end = world.pepper.Now() + robot_seconds;
    double next_trace = 0;
    while (world.pepper.Now() < end) {
      auto polled = state();
      if (polled) note_waiting(*polled);
      if (polled && done(*polled)) return true;
      if (trace && world.pepper.Now() > next_trace) {
        next_trace = world.pepper.Now() + *trace_period_s;
        const auto p = geometry::ToPlanar(world.pepper.TrueMapTFoot());
        const std::vector<double> v = world.pepper.getRobotVelocity();  // robot frame
        std::string near;  // what stands within 3 m: centre, size, distance from the robot
        for (const sim::BoxObstacle& b :
             system.Sim().Site().Obstacles().BoxesAt(world.pepper.Now())) {
          const double d = (b.centre - p.head<2>()).norm();
          if (d > 3.0) continue;
          char text[96];
          std::snprintf(text, sizeof text, " [%.2f %.2f %.2fx%.2f at %.2f m]", b.centre.x(),
                        b.centre.y(), b.length_m, b.width_m, d);
          near += text;
        }
        if (auto s = state()) {
          // The rest of the path's length and the replans so far: a replan that turns the
          // robot round shows as a jump in the first.
          double path_m = 0.0;
          const json& path = (*s)["navigation"]["path"];
          for (std::size_t i = 1; i < path.size(); ++i)
            path_m += std::hypot(path[i][0].get<double>() - path[i - 1][0].get<double>(),
                                 path[i][1].get<double>() - path[i - 1][1].get<double>());
          std::fprintf(stderr,
                       "t %.1f at %.2f %.2f %.2f v %.2f %.2f %.2f %s | %s | %s | path %.1f m, "
                       "%d replans |%s\n",
                       world.pepper.Now(), p.x(), p.y(), p.z(), v.at(0), v.at(1), v.at(2),
                       (*s)["state"].dump().c_str(), (*s)["navigation"]["waiting"].dump().c_str(),
                       (*s)["localization"]["state"].dump().c_str(), path_m,
                       (*s)["navigation"]["replans"].get<int>(), near.c_str());
        }
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return false;
  };
  std::string failure;
  auto step = [](const char* what) {
    std::printf("holonav-demo: %s\n", what);
    std::fflush(stdout);
  };

  // 1. Pair: the page shows a code; the companion app exchanges it for the token.
  step("1/5 pairing the companion app with the page's code");
  auto pair = Call(port, &cookie, bhttp::verb::post, "/api/pair");
  if (!pair) failure = pair.error();
  if (failure.empty()) {
    if (Status s = system.ReconnectCompanion((*pair)["code"]); !s.ok)
      failure = "pairing: " + s.message;
  }
  if (failure.empty() &&
      !wait_for([](const json& s) { return s["device"]["connected"] == true; }, 10.0))
    failure = "the companion app never streamed";

  // 2. Calibrate (two-rotation).
  if (failure.empty()) {
    step("2/5 calibrating: the head turns and nods (two-rotation)");
    if (auto r = Call(port, &cookie, bhttp::verb::post, "/api/calibration",
                      {{"method", "two-rotation"}});
        !r)
      failure = r.error();
  }
  if (failure.empty() &&
      !wait_for([](const json& s) { return s["calibration"]["state"] != "running"; }, 300.0))
    failure = "the calibration did not end";
  const Isometry3d true_mount = world.hololens.Options().head_T_device;
  double calibration_mm = NAN, calibration_mrad = NAN;
  if (failure.empty()) {
    const auto c = system.Service().GetCalibration();
    if (!c.result) {
      failure = "calibration failed: " + c.last_error;
    } else {
      const Isometry3d e = c.result->head_T_device.inverse(Eigen::Isometry) * true_mount;
      calibration_mm = 1000.0 * e.translation().norm();
      calibration_mrad = 1000.0 * geometry::ToRotationVector(geometry::RotationOf(e)).norm();
    }
  }

  // 3. Align from a rough guess: the user drops the robot 0.4 m and 6 degrees off.
  double alignment_m = NAN, alignment_deg = NAN;
  if (failure.empty()) {
    step("3/5 aligning the HoloLens map to the floor map from a rough guess");
    const Vector3d truth = geometry::ToPlanar(world.pepper.TrueMapTFoot());
    const Vector3d guess = truth + Vector3d(0.3, -0.25, 6.0 * M_PI / 180.0);
    if (auto r = Call(port, &cookie, bhttp::verb::post, "/api/alignment",
                      {{"x", guess.x()}, {"y", guess.y()}, {"yaw", guess.z()}});
        !r) {
      failure = r.error();
    } else {
      // The error of map_T_world where the device is (its drift is ~0 this early).
      const Vector3d est((*r)["map_T_world"][0], (*r)["map_T_world"][1], (*r)["map_T_world"][2]);
      const Isometry3d T_est = geometry::FromPlanar(est.x(), est.y(), est.z());
      const Isometry3d T_true = world.hololens.Options().MapTWorld();
      const Vector3d device = world.hololens.TrueWorldTDevice().translation();
      alignment_m = ((T_est * device) - (T_true * device)).head<2>().norm();
      alignment_deg =
          std::abs(geometry::WrapAngle(est.z() - geometry::ToPlanar(T_true).z())) * 180.0 / M_PI;
      std::printf("holonav-demo: map_T_world (%.4f, %.4f, %.5f), truth (%.4f, %.4f, %.5f)\n",
                  est.x(), est.y(), est.z(), geometry::ToPlanar(T_true).x(),
                  geometry::ToPlanar(T_true).y(), geometry::ToPlanar(T_true).z());
    }
  }

  // 4-5. Down the long corridor to its corner, then into the room.
  struct Leg {
    const char* what;
    Vector3d goal;
  };
  const Leg legs[] = {{"4/5 navigating down the long corridor to the corner", {33.0, 29.0, -2.2}},
                      {"5/5 turning at the corner and entering the room", {25.0, 18.0, -2.3}}};
  bool reached = failure.empty();
  double navigation_start = NAN;  // robot time the first goal was sent
  for (const Leg& leg : legs) {
    if (!failure.empty()) break;
    step(leg.what);
    wait_for([](const json& s) { return s["state"] == "idle"; }, 5.0);
    // A goal needs an ok pose: under load the robot's samples can lag the device's for a moment
    // ("initializing: waiting for robot data"), as an operator would see on the page.
    wait_for([](const json& s) { return s["localization"]["state"] == "ok"; }, 30.0);
    driving = true;
    if (std::isnan(navigation_start)) navigation_start = world.pepper.Now();
    // The localization's state can change between the poll and the tap (an encoder-noise spike
    // while the lag is still uncertain): refused "not ok", the user taps again, for up to 30 s.
    Result<json> sent = Error{""};
    const double tapped = world.pepper.Now();
    do {
      sent = Call(port, &cookie, bhttp::verb::post, "/api/goal",
                  {{"x", leg.goal.x()}, {"y", leg.goal.y()}, {"yaw", leg.goal.z()}});
      if (sent || sent.error().find("localization is not ok") == std::string::npos) break;
      wait_for([](const json& s) { return s["localization"]["state"] == "ok"; }, 1.0);
    } while (world.pepper.Now() - tapped < 30.0);
    if (!sent) {
      failure = sent.error();
      break;
    }
    if (!wait_for([](const json& s) { return s["navigation"]["state"] == "idle"; }, 400.0)) {
      failure = std::string("did not finish: ") + leg.what;
      break;
    }
    const auto s = state();
    if (!s || (*s)["navigation"]["last_result"] != "goal reached") {
      failure = "navigation ended: " +
                (s ? (*s)["navigation"]["last_result"].get<std::string>() : s.error());
      break;
    }
  }
  driving = false;
  reached = reached && failure.empty();
  stop = true;
  robot.join();

  const Vector3d final_pose = geometry::ToPlanar(world.pepper.TrueMapTFoot());
  // Where the robot ended against what stands on the floor (after a collision: what it hit).
  const double nearest_obstacle = nearest_box(final_pose.head<2>(), world.pepper.Now()).first;
  const Vector3d goal = legs[1].goal;
  json report{
      {"reached", reached},
      {"goal_error_m", (final_pose.head<2>() - goal.head<2>()).norm()},
      {"goal_error_deg", std::abs(geometry::WrapAngle(final_pose.z() - goal.z())) * 180.0 / M_PI},
      {"collisions", world.pepper.CollisionCount()},
      {"collision_at", collision_at ? json::array({(*collision_at)[0], (*collision_at)[1],
                                                   (*collision_at)[2], (*collision_at)[3]})
                                    : json(nullptr)},
      {"collision", collision_detail},
      {"nearest_obstacle_m", nearest_obstacle},
      {"localization_error_max_m", max_error},
      {"localization_error_max_at",
       std::isnan(max_error_at.x())
           ? json(nullptr)
           : json::array({max_error_at.x(), max_error_at.y(), max_error_at.z()})},
      {"localization_error_rms_m", count ? std::sqrt(sum_sq / count) : NAN},
      {"localization_samples", count},
      {"localization_poses", emitted},
      {"localization_not_ok_share", emitted ? static_cast<double>(not_ok) / emitted : NAN},
      {"calibration_error_mm", calibration_mm},
      {"calibration_error_mrad", calibration_mrad},
      {"alignment_error_m", alignment_m},
      {"alignment_error_deg", alignment_deg},
      {"reanchors", system.Service().GetStatus().alignment.reanchors},
      {"waited_s", waited_s},
      {"driven_m", driven_m},
      {"duration_s", world.pepper.Now() - robot_start},
      {"navigation_s", world.pepper.Now() - navigation_start},
      {"wall_s",
       std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count()},
      {"speed", *speed},
      {"failure", failure}};
  system.Shutdown();
  for (auto& [key, value] : report.items()) {
    if (value.is_number_float() && !std::isfinite(value.get<double>())) value = nullptr;
  }
  const bool met = reached && report["goal_error_m"].get<double>() <= 0.10 &&
                   report["goal_error_deg"].get<double>() <= 5.0 && report["collisions"] == 0 &&
                   count > 0 && max_error <= 0.10;  // no scored pose: nothing was shown
  std::printf(
      "\nHoloNav demo report (willow, seed %lld, %.0fx real time)\n"
      "  reached the room            %s%s\n"
      "  goal error                  %.3f m, %.2f deg   (target <= 0.10 m, 5 deg)\n"
      "  collisions                  %d                (target 0)\n"
      "  localization error          max %.3f m, RMS %.3f m over %zu scored poses (target <= 0.10 "
      "m,\n"
      "                              at least one); %zu poses while driving, %.1f %% not ok\n"
      "  calibration error           %.2f mm, %.2f mrad\n"
      "  alignment error             %.4f m, %.3f deg (at the device)\n"
      "  re-anchorings               %d\n"
      "  duration                    %.0f s robot time (%.0f s of it navigating), %.0f s wall\n"
      "  targets                     %s\n",
      static_cast<long long>(*seed), *speed, reached ? "yes" : "no",
      failure.empty() ? "" : (" (" + failure + ")").c_str(), report["goal_error_m"].get<double>(),
      report["goal_error_deg"].get<double>(), world.pepper.CollisionCount(), max_error,
      count ? std::sqrt(sum_sq / count) : NAN, count, emitted,
      emitted ? 100.0 * static_cast<double>(not_ok) / emitted : 0.0, calibration_mm,
      calibration_mrad, alignment_m, alignment_deg, report["reanchors"].get<int>(),
      report["duration_s"].get<double>(), world.pepper.Now() - navigation_start,
      report["wall_s"].get<double>(), met ? "met" : "NOT met");
  if (args->Has("report")) {
    if (Status s = common::WriteFileAtomically(args->Get("report", ""), report.dump(2) + "\n");
        !s.ok)
      return tools::Fail(kTool, s.message);
  }
  return met ? 0 : 1;
}

}  // namespace
}  // namespace holonav

int main(int argc, char** argv) {
  return holonav::tools::RunTool(holonav::kTool, [&] { return holonav::Main(argc, argv); });
}
