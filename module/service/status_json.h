#pragma once
// The service's status as JSON (HoloNav/Status, /holonav/status, GET /api/state); the layout
// is documented in docs/api.md. Poses are [x, y, yaw] (m, m, rad); NaN becomes null.

#include <nlohmann/json.hpp>

#include "service/service_status.h"

namespace holonav::service {

nlohmann::json StatusToJson(const ServiceStatus& status);
nlohmann::json CalibrationToJson(const CalibrationStatus& calibration);
nlohmann::json AlignmentToJson(const AlignmentStatus& alignment);

}  // namespace holonav::service
