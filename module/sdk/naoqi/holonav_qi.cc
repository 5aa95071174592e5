#include "sdk/naoqi/holonav_qi.h"

#include <qi/anyobject.hpp>
#include <stdexcept>

#include "service/status_json.h"

namespace holonav::naoqi {

namespace {

void Check(const Status& s) {
  if (!s.ok) throw std::runtime_error(s.message);
}

template <class T>
T Value(Result<T> r) {
  if (!r) throw std::runtime_error(r.error());
  return std::move(r).value();
}

}  // namespace

HoloNavQi::HoloNavQi(service::HoloNavService& service) : service_(service) {}

void HoloNavQi::calibrate(const std::string& method) { Check(service_.Calibrate(method)); }
void HoloNavQi::cancelCalibration() { Check(service_.CancelCalibration()); }
std::string HoloNavQi::getCalibration() {
  return service::CalibrationToJson(service_.GetCalibration()).dump();
}
std::string HoloNavQi::getPairingCode() { return Value(service_.GetPairingCode()); }
std::string HoloNavQi::setInitialPose(float x, float y, float theta) {
  return service::AlignmentToJson(Value(service_.SetInitialPose(x, y, theta))).dump();
}
void HoloNavQi::navigateTo(float x, float y, float theta) {
  Check(service_.NavigateTo(x, y, theta));
}
void HoloNavQi::stop() { Check(service_.Stop()); }
std::vector<float> HoloNavQi::getRobotPositionInMap() {
  const Eigen::Vector3d p = Value(service_.GetRobotPositionInMap());
  return {static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())};
}
std::string HoloNavQi::getStatus() { return service::StatusToJson(service_.GetStatus()).dump(); }

// The method list is service/methods.h's kServiceMethods (the package test checks it).
QI_REGISTER_OBJECT(HoloNavQi, calibrate, cancelCalibration, getCalibration, getPairingCode,
                   setInitialPose, navigateTo, stop, getRobotPositionInMap, getStatus)

}  // namespace holonav::naoqi
