// libFuzzer target: arbitrary bytes as a rosbridge message from a paired client, through the
// whole message path (JSON parse, op dispatch, PoseStamped / Plane / Mesh / String decoding,
// limits). It must never crash, throw out, or grow without bound.
//   ./run fuzz [seconds]   (built with clang: -DHOLONAV_FUZZ=ON)

#include <cstddef>
#include <cstdint>
#include <string>

#include "protocol/session.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace holonav::bridge;
  static const void* owner = nullptr;
  Access access;
  access.check_token = [](const std::string& t) { return t == "0123456789abcdef0123456789abcdef"; };
  access.exchange_code = [](const std::string&) -> holonav::Result<std::string> {
    return holonav::Error{"wrong pairing code"};
  };
  access.claim_device = [](const void* s) {
    owner = s;
    return true;
  };
  Session session(access, true);
  const std::string text(reinterpret_cast<const char*>(data), size);
  session.Handle(text, 0.0);
  // The same bytes as a topic's msg, so the decoders see arbitrary JSON too.
  for (const char* topic :
       {"/hololens/pose", "/hololens/floor", "/hololens/tracking", "/hololens/mesh"}) {
    session.Handle(std::string(R"({"op":"publish","topic":")") + topic + R"(","msg":)" + text + "}",
                   0.0);
  }
  session.Handle(R"({"op":"subscribe","topic":"/holonav/status","queue_length":2})", 0.0);
  session.Offer("/holonav/status", nlohmann::json{{"data", text.substr(0, 64)}}, 1.0);
  session.TakeOutgoing();
  session.TakeInbound();
  return 0;
}
