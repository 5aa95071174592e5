// holonav-fake-naoqi: a simulated Pepper behind fake NAOqi services, for `holonav --robot`.
//   holonav-fake-naoqi [--map M.yaml] [--listen tcp://127.0.0.1:0] [--seed N]
//                      [--pose x,y,yaw] [--truth-file F]
// Serves ALMotion, ALMemory and ALTabletService (sdk/naoqi/fake_naoqi.h) in a qi session on
// --listen, backed by the simulated Pepper stepped in real time (sdk/sim/live_sim.h) on the
// floor map, with the simulated HoloLens on its head. When HoloNav shows its page on the tablet
// (http://HOST:PORT/#key=K), the simulated companion app pairs as a person would: it asks the
// page for a pairing code with that key (POST /api/pair) and connects to the bridge with it;
// from then on the device's poses, floor and mesh stream over the websocket. --truth-file gets
// the ground truth (the true foot pose in the map, the true head_T_device mount, collisions)
// twice a second, written atomically, for tests. Prints the qi URL on its first line. Stops on
// SIGINT / SIGTERM. Exit status: 0 stopped, 1 failed, 2 bad usage.

#include <atomic>
#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <regex>
#include <thread>

#include "common/atomic_file.h"
#include "sdk/naoqi/fake_naoqi.h"
#include "sdk/sim/live_sim.h"
#include "tools/args.h"
#include "tools/sim_companion.h"
#include "tools/tool_main.h"

