// holonav-bench-naoqi: what a motion command costs over a qi session (remote mode) against the
// same call in process, on loopback. The robot is the live simulated Pepper (sdk/sim/live_sim.h)
// behind the fake NAOqi services (sdk/naoqi/fake_naoqi.h); the adapter (sdk/naoqi/naoqi_robot.h)
// calls them through a real qi session on 127.0.0.1, as `holonav --robot tcp://...` does.
//   holonav-bench-naoqi [--calls N]
// Per call: median, p95 and p99 in microseconds, and the ratio qi / in process. "robot sample"
// is what the service asks each robot period (10 ms): getTransform("Head") and getRobotPosition.
// Loopback leaves out the network: on Wi-Fi add its round trip (docs/naoqi.md).

#include <chrono>
#include <cstdio>
#include <functional>
#include <qi/log.hpp>
#include <string>

#include "sdk/naoqi/fake_naoqi.h"
#include "sdk/naoqi/naoqi_robot.h"
#include "sdk/sim/live_sim.h"
#include "stats.h"

namespace {

using holonav::bench::Percentile;

std::vector<double> Time(int calls, const std::function<void()>& call) {
  std::vector<double> us;
  us.reserve(static_cast<std::size_t>(calls));
  for (int i = 0; i < calls; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    call();
    us.push_back(
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
  }
  return us;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace holonav;
  qi::log::setLogLevel(qi::LogLevel_Error);  // qi's service-directory chatter off the table
  int calls = 2000;
  for (int i = 1; i + 1 < argc; ++i) {
    if (std::string(argv[i]) == "--calls") calls = std::max(10, std::atoi(argv[i + 1]));
  }
  auto site = sim::SimSite::Create(
      std::string(HOLONAV_SHARED_DATA) + "/maps/willow-2010-02-18-0.10.yaml", {});
  if (!site) {
    std::fprintf(stderr, "holonav-bench-naoqi: %s\n", site.error().c_str());
    return 1;
  }
  sim::LiveSim live(std::move(site).value());
  auto fake = naoqi::FakeNaoqi::Start({live.Motion(), live.Memory(), live.Tablet()});
  if (!fake) {
    std::fprintf(stderr, "holonav-bench-naoqi: %s\n", fake.error().c_str());
    return 1;
  }
  naoqi::NaoqiLink link((*fake)->Url());
  if (Status s = link.Connect(); !s.ok) {
    std::fprintf(stderr, "holonav-bench-naoqi: %s\n", s.message.c_str());
    return 1;
  }
  naoqi::NaoqiMotion remote(link);
  sdk::Motion& local = live.Motion();

  struct Case {
    const char* name;
    std::function<void(sdk::Motion&)> call;
  };
  const std::vector<Case> cases = {
      {"getAngles(HeadYaw, HeadPitch)",
       [](sdk::Motion& m) {
         (void)m.getAngles({"HeadYaw", "HeadPitch"}, true);
       }},
      {"getTransform(Head)",
       [](sdk::Motion& m) { (void)m.getTransform("Head", sdk::Space::kRobot, true); }},
      {"move(vx, vy, wz)", [](sdk::Motion& m) { m.move(0.0, 0.0, 0.0); }},
      {"stopMove()", [](sdk::Motion& m) { m.stopMove(); }},
      {"robot sample (getTransform + getRobotPosition)",
       [](sdk::Motion& m) {
         (void)m.getTransform("Head", sdk::Space::kRobot, true);
         (void)m.getRobotPosition(true);
       }},
  };
  std::printf(
      "## NAOqi calls over qi on loopback vs in process (holonav-bench-naoqi --calls %d)\n\n",
      calls);
  std::printf(
      "| call | in process median / p95 (us) | qi median / p95 / p99 (us) | median ratio |\n");
  std::printf("|---|---|---|---|\n");
  for (const Case& c : cases) {
    (void)Time(50, [&] { c.call(remote); });  // warm up the session
    const auto in_process = Time(calls, [&] { c.call(local); });
    const auto over_qi = Time(calls, [&] { c.call(remote); });
    const double ratio = Percentile(over_qi, 0.5) / Percentile(in_process, 0.5);
    std::printf("| %s | %.1f / %.1f | %.0f / %.0f / %.0f | %.0fx |\n", c.name,
                Percentile(in_process, 0.5), Percentile(in_process, 0.95), Percentile(over_qi, 0.5),
                Percentile(over_qi, 0.95), Percentile(over_qi, 0.99), ratio);
  }
  link.Close();
  return 0;
}
