#pragma once
// Fake NAOqi: ALMotion, ALMemory and ALTabletService as qi services in a real qi session (a
// standalone service directory on tcp://127.0.0.1:PORT), with NAOqi 2.5's method names and
// argument types, backed by HoloNav's SDK interfaces (a recording double in the adapter's
// tests, the live simulated Pepper in holonav-fake-naoqi). NAOqi's own modules take ALValue
// parameters, which qi exposes as dynamic values ("m"); so do these, and they accept what
// NAOqi accepts there (a name or a list of names, a number or a list of numbers). Every call
// is logged with the qi signature of what arrived, so that tests see the adapter's types.
// Threading: the services are multi-threaded qi objects (a blocking moveTo does not hold up
// getAngles), as NAOqi's are; the backends must be thread-safe (sim::LiveSim's are).
// What is not faked: authentication (NAOqi 2.5 has none on 9559), the other modules, ALValue's
// binary type; see docs/naoqi.md.

#include <memory>
#include <mutex>
#include <qi/session.hpp>
#include <string>
#include <vector>

#include "common/result.h"
#include "sdk/memory.h"
#include "sdk/motion.h"
#include "sdk/tablet.h"

namespace holonav::naoqi {

/// One call as it arrived: "ALMotion.setAngles" and its arguments' qi signatures, e.g.
/// {"[s]", "[f]", "f"} (a list of strings, a list of floats, a float).
struct FakeCall {
  std::string method;
  std::vector<std::string> arguments;
};

class FakeNaoqi {
 public:
  struct Backend {
    sdk::Motion& motion;
    sdk::Memory& memory;
    sdk::Tablet& tablet;
  };
  /// Listens on `listen_url` (port 0: a free one) and registers the three services.
  static Result<std::unique_ptr<FakeNaoqi>> Start(
      Backend backend, const std::string& listen_url = "tcp://127.0.0.1:0");
  ~FakeNaoqi();

  /// The URL clients connect to (tcp://127.0.0.1:PORT).
  std::string Url() const;
  std::vector<FakeCall> Calls() const;
  void ClearCalls();
  /// NAOqi goes away: the session closes (clients see a disconnection).
  void Close();

  struct Impl;  // the session and the service objects (fake_naoqi.cc)

 private:
  explicit FakeNaoqi(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace holonav::naoqi
