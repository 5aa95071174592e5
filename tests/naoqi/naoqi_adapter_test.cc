// The libqi adapter (sdk/naoqi/) against fake NAOqi services in a real qi session on loopback:
// the fake ALMotion / ALMemory / ALTabletService (sdk/naoqi/fake_naoqi.h) are backed by the live
// simulated Pepper (sdk/sim/live_sim.h), so each adapter call is checked twice: by the qi
// method and argument types that reached the fake, and by what the robot did. Then the HoloNav
// service registered on the session, called by a second qi client; then the session lost and
// made again. Every wait is on a condition (with a generous deadline), never on the clock.

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <qi/anyobject.hpp>
#include <qi/session.hpp>
#include <thread>

#include "../unit/test_dir.h"
#include "geometry/rigid_transform.h"
#include "sdk/base_sensors.h"
#include "sdk/naoqi/fake_naoqi.h"
#include "sdk/naoqi/holonav_qi.h"
#include "sdk/naoqi/naoqi_robot.h"
#include "sdk/sim/live_sim.h"
#include "service/holonav_service.h"
#include "service/sim_service.h"
#include "service/status_json.h"

namespace holonav::naoqi {
namespace {

const std::string kWillow = std::string(HOLONAV_SHARED_DATA) + "/maps/willow-2010-02-18-0.10.yaml";

bool WaitFor(const std::function<bool()>& done, double timeout_s = 60.0) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (!done()) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

/// A live simulated Pepper behind fake NAOqi, and the adapter connected to it.
struct Fixture {
  Fixture() {
    auto site = sim::SimSite::Create(kWillow, {});
    EXPECT_TRUE(site.ok()) << site.error();
    live = std::make_unique<sim::LiveSim>(std::move(site).value());
    StartNaoqi("tcp://127.0.0.1:0");
    link = std::make_unique<NaoqiLink>(naoqi->Url());
    const Status connected = link->Connect();
    EXPECT_TRUE(connected.ok) << connected.message;
    motion = std::make_unique<NaoqiMotion>(*link);
    memory = std::make_unique<NaoqiMemory>(*link);
    tablet = std::make_unique<NaoqiTablet>(*link);
  }
  ~Fixture() {
    link->Close();
    naoqi.reset();
  }
  void StartNaoqi(const std::string& url) {
    auto started = FakeNaoqi::Start({live->Motion(), live->Memory(), live->Tablet()}, url);
    ASSERT_TRUE(started.ok()) << started.error();
    naoqi = std::move(started).value();
  }
  /// The last call the fake received, as "method(sig, sig, ...)".
  std::string LastCall() {
    const auto calls = naoqi->Calls();
    if (calls.empty()) return "(none)";
    std::string s = calls.back().method + "(";
    for (std::size_t i = 0; i < calls.back().arguments.size(); ++i)
      s += (i ? ", " : "") + calls.back().arguments[i];
    return s + ")";
  }
  sim::SimPepper& Pepper(sim::SimSite& s) { return s.World().pepper; }

