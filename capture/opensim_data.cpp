// opensim_data.cpp: ExternalLoads XML, bare data files as trials, OpenSim's coordinate filter.
#include "capture/opensim_data.h"

#include "capture/io/sto.h"
#include "capture/io/text_fields.h"
#include "capture/signal/butterworth.h"
#include "model/errors.h"

#include <tinyxml2.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

namespace sinew {
namespace {

namespace fs = std::filesystem;

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

std::string childText(const tinyxml2::XMLElement* e, const char* name) {
  const tinyxml2::XMLElement* c = e->FirstChildElement(name);
  return c && c->GetText() ? io_detail::trim(c->GetText()) : std::string();
}

std::string at(const std::string& file, const tinyxml2::XMLElement* e) {
  return file + ":" + std::to_string(e->GetLineNum());
}

/** First element called `name` anywhere below e (depth first), or nullptr. */
const tinyxml2::XMLElement* findDeep(const tinyxml2::XMLElement* e, const char* name) {
  for (const tinyxml2::XMLElement* c = e->FirstChildElement(); c; c = c->NextSiblingElement()) {
    if (std::string(c->Name()) == name) return c;
    if (const tinyxml2::XMLElement* d = findDeep(c, name)) return d;
  }
  return nullptr;
}

/** Model-ordered coordinates from a bare .mot/.sto, in rad or m. */
TimeSeries loadBareCoordinates(const std::string& file, const Model& model,
                               std::vector<std::string>* warnings) {
  TimeSeries raw = readSto(file);
  if (!raw.findHeader("inDegrees")) {
    // OpenSim's IK writes old SIMM headers without the key; its tools read those as degrees
    raw.inDegrees = true;
    if (warnings)
      warnings->push_back(file +
                          ": no inDegrees in the header: rotational columns read as degrees");
  }
  return modelCoordinates(std::move(raw), model, file);
}

}  // namespace

ExternalLoadsFile parseExternalLoads(const std::string& xml, const std::string& file) {
  tinyxml2::XMLDocument doc;
  if (doc.Parse(xml.c_str(), xml.size()) != tinyxml2::XML_SUCCESS)
    throw InputError(file + ":" + std::to_string(doc.ErrorLineNum()) +
                     ": malformed XML: " + doc.ErrorStr());
  const tinyxml2::XMLElement* root = doc.RootElement();
  const tinyxml2::XMLElement* set =
      root && std::string(root->Name()) == "ExternalLoads" ? root : findDeep(root, "ExternalLoads");
  if (!set) throw InputError(file + ": no <ExternalLoads> element");
  ExternalLoadsFile out;
  out.file = file;

  // the data file, relative to the .xml
  const std::string data = childText(set, "datafile");
  if (data.empty()) throw InputError(at(file, set) + ": <ExternalLoads> has no <datafile>");
  fs::path dataPath(data);
  if (dataPath.is_relative()) dataPath = fs::path(file).parent_path() / dataPath;
  out.dataFile = dataPath.lexically_normal().string();
  if (!childText(set, "external_loads_model_kinematics_file").empty())
    out.warnings.push_back(
        file +
        ": external_loads_model_kinematics_file is not used (sinew re-expresses loads given in "
        "a body frame at the pose of each frame it applies them at)");

  // each ExternalForce
  const tinyxml2::XMLElement* objects = set->FirstChildElement("objects");
  if (!objects) throw InputError(at(file, set) + ": <ExternalLoads> has no <objects>");
  for (const tinyxml2::XMLElement* e = objects->FirstChildElement(); e;
       e = e->NextSiblingElement()) {
    const std::string kind = e->Name();
    const std::string name = e->Attribute("name") ? e->Attribute("name") : "";
    if (kind != "ExternalForce") {
      out.warnings.push_back(at(file, e) + ": " + kind + " '" + name +
                             "' is not an ExternalForce; ignored");
      continue;
    }
    const std::string what = at(file, e) + ": ExternalForce '" + name + "'";
    // OpenSim 3.x switches a force off with isDisabled, 4.x with appliesForce
    if (childText(e, "isDisabled") == "true" || childText(e, "appliesForce") == "false") {
      out.warnings.push_back(what + " is disabled: not applied");
      continue;
    }
    ExternalLoadSpec s;
    s.name = name;
    s.file = out.dataFile;
    s.segment = childText(e, "applied_to_body");
    if (s.segment.empty()) throw InputError(what + " has no <applied_to_body>");
    s.forceFrame = childText(e, "force_expressed_in_body");
    s.pointFrame = childText(e, "point_expressed_in_body");
    const std::string force = childText(e, "force_identifier");
    const std::string point = childText(e, "point_identifier");
    const std::string torque = childText(e, "torque_identifier");
    if (force.empty()) throw InputError(what + " has no <force_identifier>");
    if (point.empty()) throw InputError(what + " has no <point_identifier>");
    const char* axes[3] = {"x", "y", "z"};
    for (int a = 0; a < 3; ++a) {
      s.force[a] = force + axes[a];
      s.point[a] = point + axes[a];
      if (!torque.empty()) s.torque[a] = torque + axes[a];
    }
    const std::string source = childText(e, "data_source_name");
    if (!source.empty() && source != "Unassigned" &&
        fs::path(source).filename() != dataPath.filename())
      out.warnings.push_back(what + ": data_source_name '" + source +
                             "' ignored; columns are read from the set's datafile " + out.dataFile);
    out.loads.push_back(s);
  }
  if (out.loads.empty()) throw InputError(at(file, set) + ": no ExternalForce in <objects>");
  return out;
}

ExternalLoadsFile readExternalLoads(const std::string& path) {
  std::ifstream in = io_detail::openForReading(path);
  std::stringstream text;
  text << in.rdbuf();
  return parseExternalLoads(text.str(), path);
}

bool isOpenSimDataFile(const std::string& path) {
  const std::string ext = lower(fs::path(path).extension().string());
  return ext == ".mot" || ext == ".sto" || ext == ".trc" || ext == ".c3d";
}

Trial loadOpenSimTrial(const std::string& dataPath, const std::string& externalLoadsPath,
                       const Model& model, std::vector<std::string>* warnings) {
  if (!isOpenSimDataFile(dataPath))
    throw InputError(dataPath + ": expected a .mot, .sto, .trc or .c3d file");
  // loads and markers through the manifest loader, so they are checked as a manifest's are
  TrialManifest m;
  m.file = dataPath;
  m.name = fs::path(dataPath).stem().string();
  const std::string ext = lower(fs::path(dataPath).extension().string());
  const bool markers = ext == ".trc" || ext == ".c3d";  // a .c3d's markers (its loads: a manifest)
  if (markers) m.markers = dataPath;
  if (!externalLoadsPath.empty()) {
    const ExternalLoadsFile loads = readExternalLoads(externalLoadsPath);
    m.externalLoads = loads.loads;
    if (warnings) warnings->insert(warnings->end(), loads.warnings.begin(), loads.warnings.end());
  }
  Trial t = loadTrial(m, model);
  t.description = "OpenSim data " + dataPath +
                  (externalLoadsPath.empty() ? "" : " with external loads " + externalLoadsPath);
  if (!markers) t.coordinates = loadBareCoordinates(dataPath, model, warnings);
  validateTrial(t, model);
  return t;
}

Eigen::VectorXd calcOpenSimLowpass(const Eigen::VectorXd& x, double fs, double fc) {
  const Eigen::Index n = x.size(), pad = n / 2;
  SINEW_ASSERT(n >= 4);
  Eigen::VectorXd padded(n + 2 * pad);
  for (Eigen::Index k = 0; k < pad; ++k) {
    padded[k] = 2 * x[0] - x[pad - k];
    padded[n + pad + k] = 2 * x[n - 1] - x[n - 2 - k];
  }
  padded.segment(pad, n) = x;
  const Eigen::VectorXd y = filtfilt(butterworthLowpass(3, fs, fc), padded, 0);
  return y.segment(pad, n);
}

TrialKinematics calcOpenSimTrialKinematics(const Model& model, const Trial& trial,
                                           const TrialKinematicsOptions& options) {
  Trial filtered = trial;
  std::vector<std::string> ikWarnings;
  double ikRms = 0.0;
  if (!trial.hasCoordinates()) {
    // OpenSim's workflow for markers: the IK tool's angles, then the analysis's coordinate filter
    filtered.coordinates.name = trial.name;
    filtered.coordinates.labels.clear();
    for (const Coordinate& c : model.coordinates()) filtered.coordinates.labels.push_back(c.name);
    filtered.coordinates.time = trial.markers.time;
    filtered.coordinates.data =
        calcAnglesFromMarkers(model, trial.markers, trial.source, options.ik, ikRms, ikWarnings);
    filtered.markers = MarkerSeries();
  }
  TrialKinematicsOptions o = options;
  if (options.lowpassHz > 0.0) {
    const TimeSeries& c = filtered.coordinates;
    const Eigen::Index ns = c.time.size();
    const double mean = (c.time[ns - 1] - c.time[0]) / static_cast<double>(ns - 1);
    const Eigen::VectorXd dt = c.time.tail(ns - 1) - c.time.head(ns - 1);
    if ((dt.array() - mean).abs().maxCoeff() > 0.01 * mean)
      throw InputError(trial.source +
                       ": samples are not evenly spaced, so they cannot be "
                       "low-pass filtered; use --lowpass 0 or resample");
    if (!(options.lowpassHz < 0.5 / mean))
      throw InputError(trial.source + ": --lowpass " + std::to_string(options.lowpassHz) +
                       " Hz is not below half the sampling rate");
    for (int j = 0; j < model.nq(); ++j) {
      if (model.coordinates()[j].locked) continue;
      filtered.coordinates.data.col(j) =
          calcOpenSimLowpass(c.data.col(j), 1.0 / mean, options.lowpassHz);
    }
  }
  o.lowpassHz = 0.0;  // filtered already
  TrialKinematics out = calcTrialKinematics(model, filtered, o);
  if (!trial.hasCoordinates()) {
    out.qSource = "markers (inverse kinematics)";
    out.worstIkRmsError = ikRms;
    out.warnings.insert(out.warnings.begin(), ikWarnings.begin(), ikWarnings.end());
  }
  return out;
}

}  // namespace sinew
