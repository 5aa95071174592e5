// The bridge's protocol core: ROS# / roslibjs message shapes, Unity -> REP-103, pairing.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include "common/atomic_file.h"
#include "common/secrets.h"
#include "geometry/rigid_transform.h"
#include "protocol/messages.h"
#include "protocol/pairing.h"
#include "protocol/rosapi.h"
#include "test_dir.h"

namespace holonav::bridge {
namespace {

using nlohmann::json;

TEST(Messages, UnityToRosAsRosSharpDoes) {
  // Unity: x right, y up, z forward (left-handed). REP-103: x forward, y left, z up.
  EXPECT_EQ(UnityToRos(Eigen::Vector3d(1, 2, 3)), Eigen::Vector3d(3, -1, 2));
  // A device looking along Unity's forward (z) with no rotation looks along ROS x.
  const Eigen::Quaterniond identity = UnityToRos(Eigen::Quaterniond::Identity());
  EXPECT_NEAR(geometry::AngleBetween(identity, Eigen::Quaterniond::Identity()), 0.0, 1e-12);
  // Turning left in Unity (a rotation about +y by -90 deg: left-handed) is a turn to the left
  // about ROS +z: the formula maps (x, y, z, w) to (-z, x, -y, w).
  const Eigen::Quaterniond unity(std::cos(-M_PI / 4), 0.0, std::sin(-M_PI / 4), 0.0);
  const Eigen::Quaterniond ros = UnityToRos(unity);
  EXPECT_NEAR(ros.z(), -unity.y(), 1e-12);
  EXPECT_NEAR((ros * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm(), 0.0, 1e-12);
}

TEST(Messages, PoseStampedInBothStampStylesAnyKeyOrderIntegers) {
  auto ros1 =
      PoseStampedFromJson(json::parse(R"({"pose": {"orientation": {"w": 1, "x": 0, "y": 0, "z": 0},
      "position": {"x": 1, "y": 2, "z": 3}}, "header": {"seq": 7, "stamp": {"secs": 100, "nsecs": 500000000},
      "frame_id": "holonav_unity"}, "extra": null})"));
  ASSERT_TRUE(ros1.ok()) << ros1.error();
  EXPECT_DOUBLE_EQ(ros1->stamp_s, 100.5);
  EXPECT_EQ(ros1->world_T_device.translation(), Eigen::Vector3d(3, -1, 2));
  auto ros2 =
      PoseStampedFromJson(json::parse(R"({"header": {"stamp": {"sec": 100, "nanosec": 250000000},
      "frame_id": "world"}, "pose": {"position": {"x": 1, "y": 2, "z": 3}, "orientation": {"x": 0, "y": 0, "z": 0, "w": 1}}})"));
  ASSERT_TRUE(ros2.ok()) << ros2.error();
  EXPECT_DOUBLE_EQ(ros2->stamp_s, 100.25);
  EXPECT_EQ(ros2->world_T_device.translation(), Eigen::Vector3d(1, 2, 3));  // already REP-103
  // Round trip through the outgoing form.
  auto back = PoseStampedFromJson(PoseStampedToJson(*ros2));
  ASSERT_TRUE(back.ok());
  EXPECT_NEAR(back->stamp_s, 100.25, 1e-9);
}

TEST(Messages, BadPosesAreErrorsNamingTheField) {
  EXPECT_EQ(PoseStampedFromJson(json::parse(R"({"pose": {}})")).error(), "msg.header: missing");
  EXPECT_NE(PoseStampedFromJson(
                json::parse(R"({"header": {"stamp": {"secs": 1, "nsecs": 2e9}}, "pose": {}})"))
                .error()
                .find("nsecs: not in [0, 1e9)"),
            std::string::npos);
  const auto zero_quaternion = PoseStampedFromJson(json::parse(R"({"header": {"stamp": {"secs": 1}},
      "pose": {"position": {"x": 0, "y": 0, "z": 0}, "orientation": {"x": 0, "y": 0, "z": 0, "w": 0}}})"));
  EXPECT_NE(zero_quaternion.error().find("quaternion norm"), std::string::npos);
  EXPECT_FALSE(PoseStampedFromJson(json::parse("[1, 2]")).ok());
  EXPECT_EQ(*TrackingFromJson(json::parse(R"({"data": "OrientationOnly"})")),
            TrackingState::kOrientationOnly);
  EXPECT_FALSE(TrackingFromJson(json::parse(R"({"data": "Lost"})")).ok());
}

TEST(Pairing, TokenPersistsWithMode0600AndCodesAreSingleUse) {
  const std::string path = holonav::testing::FreshTestDir() + "/holonav-token";
  std::remove(path.c_str());
  auto pairing = Pairing::Open({path, 300.0, 5});
  ASSERT_TRUE(pairing.ok()) << pairing.error();
  EXPECT_EQ(pairing->Token().size(), 32u);  // 128 bits
  struct stat st;
  ASSERT_EQ(::stat(path.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  auto reopened = Pairing::Open({path, 300.0, 5});
  ASSERT_TRUE(reopened.ok());
  EXPECT_EQ(reopened->Token(), pairing->Token());  // survives a restart

  const std::string code = *pairing->NewCode(0.0);
  EXPECT_EQ(code.size(), 6u);
  EXPECT_FALSE(pairing->ExchangeCode("10.0.0.7", "000000" == code ? "111111" : "000000", 1.0).ok());
  auto token = pairing->ExchangeCode("10.0.0.7", code, 2.0);
  ASSERT_TRUE(token.ok()) << token.error();
  EXPECT_EQ(*token, pairing->Token());
  EXPECT_FALSE(pairing->ExchangeCode("10.0.0.7", code, 3.0).ok());  // spent
  const std::string late = *pairing->NewCode(10.0);
  EXPECT_FALSE(pairing->ExchangeCode("10.0.0.8", late, 10.0 + 301.0).ok());  // expired
}

TEST(Secrets, AFileOthersCanReadIsRefusedWithTheFix) {
  const std::string dir = holonav::testing::FreshTestDir();
  const std::string path = dir + "/holonav-operator-key";
  auto key = common::LoadOrCreateSecret(path, 16, "the operator key");
  ASSERT_TRUE(key.ok()) << key.error();
  EXPECT_EQ(key->size(), 32u);
  EXPECT_EQ(*common::LoadOrCreateSecret(path, 16, "the operator key"), *key) << "kept";
  ASSERT_EQ(::chmod(path.c_str(), 0644), 0);
  const auto refused = common::LoadOrCreateSecret(path, 16, "the operator key");
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error().find("chmod 600 " + path), std::string::npos) << refused.error();
  EXPECT_NE(refused.error().find("mode 644"), std::string::npos) << refused.error();
  ASSERT_EQ(::chmod(path.c_str(), 0640), 0);
  EXPECT_FALSE(common::LoadOrCreateSecret(path, 16, "the operator key").ok()) << "group too";
  // The token file is held to the same rule.
  const std::string token = dir + "/holonav-token";
  ASSERT_TRUE(common::WriteFileAtomically(token, std::string(32, 'a') + "\n", 0604).ok);
  EXPECT_FALSE(Pairing::Open({token, 300.0, 5}).ok());
  // Random secrets differ (128 bits: a collision means a broken generator).
  EXPECT_NE(*common::RandomHex(16), *common::RandomHex(16));
  for (int i = 0; i < 200; ++i) EXPECT_LT(*common::RandomBelow(7), 7u);
}

TEST(Pairing, FailuresFromOneAddressAreRateLimited) {
  const std::string path = holonav::testing::FreshTestDir() + "/holonav-token-2";
  std::remove(path.c_str());
  auto pairing = Pairing::Open({path, 300.0, 5});
  ASSERT_TRUE(pairing.ok());
  for (int i = 0; i < 5; ++i)
    EXPECT_EQ(pairing->CheckToken("1.2.3.4", "wrong", i), AccessVerdict::kRefused);
  // The sixth try within the minute is refused unchecked, even with the right token.
  EXPECT_EQ(pairing->CheckToken("1.2.3.4", pairing->Token(), 10.0), AccessVerdict::kRateLimited);
  EXPECT_EQ(pairing->CheckToken("5.6.7.8", pairing->Token(), 10.0),
            AccessVerdict::kGranted);  // others unaffected
  EXPECT_EQ(pairing->CheckToken("1.2.3.4", pairing->Token(), 61.0),
            AccessVerdict::kGranted);  // a minute later
}

TEST(Pairing, ABrokenTokenFileIsAClearError) {
  const std::string path = holonav::testing::FreshTestDir() + "/holonav-token-bad";
  ASSERT_TRUE(common::WriteFileAtomically(path, "not a token", 0600).ok);
  auto pairing = Pairing::Open({path, 300.0, 5});
  ASSERT_FALSE(pairing.ok());
  EXPECT_NE(pairing.error().find("not a HoloNav secret"), std::string::npos) << pairing.error();
  EXPECT_NE(pairing.error().find(path), std::string::npos) << pairing.error();
}

}  // namespace
}  // namespace holonav::bridge

