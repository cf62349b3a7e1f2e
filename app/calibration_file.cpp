// calibration_file.cpp: calibration.json to and from EmgCalibration.
#include "app/calibration_file.h"

#include "capture/io/text_fields.h"
#include "model/errors.h"

#include <fstream>
#include <sstream>

namespace sinew::app {
namespace {

nlohmann::json toJson(const CalibrationObjective& j) {
  return {{"total", j.total}, {"emg", j.emg}, {"reserve", j.reserve}, {"prior", j.prior}};
}

}  // namespace

nlohmann::json toJson(const CalibrationResult& r) {
  nlohmann::json gains = nlohmann::json::object(), dynamics = nlohmann::json::object(),
                 scales = nlohmann::json::object();
  for (const CalibrationParameter& p : r.parameters) {
    const nlohmann::json entry = {{"value", p.value},
                                  {"start", p.start},
                                  {"lower", p.lower},
                                  {"upper", p.upper},
                                  {"fixed", p.fixed}};
    if (p.kind == "gain") gains[p.name] = entry;
    if (p.kind == "tau_act" || p.kind == "tau_deact") dynamics[p.kind] = entry;
    if (p.kind == "force_scale") scales[p.name] = entry;
  }
  nlohmann::json j;
  j["gains"] = gains;
  j["activation_dynamics"] = dynamics;
  j["force_scales"] = scales;
  j["objective"] = {{"before", toJson(r.before)}, {"after", toJson(r.after)}};
  j["status"] = toString(r.status);
  j["message"] = r.message;
  j["algorithm"] = r.algorithm;
  j["evaluations"] = r.evaluations;
  j["seconds"] = r.seconds;
  return j;
}

EmgCalibration readCalibrationFile(const std::string& path, const Model& model) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open the calibration file");
  std::stringstream text;
  text << in.rdbuf();
  return parseCalibrationFile(text.str(), path, model);
}

EmgCalibration parseCalibrationFile(const std::string& text, const std::string& path,
                                    const Model& model) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path + ": not a JSON file (" + e.what() + ")");
  }
  // every value positive and plausible: a gain or scale of 1e300 passes "> 0" and then trips the
  // QP's assertions; the bounds are far outside any physiological calibration but catch a
  // corrupted or hand-edited file
  auto value = [&](const nlohmann::json& entry, const std::string& what, double lo, double hi) {
    if (!entry.is_object() || !entry.contains("value") || !entry["value"].is_number())
      throw InputError(path + ": " + what + " has no numeric 'value'");
    const double v = entry["value"].get<double>();
    if (!(v >= lo && v <= hi)) {
      std::ostringstream os;
      os << path << ": " << what << " is " << v << ", outside the plausible [" << lo << ", " << hi
         << "]";
      throw InputError(os.str());
    }
    return v;
  };
  const double kMaxGain = 1e9, kMinTau = 1e-4, kMaxTau = 10.0, kMaxScale = 1e3;
  for (const char* key : {"gains", "activation_dynamics", "force_scales"})
    if (!j.contains(key) || !j[key].is_object())
      throw InputError(path + ": no '" + key + "' object (is it a sinew calibrate output?)");
  EmgCalibration c;
  for (const auto& [channel, entry] : j["gains"].items()) {
    c.channels.push_back(channel);
    c.gains.conservativeResize(c.gains.size() + 1);
    c.gains[c.gains.size() - 1] =
        value(entry, "gain of channel '" + channel + "'", 1.0 / kMaxGain, kMaxGain);
  }
  const nlohmann::json& dyn = j["activation_dynamics"];
  c.dynamics.tauAct =
      value(dyn.value("tau_act", nlohmann::json()), "tau_act (s)", kMinTau, kMaxTau);
  c.dynamics.tauDeact =
      value(dyn.value("tau_deact", nlohmann::json()), "tau_deact (s)", kMinTau, kMaxTau);
  c.dynamics.validate();
  c.forceScale.setOnes(model.nm());
  for (const auto& [muscle, entry] : j["force_scales"].items()) {
    const int i = model.findMuscle(muscle);
    if (i < 0)
      throw InputError(
          path + ": force scale for muscle '" + muscle + "', which model '" + model.name() +
          "' does not have; nearest: " + io_detail::nearestNames(muscle, model.muscles().names));
    c.forceScale[i] =
        value(entry, "force scale of muscle '" + muscle + "'", 1.0 / kMaxScale, kMaxScale);
  }
  return c;
}

}  // namespace sinew::app
