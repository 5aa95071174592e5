// holonav-calib: the off-line head <-> HoloLens calibration (method.md §2).
//   holonav-calib --method two-rotation|horizontal|auto --input log.json --output calibration.json
//   holonav-calib --hand hand.csv --eye eye.csv --output calibration.json
// Prints a summary and writes calibration.json atomically (an existing file is replaced only
// by a successful run). Exit status: 0 solved; 1 bad input or failure; 2 degenerate data
// (the message names what is unobservable and the motion that would fix it).

#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>

#include "calibration/calibrate.h"
#include "calibration/hand_eye_streams.h"
#include "common/atomic_file.h"
#include "geometry/rigid_transform.h"
#include "io/calibration_json.h"
#include "io/calibration_log_json.h"
#include "io/json_fields.h"
#include "tools/args.h"
#include "tools/tool_main.h"

namespace holonav {
namespace {

using nlohmann::json;

constexpr const char* kTool = "holonav-calib";
constexpr const char* kUsage =
    "usage:\n"
    "  holonav-calib --method two-rotation|horizontal|auto --input log.json --output "
    "calibration.json\n"
    "  holonav-calib --hand hand.csv --eye eye.csv [--eye-inverted yes|no|auto] --output "
    "calibration.json\n"
    "exit status: 0 solved, 1 bad input or failure, 2 degenerate data\n";

void PrintSummary(const calibration::CalibrationResult& r, const std::string& source) {
  const Eigen::Vector3d t = r.head_T_device.translation();
  const Eigen::Vector3d rv = geometry::ToRotationVector(geometry::RotationOf(r.head_T_device));
  const Eigen::Vector3d axis =
      rv.norm() > 0 ? Eigen::Vector3d(rv.normalized()) : Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d st = r.stddev_translation_m * 1000.0;
  const Eigen::Vector3d sr = r.stddev_rotation_rad * 1000.0;
  std::printf("HoloNav calibration (%s) from %s: %zu transitions, %zu height samples\n",
              calibration::MethodName(r.method), source.c_str(), r.transitions, r.height_samples);
  std::printf("  translation  x %8.2f ± %.2f mm   y %8.2f ± %.2f mm   z %8.2f ± %.2f mm\n",
              t.x() * 1000, st.x(), t.y() * 1000, st.y(), t.z() * 1000, st.z());
  std::printf("  rotation     %.3f deg about (%.4f, %.4f, %.4f)   std (%.2f, %.2f, %.2f) mrad\n",
              rv.norm() * 180.0 / M_PI, axis.x(), axis.y(), axis.z(), sr.x(), sr.y(), sr.z());
  // Each value in mm or mrad, by its name's unit suffix.
  auto print_terms = [](const std::map<std::string, double>& terms, const char* what) {
    for (const auto& [name, value] : terms) {
      const bool metres = name.size() > 2 && name.compare(name.size() - 2, 2, "_m") == 0;
      std::printf(" %s %.3f %s%s;", name.c_str(), value * 1000.0, metres ? "mm" : "mrad", what);
    }
  };
  std::printf("  residuals   ");
  print_terms(r.residual_rms, " RMS");
  if (!r.noise_sigma.empty()) {
    std::printf("\n  noise       ");
    print_terms(r.noise_sigma, "");
    std::printf(" (%d solve%s)", r.noise_rounds, r.noise_rounds == 1 ? "" : "s");
  }
  if (!r.noise_sigma_bound.empty()) {  // how well the log itself tells each sigma
    std::printf("\n  noise bound ");
    for (const auto& [name, bound] : r.noise_sigma_bound) {
      if (std::isfinite(bound))
        std::printf(" %s +-%.0f %%;", name.c_str(), 100.0 * bound);
      else
        std::printf(" %s not determined by this log;", name.c_str());
    }
  }
  std::printf("\n  status       ok (%d iterations, cost %.4g -> %.4g)\n", r.iterations,
              r.initial_cost, r.final_cost);
  for (const std::string& w : r.warnings) std::printf("  warning      %s\n", w.c_str());
}

int Write(const calibration::CalibrationResult& result, const json& input,
          const std::string& output) {
  const json out = io::CalibrationResultToJson(result, input, io::NowIso8601());
  if (Status s = common::WriteFileAtomically(output, out.dump(2) + "\n"); !s.ok)
    return tools::Fail(kTool, s.message);
  std::printf("wrote %s\n", output.c_str());
  return 0;
}

int FromLog(const tools::Args& args, const std::string& output) {
  auto input = args.Required("input");
  if (!input) return tools::Fail(kTool, input.error() + "\n" + kUsage);
  const std::string method_name = args.Get("method", "auto");
  calibration::Method method;
  if (method_name == "two-rotation") {
    method = calibration::Method::kTwoRotation;
  } else if (method_name == "horizontal") {
    method = calibration::Method::kHorizontal;
  } else if (method_name == "auto") {
    method = calibration::Method::kAuto;
  } else {
    return tools::Fail(
        kTool, "--method must be two-rotation, horizontal or auto, not \"" + method_name + "\"");
  }
  auto text = common::ReadFile(*input);
  if (!text) return tools::Fail(kTool, text.error());
  auto j = io::ParseJson(*text, *input);
  if (!j) return tools::Fail(kTool, j.error());
  auto log = io::CalibrationLogFromJson(*j);
  if (!log) return tools::Fail(kTool, *input + ": " + log.error());
  const calibration::CalibrationOutcome outcome = calibration::Calibrate(*log, method);
  if (!outcome.ok()) {
    if (outcome.failure == calibration::FailureKind::kDegenerate) {
      return tools::Fail(kTool, "degenerate data: " + outcome.message, 2);
    }
    return tools::Fail(kTool, *input + ": " + outcome.message);
  }
  PrintSummary(*outcome.result, *input);
  return Write(*outcome.result,
               {{"log", *input},
                {"stations", log->stations.size()},
                {"transitions", log->transitions.size()},
                {"requested_method", method_name}},
               output);
}

int FromStreams(const tools::Args& args, const std::string& output) {
  auto hand_path = args.Required("hand");
  auto eye_path = args.Required("eye");
  if (!hand_path || !eye_path)
    return tools::Fail(kTool, "--hand and --eye go together\n" + std::string(kUsage));
  auto hand_file = calibration::ReadPoseStreamCsv(*hand_path);
  if (!hand_file) return tools::Fail(kTool, hand_file.error());
  auto eye_file = calibration::ReadPoseStreamCsv(*eye_path);
  if (!eye_file) return tools::Fail(kTool, eye_file.error());
  for (auto [path, file] : {std::pair{*hand_path, &*hand_file}, std::pair{*eye_path, &*eye_file}}) {
    std::printf("%s: %zu poses over %.1f s (%zu lines out of order, %zu repeated stamps dropped)\n",
                path.c_str(), file->poses.size(), file->poses.back().t - file->poses.front().t,
                file->out_of_order, file->repeated);
  }
  const calibration::PoseStream* hand = &hand_file->poses;
  const calibration::PoseStream* eye = &eye_file->poses;
  calibration::StreamCalibrationOptions options;
  const std::string inverted = args.Get("eye-inverted", "auto");
  if (inverted == "yes") {
    options.eye_convention = calibration::EyeConvention::kTargetInEye;
  } else if (inverted == "no") {
    options.eye_convention = calibration::EyeConvention::kEyeInWorld;
  } else if (inverted != "auto") {
    return tools::Fail(kTool, "--eye-inverted must be yes, no or auto");
  }
  const calibration::StreamCalibration outcome =
      calibration::CalibrateFromStreams(*hand, *eye, options);
  if (!outcome.calibration.ok()) {
    const int status = outcome.calibration.failure == calibration::FailureKind::kDegenerate ? 2 : 1;
    return tools::Fail(kTool, outcome.calibration.message, status);
  }
  std::printf(
      "time offset %.4f s (eye clock minus hand clock; correlation %.3f), eye poses read as %s\n",
      outcome.time_offset_s, outcome.correlation,
      outcome.eye_convention == calibration::EyeConvention::kTargetInEye
          ? "target in eye (inverted)"
          : "eye in world");
  std::printf("%zu motion pairs selected, %zu rejected as outliers\n", outcome.pairs_used,
              outcome.pairs_rejected);
  PrintSummary(*outcome.calibration.result, *hand_path + " + " + *eye_path);
  return Write(*outcome.calibration.result,
               {{"hand", *hand_path},
                {"eye", *eye_path},
                {"time_offset_s", outcome.time_offset_s},
                {"pairs_used", outcome.pairs_used},
                {"pairs_rejected", outcome.pairs_rejected}},
               output);
}

int Main(int argc, char** argv) {
  auto args = tools::Args::Parse(
      argc, argv, 1, {"method", "input", "output", "hand", "eye", "eye-inverted"}, {"help"});
  if (!args) return tools::Fail(kTool, args.error() + "\n" + kUsage);
  if (args->Has("help") || argc == 1) {
    std::cout << kUsage;
    return argc == 1 ? 1 : 0;
  }
  auto output = args->Required("output");
  if (!output) return tools::Fail(kTool, output.error() + "\n" + kUsage);
  if (args->Has("hand") || args->Has("eye")) return FromStreams(*args, *output);
  return FromLog(*args, *output);
}

}  // namespace
}  // namespace holonav

int main(int argc, char** argv) {
  return holonav::tools::RunTool(holonav::kTool, [&] { return holonav::Main(argc, argv); });
}