#include "protocol/session.h"

namespace holonav::bridge {
namespace {

Access TestAccess(const void** device_owner) {
  Access access;
  access.check_token = [](const std::string& t) { return t == "0123456789abcdef0123456789abcdef"; };
  access.exchange_code = [](const std::string& c) -> Result<std::string> {
    if (c == "424242") return std::string("0123456789abcdef0123456789abcdef");
    return Error{"wrong pairing code"};
  };
  access.claim_device = [device_owner](const void* s) {
    if (*device_owner && *device_owner != s) return false;
    *device_owner = s;
    return true;
  };
  return access;
}

std::string Pose(double secs, const std::string& frame = "holonav_unity") {
  return json{{"op", "publish"},
              {"topic", "/hololens/pose"},
              {"msg",
               {{"header", {{"stamp", {{"secs", secs}, {"nsecs", 0}}}, {"frame_id", frame}}},
                {"pose",
                 {{"position", {{"x", 1}, {"y", 2}, {"z", 3}}},
                  {"orientation", {{"x", 0}, {"y", 0}, {"z", 0}, {"w", 1}}}}}}}}
      .dump();
}

bool IsError(const std::vector<std::string>& replies, const std::string& needle) {
  for (const std::string& r : replies) {
    const json j = json::parse(r);
    if (j["op"] == "status" && j["level"] == "error" &&
        j["msg"].get<std::string>().find(needle) != std::string::npos)
      return true;
  }
  return false;
}

TEST(Session, UnpairedClientsMayNotPublishOrSubscribe) {
  const void* owner = nullptr;
  Session s(TestAccess(&owner), false);
  EXPECT_TRUE(IsError(s.Handle(Pose(1), 0), "not paired"));
  EXPECT_TRUE(
      IsError(s.Handle(R"({"op":"subscribe","topic":"/holonav/device_pose"})", 0), "not paired"));
  EXPECT_TRUE(IsError(s.Handle(R"({"op":"auth","token":"wrong"})", 0), "authentication failed"));
  EXPECT_TRUE(IsError(s.Handle(R"({"op":"auth","pairing_code":"000000"})", 0),
                      "pairing failed: wrong pairing code"))
      << "the app can say what went wrong";
  EXPECT_TRUE(
      s.Handle(R"({"op":"auth","token":"0123456789abcdef0123456789abcdef","id":"a1"})", 0).size() ==
      1);
  EXPECT_TRUE(s.Authorised());
  EXPECT_TRUE(s.Handle(Pose(1), 0).empty());
  EXPECT_EQ(s.TakeInbound().size(), 1u);
}

TEST(Session, APairingCodeIsExchangedForTheToken) {
  const void* owner = nullptr;
  Session s(TestAccess(&owner), false);
  const auto replies = s.Handle(R"({"id": 5, "pairing_code": "424242", "op": "auth"})", 0);
  ASSERT_EQ(replies.size(), 1u);
  const json reply = json::parse(replies[0]);
  EXPECT_EQ(reply["op"], "auth");
  EXPECT_EQ(reply["token"], "0123456789abcdef0123456789abcdef");
  EXPECT_EQ(reply["id"], 5);
  EXPECT_TRUE(s.Authorised());
}

TEST(Session, ConvertsUnityPosesAndRejectsBadInputButStaysUp) {
  const void* owner = nullptr;
  Session s(TestAccess(&owner), true);
  EXPECT_TRUE(
      s.Handle(
           R"({"op":"advertise","topic":"/hololens/pose","type":"geometry_msgs/msg/PoseStamped"})",
           0)
          .empty());
  EXPECT_TRUE(s.Handle(Pose(10), 0).empty());
  auto inbound = s.TakeInbound();
  ASSERT_EQ(inbound.size(), 1u);
  EXPECT_EQ(inbound[0].pose.world_T_device.translation(), Eigen::Vector3d(3, -1, 2));
  EXPECT_TRUE(IsError(s.Handle(Pose(9), 0), "not after the last one"));  // stamps going backwards
  EXPECT_TRUE(IsError(s.Handle("{not json", 0), "malformed"));
  EXPECT_TRUE(IsError(s.Handle(R"({"op":"teleport"})", 0), "unknown op"));
  EXPECT_TRUE(IsError(s.Handle(R"({"op":"publish","topic":"/robot/cmd_vel","msg":{}})", 0),
                      "unknown topic"));
  EXPECT_TRUE(IsError(
      s.Handle(R"({"op":"advertise","topic":"/hololens/pose","type":"std_msgs/String"})", 0),
      "carries"));
  const std::string nan_pose =
      R"({"op":"publish","topic":"/hololens/pose","msg":{"header":{"stamp":{"secs":20}},"pose":{"position":{"x":NaN}}}})";
  EXPECT_TRUE(IsError(s.Handle(nan_pose, 0), "malformed"));  // NaN is not JSON
  json big = json::parse(Pose(30));
  big["msg"]["pad"] = std::string(70 * 1024, 'x');
  EXPECT_TRUE(IsError(s.Handle(big.dump(), 0), "larger than 65536 bytes"));
  EXPECT_TRUE(s.Handle(Pose(31), 0).empty());  // a good client is still served
  EXPECT_EQ(s.TakeInbound().size(), 1u);
  EXPECT_EQ(s.Counters().backwards, 1u);
  EXPECT_EQ(s.Counters().oversized, 1u);
}

TEST(Session, InvalidUtf8InClientStringsIsRepliedToNotThrownOn) {
  // Found by the fuzzer: an op name with invalid UTF-8 made the error reply throw.
  const void* owner = nullptr;
  Session s(TestAccess(&owner), true);
  const std::string op = std::string(R"({"op":"x)") + "\xff\xfe" + R"("})";
  // json::parse refuses invalid UTF-8 in the input itself: a malformed-message error.
  EXPECT_TRUE(IsError(s.Handle(op, 0), "malformed"));
  // Valid JSON whose strings are escaped \u sequences of lone surrogates is also handled.
  EXPECT_NO_THROW(s.Handle(R"({"op":"\ud800"})", 0));
  EXPECT_NO_THROW(s.Offer("/holonav/status", json{{"data", std::string("\xff")}}, 0.0));
}

TEST(Session, OnlyOneDevicePublishesAtATime) {
  const void* owner = nullptr;
  Session a(TestAccess(&owner), true), b(TestAccess(&owner), true);
  EXPECT_TRUE(a.Handle(Pose(1), 0).empty());
  EXPECT_TRUE(IsError(b.Handle(Pose(1), 0), "another paired device"));
}

TEST(Session, SubscriptionsHonourThrottleAndQueueLength) {
  const void* owner = nullptr;
  Session s(TestAccess(&owner), true);
  EXPECT_TRUE(
      s.Handle(
           R"({"op":"subscribe","topic":"/holonav/device_pose","throttle_rate":100,"queue_length":3})",
           0)
          .empty());
  for (int i = 0; i < 20; ++i)
    s.Offer("/holonav/device_pose", json{{"i", i}}, 0.05 * i);  // 20 Hz offered
  const auto out = s.TakeOutgoing();
  ASSERT_EQ(out.size(), 3u);  // 10 Hz after throttling (every other offer), the last 3 kept
  const int a = json::parse(out[1])["msg"]["i"], b = json::parse(out[2])["msg"]["i"];
  EXPECT_GE(b, 17);
  EXPECT_GE(b - a, 2);
  EXPECT_GT(s.Counters().dropped_out, 0u);
  EXPECT_TRUE(
      IsError(s.Handle(R"({"op":"subscribe","topic":"/holonav/device_pose","queue_length":-1})", 0),
              "queue_length"));
  s.Offer("/holonav/status", json{{"data", "x"}}, 10.0);  // not subscribed
  EXPECT_TRUE(s.TakeOutgoing().empty());
}

// roslibjs' defaults (queue_length 0, throttle_rate 0) and rosbridge's other fields.
TEST(Session, RosbridgeDefaultsMeanNewestOnlyAndMessagesLeaveInOfferOrder) {
  const void* owner = nullptr;
  Session s(TestAccess(&owner), true);
  EXPECT_TRUE(s.Handle(R"({"op":"subscribe","id":"subscribe:/holonav/device_pose:1",
      "topic":"/holonav/device_pose","type":"geometry_msgs/PoseStamped","compression":"none",
      "throttle_rate":0,"queue_length":0,"fragment_size":null})",
                       0)
                  .empty());
  EXPECT_TRUE(
      s.Handle(R"({"op":"subscribe","topic":"/holonav/status","queue_length":2})", 0).empty());
  for (int i = 0; i < 5; ++i) {
    s.Offer("/holonav/device_pose", json{{"i", i}}, 0.0);
    s.Offer("/holonav/status", json{{"i", 10 + i}}, 0.0);
  }
  EXPECT_EQ(s.Pending(), 3u) << "queue_length 0: the newest pose; 2: the newest two statuses";
  std::vector<int> order;
  while (auto m = s.TakeNext()) order.push_back(json::parse(*m)["msg"]["i"]);
  EXPECT_EQ(order, (std::vector<int>{13, 4, 14})) << "oldest offered first";
}

}  // namespace
}  // namespace holonav::bridge