  std::unique_ptr<sim::LiveSim> live;
  std::unique_ptr<FakeNaoqi> naoqi;
  std::unique_ptr<NaoqiLink> link;
  std::unique_ptr<NaoqiMotion> motion;
  std::unique_ptr<NaoqiMemory> memory;
  std::unique_ptr<NaoqiTablet> tablet;
};

TEST(NaoqiMotion, EveryCallIsTheAlMotionMethodWithNaoqiTypes) {
  Fixture f;
  f.motion->wakeUp();
  EXPECT_EQ(f.LastCall(), "ALMotion.wakeUp()");
  EXPECT_TRUE(f.motion->robotIsWakeUp());
  EXPECT_EQ(f.LastCall(), "ALMotion.robotIsWakeUp()");
  f.motion->setStiffnesses({"Head"}, {1.0});
  EXPECT_EQ(f.LastCall(), "ALMotion.setStiffnesses([s], [f])");

  f.motion->setAngles({"HeadYaw", "HeadPitch"}, {0.2, -0.1}, 0.3);
  EXPECT_EQ(f.LastCall(), "ALMotion.setAngles([s], [f], f)");
  // setAngles does not block: the commands get there.
  std::vector<double> commanded;
  EXPECT_TRUE(WaitFor([&] {
    commanded = f.motion->getAngles({"HeadYaw", "HeadPitch"}, false);
    return commanded.size() == 2 && std::abs(commanded[0] - 0.2) < 1e-3 &&
           std::abs(commanded[1] + 0.1) < 1e-3;
  })) << commanded.size();
  EXPECT_EQ(f.LastCall(), "ALMotion.getAngles([s], b)");

  f.motion->angleInterpolationWithSpeed({"HeadYaw"}, {0.3}, 0.5);  // blocks until there
  EXPECT_EQ(f.LastCall(), "ALMotion.angleInterpolationWithSpeed([s], [f], f)");
  const double yaw =
      f.live->WithSite([&](sim::SimSite& s) { return f.Pepper(s).TrueJoints()[sim::kHeadYaw]; });
  EXPECT_NEAR(yaw, 0.3, 2e-3);

  f.motion->angleInterpolation({"HeadYaw"}, {{0.1, 0.0}}, {{0.3, 0.6}}, true);
  EXPECT_EQ(f.LastCall(), "ALMotion.angleInterpolation([s], [[f]], [[f]], b)");
  f.motion->killTasksUsingResources({"Head"});
  EXPECT_EQ(f.LastCall(), "ALMotion.killTasksUsingResources([s])");

  const auto before = f.live->WithSite([&](sim::SimSite& s) { return f.Pepper(s).TrueMapTFoot(); });
  EXPECT_TRUE(f.motion->moveTo(0.2, 0.0, 0.0));  // blocks until there
  EXPECT_EQ(f.LastCall(), "ALMotion.moveTo(f, f, f)");
  const auto after = f.live->WithSite([&](sim::SimSite& s) { return f.Pepper(s).TrueMapTFoot(); });
  EXPECT_NEAR((before.inverse(Eigen::Isometry) * after).translation().x(), 0.2, 0.02);

  f.motion->move(0.1, 0.0, 0.2);
  EXPECT_EQ(f.LastCall(), "ALMotion.move(f, f, f)");
  EXPECT_TRUE(f.motion->moveIsActive());
  EXPECT_EQ(f.LastCall(), "ALMotion.moveIsActive()");
  f.motion->stopMove();
  EXPECT_EQ(f.LastCall(), "ALMotion.stopMove()");

  // Readings equal the robot's own (float precision).
  const std::vector<double> position = f.motion->getRobotPosition(true);
  EXPECT_EQ(f.LastCall(), "ALMotion.getRobotPosition(b)");
  const std::vector<double> velocity = f.motion->getRobotVelocity();
  EXPECT_EQ(f.LastCall(), "ALMotion.getRobotVelocity()");
  EXPECT_EQ(velocity.size(), 3u);
  const std::vector<double> head = f.motion->getTransform("Head", sdk::Space::kRobot, true);
  EXPECT_EQ(f.LastCall(), "ALMotion.getTransform(s, i, b)");
  ASSERT_EQ(head.size(), 16u);
  const auto direct = f.live->WithSite([&](sim::SimSite& s) {
    return std::make_pair(f.Pepper(s).getRobotPosition(true),
                          f.Pepper(s).getTransform("Head", sdk::Space::kRobot, false));
  });
  ASSERT_EQ(position.size(), 3u);
  // The robot moves on between the two readings (it was stopping): centimetres at most.
  EXPECT_NEAR(position[0], direct.first[0], 0.02);
  EXPECT_NEAR(position[1], direct.first[1], 0.02);
  EXPECT_DOUBLE_EQ(head[15], 1.0);
  EXPECT_NEAR(head[11], direct.second[11], 0.01);  // the head's height above the foot
  f.motion->rest();
  EXPECT_EQ(f.LastCall(), "ALMotion.rest()");
}

TEST(NaoqiMotion, ABlockingCallDoesNotHoldUpOthersAndErrorsArriveAsExceptions) {
  Fixture f;
  f.motion->wakeUp();
  std::atomic<bool> done{false};
  std::thread nod([&] {
    f.motion->angleInterpolationWithSpeed({"HeadPitch"}, {0.4}, 0.02);  // a slow nod (~2 s)
    done = true;
  });
  // While it moves: readings, and a stop of the head's tasks that ends it early.
  ASSERT_TRUE(WaitFor([&] { return f.motion->getAngles({"HeadPitch"}, true).at(0) > 0.02; }));
  EXPECT_FALSE(done);
  f.motion->killTasksUsingResources({"Head"});
  ASSERT_TRUE(WaitFor([&] { return done.load(); }));
  nod.join();
  EXPECT_LT(f.motion->getAngles({"HeadPitch"}, false).at(0), 0.39);

  try {
    f.motion->getAngles({"NoSuchJoint"}, true);
    ADD_FAILURE() << "an unknown joint must be an error";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("NoSuchJoint"), std::string::npos) << e.what();
  }
}

TEST(NaoqiMemory, EventsArriveIntactWithMapsListsBoolsIntsAndStrings) {
  Fixture f;
  std::mutex mutex;
  std::vector<nlohmann::json> received;
  auto subscription = f.memory->subscriber("Test/Event", [&](const sdk::MemoryValue& v) {
    std::lock_guard<std::mutex> lock(mutex);
    received.push_back(v);
  });
  EXPECT_EQ(f.LastCall(), "ALMemory.subscriber(s)");
  const std::vector<nlohmann::json> values = {
      true,
      false,
      42,
      -7,
      5000000000LL,
      0.25,
      "text",
      nlohmann::json::array({1, 2.5, "x", true}),
      {{"reached", true},
       {"x", 1.5},
       {"reason", "goal reached"},
       {"list", {1, 2, 3}},
       {"nested", {{"a", {{"b", false}}}}}},
      nullptr,
  };
  for (const auto& v : values) f.memory->raiseEvent("Test/Event", v);
  ASSERT_TRUE(WaitFor([&] {
    std::lock_guard<std::mutex> lock(mutex);
    return received.size() == values.size();
  }));
  {
    // Each value exactly once and intact, its type too (a bool stays a bool: the dump tells
    // true from 1). Not in order: qi runs a signal's callbacks asynchronously, and under load
    // two of them can overtake each other (seen: 1 run in 5 with three CPU hogs).
    std::lock_guard<std::mutex> lock(mutex);
    std::vector<std::string> got, sent;
    for (const auto& v : received) got.push_back(v.dump());
    for (const auto& v : values) sent.push_back(v.dump());
    std::sort(got.begin(), got.end());
    std::sort(sent.begin(), sent.end());
    EXPECT_EQ(got, sent);
  }
  // What reached ALMemory: a bool as qi's bool, a map as a map.
  f.memory->raiseEvent("Test/Event", true);
  EXPECT_EQ(f.LastCall(), "ALMemory.raiseEvent(s, b)");
  f.memory->raiseEvent("Test/Event", {{"k", 1}});
  EXPECT_EQ(f.LastCall(), "ALMemory.raiseEvent(s, {si})");

  f.memory->insertData("Test/Key", {{"a", {1, 2}}, {"b", "c"}});
  EXPECT_EQ(f.memory->getData("Test/Key"), (nlohmann::json{{"a", {1, 2}}, {"b", "c"}}));
  EXPECT_THROW(f.memory->getData("Test/NoSuchKey"), std::out_of_range);

  // A destroyed subscriber hears nothing more.
  ASSERT_TRUE(WaitFor([&] {
    std::lock_guard<std::mutex> lock(mutex);
    return received.size() == values.size() + 2;
  }));
  std::atomic<bool> other{false};
  auto marker = f.memory->subscriber("Test/Other", [&](const sdk::MemoryValue&) { other = true; });
  subscription.reset();
  f.memory->raiseEvent("Test/Event", 1);
  f.memory->raiseEvent("Test/Other", 1);  // raised after: heard once the first had its chance
  ASSERT_TRUE(WaitFor([&] { return other.load(); }));
  std::lock_guard<std::mutex> lock(mutex);
  EXPECT_EQ(received.size(), values.size() + 2);
}

TEST(NaoqiMemory, TheBaseLasersAndSonarsComeInOneGetListData) {
  Fixture f;
  // The simulated robot writes its lasers and sonars as the DCM does; the adapter reads all 92
  // values in one ALMemory.getListData, as naoqi_driver does.
  const Result<std::vector<double>> values = sdk::ReadBaseSensorValues(*f.memory);
  ASSERT_TRUE(values.ok()) << values.error();
  EXPECT_EQ(f.LastCall(), "ALMemory.getListData(92 keys)");
  const auto scan = sdk::DecodeBaseScan(*values, {});
  ASSERT_TRUE(scan.ok()) << scan.error();
  EXPECT_GT(scan->laser_returns, 0);  // willow's corridor walls, within 3 m
  EXPECT_THROW(f.memory->getListData({"Device/NoSuchKey"}), std::out_of_range);
}

TEST(NaoqiTablet, ShowsHidesAndNamesTheRobot) {
  Fixture f;
  EXPECT_TRUE(f.tablet->showWebview("http://198.18.0.1:8080/#key=00"));
  EXPECT_EQ(f.LastCall(), "ALTabletService.showWebview(s)");
  EXPECT_EQ(f.live->WithSite([](sim::SimSite& s) { return s.World().tablet.ShownUrl(); }),
            "http://198.18.0.1:8080/#key=00");
  EXPECT_EQ(f.tablet->robotIp(), "127.0.0.1");
  EXPECT_TRUE(f.tablet->hideWebview());
  EXPECT_EQ(f.LastCall(), "ALTabletService.hideWebview()");
}

/// The service on the adapter (as `holonav --robot` runs it), registered as "HoloNav".
struct ServiceFixture : Fixture {
  ServiceFixture() {
    dir = holonav::testing::FreshTestDir("naoqi_service");
    service::ServiceOptions options;
    options.map_yaml = kWillow;
    options.calibration_path = dir + "/calibration.json";
    service::Robot robot{*motion,
                         *memory,
                         *tablet,
                         clock,
                         [this] {
                           try {
                             motion->stopMove();
                           } catch (const std::exception&) {
                           }
                         },
                         nullptr};
    auto created = service::HoloNavService::Create(robot, options);
    EXPECT_TRUE(created.ok()) << created.error();
    holonav = std::move(created).value();
    face = std::make_unique<HoloNavQi>(*holonav);
    Register();
    loop = std::thread([this] { holonav->Run(stop); });
  }
  ~ServiceFixture() {
    stop = true;
    loop.join();
  }
  void Register() {
    qi::AnyObject object(boost::shared_ptr<HoloNavQi>(face.get(), [](HoloNavQi*) {}));
    link->Session()->registerService("HoloNav", object).value(5000);
  }
  std::string dir;
  SteadyRobotClock clock;
  std::unique_ptr<service::HoloNavService> holonav;
  std::unique_ptr<HoloNavQi> face;
  std::atomic<bool> stop{false};
  std::thread loop;
};

/// Calls `method` on `object`; its result as JSON text, or "error: <message>".
template <class R, class... A>
std::string Call(qi::AnyObject& object, const std::string& method, A... args) {
  try {
    if constexpr (std::is_void_v<R>) {
      object.call<void>(method, args...);
      return "ok";
    } else if constexpr (std::is_same_v<R, std::string>) {
      return object.call<std::string>(method, args...);
    } else {
      return nlohmann::json(object.call<R>(method, args...)).dump();
    }
  } catch (const std::exception& e) {
    return std::string("error: ") + e.what();
  }
}

std::string Direct(const Status& s) { return s.ok ? "ok" : "error: " + s.message; }

TEST(NaoqiService, ASecondQiClientCallsEveryMethodAndGetsTheServicesAnswers) {
  ServiceFixture f;
  qi::SessionPtr client = qi::makeSession();
  client->connect(f.naoqi->Url()).value(5000);
  qi::AnyObject holonav = client->service("HoloNav").value(5000);
  // Every method of service/methods.h, each answer equal to the service's own.
  const std::string calibration = Call<std::string>(holonav, "getCalibration");
  EXPECT_EQ(calibration, service::CalibrationToJson(f.holonav->GetCalibration()).dump());
  EXPECT_EQ(nlohmann::json::parse(Call<std::string>(holonav, "getStatus")).at("state"),
            service::StatusToJson(f.holonav->GetStatus()).at("state"));
  EXPECT_EQ(Call<void>(holonav, "calibrate", std::string("sideways")),
            Direct(f.holonav->Calibrate("sideways")));
  EXPECT_NE(Call<void>(holonav, "calibrate", std::string("sideways")).find("unknown method"),
            std::string::npos);
  EXPECT_EQ(Call<void>(holonav, "calibrate", std::string("two-rotation")),
            Direct(f.holonav->Calibrate("two-rotation")));  // no HoloLens: refused
  EXPECT_EQ(Call<void>(holonav, "cancelCalibration"), Direct(f.holonav->CancelCalibration()));
  EXPECT_EQ(Call<std::string>(holonav, "getPairingCode"),
            "error: " + f.holonav->GetPairingCode().error());  // no bridge in this test
  EXPECT_EQ(Call<std::string>(holonav, "setInitialPose", 40.0f, 45.0f, 0.0f),
            "error: " + f.holonav->SetInitialPose(40.0f, 45.0f, 0.0f).error());
  EXPECT_EQ(Call<void>(holonav, "navigateTo", 41.0f, 45.0f, 0.0f),
            Direct(f.holonav->NavigateTo(41.0f, 45.0f, 0.0f)));
  EXPECT_EQ(Call<std::vector<float>>(holonav, "getRobotPositionInMap"),
            "error: " + f.holonav->GetRobotPositionInMap().error());
  EXPECT_EQ(Call<void>(holonav, "stop"), "ok");
  const std::string status = Call<std::string>(holonav, "getStatus");
  EXPECT_EQ(nlohmann::json::parse(status).at("state"), "waiting_for_device") << status;
  client->close();
}

TEST(NaoqiService, ALostSessionStopsTheServiceWhichReconnectsWhenNaoqiIsBack) {
  ServiceFixture f;
  std::atomic<int> lost{0};
  f.link->SetOnDisconnected([&](const std::string&) { ++lost; });
  std::atomic<int> events{0};
  auto subscription = f.memory->subscriber("Test/Back", [&](const sdk::MemoryValue&) { ++events; });
  ASSERT_TRUE(WaitFor([&] { return f.holonav->GetStatus().state == "waiting_for_device"; }));

  const std::string url = f.naoqi->Url();
  f.naoqi->Close();  // NAOqi dies
  ASSERT_TRUE(WaitFor([&] { return lost.load() == 1; }));
  EXPECT_THROW(f.motion->stopMove(), NaoqiUnavailable);
  ASSERT_TRUE(WaitFor([&] { return f.holonav->GetStatus().state == "robot_unavailable"; }));
  const service::ServiceStatus down = f.holonav->GetStatus();
  // A call in flight ("Session closed") or the next one ("not connected"): either says why.
  EXPECT_EQ(down.reason.rfind("the robot did not answer: ", 0), 0u) << down.reason;
  EXPECT_FALSE(f.holonav->NavigateTo(41.0, 45.0, 0.0).ok);

  f.StartNaoqi(url);  // NAOqi is back on the same port
  ASSERT_TRUE(f.link->Connect().ok);
  f.memory->Resubscribe();
  f.Register();
  ASSERT_TRUE(WaitFor([&] { return f.holonav->GetStatus().state != "robot_unavailable"; }));
  f.memory->raiseEvent("Test/Back", 1);  // the subscription was made again
  ASSERT_TRUE(WaitFor([&] { return events.load() == 1; }));
  // And a client finds HoloNav on the new session.
  qi::SessionPtr client = qi::makeSession();
  client->connect(url).value(5000);
  qi::AnyObject holonav = client->service("HoloNav").value(5000);
  EXPECT_EQ(nlohmann::json::parse(holonav.call<std::string>("getStatus")).at("state"),
            f.holonav->GetStatus().state);
  client->close();
}

}  // namespace
}  // namespace holonav::naoqi
