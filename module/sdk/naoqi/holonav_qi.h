#pragma once
// The HoloNav service's qi face: the object registered with NAOqi as "HoloNav", so that
// Choregraphe's Python boxes call it through session.service("HoloNav"). Its methods are
// service/methods.h's kServiceMethods, with NAOqi's types (float arguments, JSON text results);
// each error Status becomes a qi error (a Python RuntimeError carrying the message), never a
// crash. Registered with QI_REGISTER_OBJECT in holonav_qi.cc (inside this namespace: libqi
// 2.5's macro pastes the class name into an identifier).

#include <string>
#include <vector>

#include "common/result.h"
#include "service/holonav_service.h"

namespace holonav::naoqi {

class HoloNavQi {
 public:
  /// Defined in holonav_qi.cc, beside the registration, so that whoever makes one links the
  /// registration too (a static library drops an object file nothing refers to).
  explicit HoloNavQi(service::HoloNavService& service);

  void calibrate(const std::string& method);
  void cancelCalibration();
  std::string getCalibration();
  std::string getPairingCode();
  std::string setInitialPose(float x, float y, float theta);
  void navigateTo(float x, float y, float theta);
  void stop();
  std::vector<float> getRobotPositionInMap();
  std::string getStatus();

 private:
  service::HoloNavService& service_;
};

}  // namespace holonav::naoqi