namespace holonav::bridge {
namespace {

// The frame rule, byte for byte as each client sends it: stock ROS#'s PoseStampedPublisher
// converts Unity -> REP-103 itself and stamps frame_id "Unity" (Newtonsoft's serialisation of
// its Publication, "id" null included); HoloNav's companion app sends Unity's raw values with
// frame_id "holonav_unity". The same physical pose (1, 2, 3) in Unity, turned 90 degrees left,
// must come out the same.
TEST(FrameRule, RosSharpAndTheCompanionAppReadTheSame) {
  const std::string ros_sharp =
      R"({"op":"publish","id":null,"topic":"/hololens/pose","msg":{"header":{"seq":0,)"
      R"("stamp":{"secs":1702560000,"nsecs":123456789},"frame_id":"Unity"},"pose":{"position":)"
      R"({"x":3.0,"y":-1.0,"z":2.0},"orientation":{"x":-0.0,"y":0.0,"z":0.7071067811865476,)"
      R"("w":0.7071067811865476}}}})";
  const std::string companion =
      R"({"op":"publish","topic":"/hololens/pose","msg":{"header":{"stamp":{"secs":1702560001,)"
      R"("nsecs":123456789},"frame_id":"holonav_unity"},"pose":{"position":{"x":1.0,"y":2.0,)"
      R"("z":3.0},"orientation":{"x":0.0,"y":-0.7071067811865476,"z":0.0,)"
      R"("w":0.7071067811865476}}}})";
  Eigen::Isometry3d read[2];
  const std::string* texts[] = {&ros_sharp, &companion};
  for (int i = 0; i < 2; ++i) {
    const void* owner = nullptr;
    Session s(TestAccess(&owner), true);
    const auto replies = s.Handle(*texts[i], 0);
    ASSERT_TRUE(replies.empty()) << replies.front();
    const auto in = s.TakeInbound();
    ASSERT_EQ(in.size(), 1u);
    read[i] = in[0].pose.world_T_device;
  }
  EXPECT_LT((read[0].translation() - Eigen::Vector3d(3, -1, 2)).norm(), 1e-12);
  EXPECT_LT((read[1].translation() - read[0].translation()).norm(), 1e-12);
  EXPECT_LT(geometry::AngleBetween(Eigen::Quaterniond(read[0].rotation()),
                                   Eigen::Quaterniond(read[1].rotation())),
            1e-9);
  // Turned left: the device's forward (ROS x) now points along the world's +y.
  EXPECT_LT((read[1].rotation() * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm(),
            1e-9);
}

TEST(Messages, Ros2StampsReplaceRos1OnesEverywhereAndHeadersLoseSeq) {
  const json path = PathToJson(12.5, {Eigen::Vector2d(1, 2)});
  const json ros2 = ToRos2Stamps(path);
  EXPECT_EQ(ros2["header"]["stamp"], (json{{"sec", 12}, {"nanosec", 500000000}}));
  EXPECT_EQ(ros2["poses"][0]["header"]["stamp"]["sec"], 12);
  json with_seq = {
      {"header", {{"seq", 4}, {"stamp", {{"secs", 1}, {"nsecs", 2}}}, {"frame_id", "m"}}},
      {"seq", 9}};
  const json out = ToRos2Stamps(with_seq);
  EXPECT_FALSE(out["header"].contains("seq"));
  EXPECT_EQ(out["seq"], 9) << "a field named seq outside a header stays";
}

TEST(Rosapi, DefinitionsCarryEveryDependencyAndUnknownServicesAreErrors) {
  const std::string grid = MessageDefinition("nav_msgs/OccupancyGrid");
  for (const char* dep : {"MSG: std_msgs/Header", "MSG: nav_msgs/MapMetaData",
                          "MSG: geometry_msgs/Pose", "MSG: geometry_msgs/Quaternion"})
    EXPECT_NE(grid.find(dep), std::string::npos) << dep;
  for (const auto& [topic, type] : BridgeTopics())
    EXPECT_FALSE(MessageDefinition(type).empty()) << topic << " " << type;
  EXPECT_EQ((*CallRosapi("/rosapi/topic_type", {{"topic", "/nowhere"}}, 0))["type"], "");
  EXPECT_FALSE(CallRosapi("/rosapi/topic_type", {{"topic", 5}}, 0).ok());
  EXPECT_NE(CallRosapi("/rosapi/get_param", {}, 0).error().find("no service /rosapi/get_param"),
            std::string::npos);
  const json time = *CallRosapi("/rosapi/get_time", {}, 12.25);
  EXPECT_EQ(time["time"], (json{{"secs", 12}, {"nsecs", 250000000}}));
  // Through a session: roslibjs 2 names services without the leading slash.
  const void* owner = nullptr;
  Session s(TestAccess(&owner), true);
  const json answer = json::parse(
      s.Handle(R"({"op":"call_service","id":"c1","service":"rosapi/topics","args":{}})", 0).at(0));
  EXPECT_EQ(answer["op"], "service_response");
  EXPECT_EQ(answer["id"], "c1");
  EXPECT_EQ(answer["result"], true);
  const json failed =
      json::parse(s.Handle(R"({"op":"call_service","id":"c2","service":"/x"})", 0).at(0));
  EXPECT_EQ(failed["result"], false);
  EXPECT_TRUE(failed["values"].is_string());
  Session unpaired(TestAccess(&owner), false);
  EXPECT_TRUE(IsError(unpaired.Handle(R"({"op":"call_service","service":"/rosapi/topics"})", 0),
                      "not paired"));
}

}  // namespace
}  // namespace holonav::bridge