namespace holonav {
namespace {

constexpr const char* kTool = "holonav-fake-naoqi";
constexpr const char* kUsage =
    "usage: holonav-fake-naoqi [--map M.yaml] [--listen tcp://127.0.0.1:0] [--seed N]\n"
    "                          [--pose x,y,yaw] [--truth-file F]\n";

volatile std::sig_atomic_t g_stop = 0;
void OnSignal(int) { g_stop = 1; }

/// POST `target` on http://127.0.0.1:port with the operator key; the JSON answer.
Result<nlohmann::json> PostWithKey(unsigned short port, const std::string& target,
                                   const std::string& key) {
  namespace http = boost::beast::http;
  try {
    boost::asio::io_context io;
    boost::asio::ip::tcp::socket socket(io);
    socket.connect({boost::asio::ip::make_address("127.0.0.1"), port});
    http::request<http::string_body> request(http::verb::post, target, 11);
    request.set(http::field::host, "127.0.0.1:" + std::to_string(port));
    request.set(http::field::authorization, "Bearer " + key);
    request.set(http::field::content_type, "application/json");
    request.body() = "{}";
    request.prepare_payload();
    http::write(socket, request);
    boost::beast::flat_buffer buffer;
    http::response<http::string_body> response;
    http::read(socket, buffer, response);
    auto j = nlohmann::json::parse(response.body(), nullptr, false);
    if (response.result_int() != 200 || j.is_discarded())
      return Error{target + ": HTTP " + std::to_string(response.result_int()) + " " +
                   response.body()};
    return j;
  } catch (const std::exception& e) {
    return Error{target + ": " + e.what()};
  }
}

/// The companion app pairs with what the tablet shows: http://HOST:PORT/#key=KEY.
Status PairFromTabletUrl(const std::string& url, tools::SimCompanion& app) {
  static const std::regex kPage(R"(^http://[^/:]+:(\d+)/#key=([0-9a-f]+)$)");
  std::smatch m;
  if (!std::regex_match(url, m, kPage)) return Status::Failure("not HoloNav's page: " + url);
  const auto http_port = static_cast<unsigned short>(std::stoi(m[1].str()));
  auto paired = PostWithKey(http_port, "/api/pair", m[2].str());
  if (!paired) return Status::Failure(paired.error());
  static const std::regex kBridge(R"(^wss?://[^/:]+:(\d+)/)");
  std::smatch b;
  const std::string bridge_url = paired->value("url", "");
  if (!std::regex_search(bridge_url, b, kBridge))
    return Status::Failure("/api/pair gave no bridge URL: " + paired->dump());
  bridge::CompanionOptions options;
  options.port = static_cast<unsigned short>(std::stoi(b[1].str()));
  options.pairing_code = paired->value("code", "");
  return app.Connect(options);
}

nlohmann::json Truth(sim::SimSite& site) {
  sim::SimWorld& world = site.World();
  const Eigen::Isometry3d map_T_foot = world.pepper.TrueMapTFoot();
  const Eigen::Isometry3d& head_T_device = world.hololens.Options().head_T_device;
  const Eigen::Quaterniond q(head_T_device.rotation());
  const Eigen::Vector3d t = head_T_device.translation();
  return {{"time_s", world.pepper.Now()},
          {"map_T_foot",
           {map_T_foot.translation().x(), map_T_foot.translation().y(),
            std::atan2(map_T_foot.rotation()(1, 0), map_T_foot.rotation()(0, 0))}},
          {"head_T_device", {{"t", {t.x(), t.y(), t.z()}}, {"q", {q.w(), q.x(), q.y(), q.z()}}}},
          {"collisions", world.pepper.CollisionCount()}};
}

int Main(int argc, char** argv) {
  auto args =
      tools::Args::Parse(argc, argv, 1, {"map", "listen", "seed", "pose", "truth-file"}, {"help"});
  if (!args) return tools::Usage(kTool, args.error(), kUsage);
  if (args->Has("help")) {
    std::printf("%s", kUsage);
    return 0;
  }
  auto seed = args->Integer("seed", 1);
  if (!seed || *seed < 0) return tools::Usage(kTool, "--seed must be >= 0", kUsage);
  sim::SimSiteOptions options;
  options.seed = static_cast<std::uint64_t>(*seed);
  if (args->Has("pose")) {
    auto pose = args->Numbers("pose", 3);
    if (!pose) return tools::Usage(kTool, "--pose: " + pose.error(), kUsage);
    options.initial_map_pose = Eigen::Vector3d((*pose)[0], (*pose)[1], (*pose)[2]);
  }
  auto site = sim::SimSite::Create(args->Get("map", HOLONAV_DEFAULT_MAP), options);
  if (!site) return tools::Fail(kTool, site.error());
  sim::LiveSim live(std::move(site).value());
  tools::SimCompanion app;
  live.WithSite([&](sim::SimSite& s) {
    s.SetDeviceSink(app.Sink());
    return 0;
  });
  std::atomic<bool> pairing{false};
  std::thread pair_thread;
  live.OnShowWebview([&](const std::string& url) {
    if (pairing.exchange(true)) return;  // one pairing at a time
    if (pair_thread.joinable()) pair_thread.join();
    pair_thread = std::thread([&, url] {
      const Status paired = PairFromTabletUrl(url, app);
      if (paired.ok) {
        live.WithSite([](sim::SimSite& s) {
          s.ResendFullMesh();
          return 0;
        });
      }
      std::printf("%s: the companion app %s\n", kTool,
                  paired.ok ? "paired and streams" : ("did not pair: " + paired.message).c_str());
      std::fflush(stdout);
      pairing = false;
    });
  });
  auto naoqi = naoqi::FakeNaoqi::Start({live.Motion(), live.Memory(), live.Tablet()},
                                       args->Get("listen", "tcp://127.0.0.1:0"));
  if (!naoqi) return tools::Fail(kTool, naoqi.error());
  std::printf("%s: NAOqi on %s\n", kTool, (*naoqi)->Url().c_str());
  std::fflush(stdout);

  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  const std::string truth_file = args->Get("truth-file", "");
  while (!g_stop) {
    if (!truth_file.empty()) {
      const nlohmann::json truth = live.WithSite([](sim::SimSite& s) { return Truth(s); });
      if (Status s = common::WriteFileAtomically(truth_file, truth.dump() + "\n"); !s.ok)
        return tools::Fail(kTool, s.message);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
  }
  (*naoqi)->Close();
  app.Disconnect();
  if (pair_thread.joinable()) pair_thread.join();
  return 0;
}

}  // namespace
}  // namespace holonav

int main(int argc, char** argv) {
  return holonav::tools::RunTool(holonav::kTool, [&] { return holonav::Main(argc, argv); });
}
