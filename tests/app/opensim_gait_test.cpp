// opensim_gait_test.cpp: OpenSim's Gait2354 pipeline (shared/data/gait2354, see its README) run
// as OpenSim users set it up, through the command line, against OpenSim 4.3's own runs: the ID
// setup, and the SO setup whose residual set is PointActuators FX, FY, FZ and TorqueActuators
// MX, MY, MZ at the pelvis with CoordinateActuator reserves. Levels are the measured maxima
// (results/opensim/gait2354.md), rounded up.
#include "capture/io/sto.h"

#include "tests/support/cli.h"
#include "tests/support/sto_compare.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace sinew {
namespace {

namespace fs = std::filesystem;

const std::string kGait = std::string(SINEW_SOURCE_DIR) + "/../shared/data/gait2354/";
const std::string kOpenSim = kGait + "opensim-4.3/";
// measured maxima, rounded up (results/opensim/gait2354.md)
constexpr double kIdLevel = 0.05;          // N·m or N, the target; measured 0.030 (pelvis_ty)
constexpr double kResidualLevel = 0.05;    // N or N·m; measured 0.030 (FY)
constexpr double kForceLevel = 7.0;        // N; measured 6.52 (med_gas_l, peak 2506 N)
constexpr double kActivationLevel = 0.01;  // measured 0.0067

std::string text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(OpenSimGait2354, InverseDynamicsThroughThePipelinesSetup) {
  const std::string d = test::freshDir("gait_id");
  ASSERT_EQ(test::runSinew("id --opensim-setup " + kGait +
                           "subject01_Setup_InverseDynamics.xml --out " + d),
            0);
  std::string column;
  const double worst =
      test::maxStoDifference(d + "/torques.sto", kOpenSim + "inverse_dynamics.sto", &column);
  EXPECT_LT(worst, kIdLevel) << column;
}

TEST(OpenSimGait2354, StaticOptimisationSolvesEveryFrameThroughTheResidualSet) {
  const std::string d = test::freshDir("gait_so");
  std::string log;
  ASSERT_EQ(test::runSinew("solve --opensim-setup " + kGait +
                               "subject01_Setup_StaticOptimization.xml --no-progress --out " + d,
                           &log),
            0)
      << log;
  EXPECT_EQ(log.find("not supported"), std::string::npos) << log;
  const TimeSeries reserves = readSto(d + "/reserves.sto");
  for (const char* name : {"FX", "FY", "FZ", "MX", "MY", "MZ"})
    EXPECT_GE(reserves.findColumn(name), 0) << name;
  // the residual forces are OpenSim's within what the ID leaves (FY carries the most)
  EXPECT_LT(test::maxStoDifference(d + "/reserves.sto",
                                   kOpenSim + "subject01_walk1_StaticOptimization_force.sto"),
            kResidualLevel);
  std::string column;
  const double force = test::maxStoDifference(
      d + "/forces.sto", kOpenSim + "subject01_walk1_StaticOptimization_force.sto", &column);
  EXPECT_LT(force, kForceLevel) << column;
  EXPECT_LT(test::maxStoDifference(d + "/activations.sto",
                                   kOpenSim + "subject01_walk1_StaticOptimization_activation.sto"),
            kActivationLevel);
  // Thelen2003Muscle's minimum activation 0.01 bounds every activation, as OpenSim's do
  const TimeSeries a = readSto(d + "/activations.sto");
  EXPECT_GE(a.data.minCoeff(), 0.01 - 1e-9);
}

TEST(OpenSimGait2354, AForceSetActuatorNamedAsAnEarlierOneIsSkippedWithAWarning) {
  // the pipeline's files with the actuator file's FX given twice: OpenSim keeps the first
  const std::string d = test::freshDir("gait_duplicate");
  fs::create_directories(d + "/in");
  for (const char* f :
       {"subject01_simbody.osim", "subject01_walk1_ik.mot", "subject01_walk1_grf.mot",
        "subject01_walk1_grf.xml", "subject01_Setup_StaticOptimization.xml"})
    fs::copy_file(kGait + f, d + "/in/" + f, fs::copy_options::overwrite_existing);
  std::string actuators = text(kGait + "gait2354_CMC_Actuators.xml");
  const auto fx = actuators.find("<PointActuator name=\"FX\">");
  const auto end = actuators.find("</PointActuator>", fx) + std::string("</PointActuator>").size();
  ASSERT_NE(fx, std::string::npos);
  actuators.insert(end, actuators.substr(fx, end - fx));
  std::ofstream(d + "/in/gait2354_CMC_Actuators.xml") << actuators;
  std::string log;
  ASSERT_EQ(test::runSinew("solve --opensim-setup " + d +
                               "/in/subject01_Setup_StaticOptimization.xml --no-progress --time "
                               "0.5,0.6 --out " +
                               d + "/out",
                           &log),
            0)
      << log;
  EXPECT_NE(log.find("PointActuator 'FX' has the name of a force already"), std::string::npos)
      << log;
  EXPECT_NE(log.find("notice: --time 0.5,0.6 overrides the setup's time range"), std::string::npos)
      << log;
  const TimeSeries reserves = readSto(d + "/out/reserves.sto");
  EXPECT_EQ(std::count(reserves.labels.begin(), reserves.labels.end(), "FX"), 1);
}

TEST(OpenSimGait2354, CommandLineOptionsThatContradictTheSetupAreNeverIgnored) {
  const std::string d = test::freshDir("gait_conflict");
  const std::string setup = "solve --opensim-setup " + kGait +
                            "subject01_Setup_StaticOptimization.xml --no-progress --time 0.5,0.55";
  std::string log;
  // the setup says physiology on: off wins, said in a notice, and F = a·F0 follows
  ASSERT_EQ(test::runSinew(setup + " --muscle-physiology off --out " + d + "/off", &log), 0) << log;
  EXPECT_NE(log.find("notice: --muscle-physiology off overrides the setup's use_muscle_physiology"),
            std::string::npos)
      << log;
  EXPECT_EQ(test::readSummary(d + "/off")["muscle_physiology"], "off");
  // the sinew formulation cannot run an OpenSim setup
  EXPECT_EQ(test::runSinew(setup + " --formulation sinew --out " + d + "/sinew", &log), 1);
  EXPECT_NE(log.find("contradicts --opensim-setup"), std::string::npos) << log;
}

/** A trial manifest for the pipeline's IK motion and its two force plates (the left foot's
 * columns carry the prefix 1_), for the commands that take manifests. */
void writeGaitTrial(const std::string& path) {
  std::ofstream(path) << "format: sinew-trial-1\nname: walk1\ncoordinates: " << kGait
                      << "subject01_walk1_ik.mot\nexternal_loads:\n"
                      << "  - {name: right, file: " << kGait
                      << "subject01_walk1_grf.mot, segment: calcn_r, "
                      << "force: [ground_force_vx, ground_force_vy, ground_force_vz], "
                      << "point: [ground_force_px, ground_force_py, ground_force_pz], "
                      << "torque: [ground_torque_x, ground_torque_y, ground_torque_z]}\n"
                      << "  - {name: left, file: " << kGait
                      << "subject01_walk1_grf.mot, segment: calcn_l, "
                      << "force: [1_ground_force_vx, 1_ground_force_vy, 1_ground_force_vz], "
                      << "point: [1_ground_force_px, 1_ground_force_py, 1_ground_force_pz], "
                      << "torque: [1_ground_torque_x, 1_ground_torque_y, 1_ground_torque_z]}\n";
}

// The residual set exists only in the setup's force set file: `sinew reconstruct` names FX when
// it is not given, and replays it through Jᵀ f with `--force-set`, the pelvis then following the
// captured motion (measured over the 0.1 s before the left foot tips: 0.5 mm, 0.21°), the
// residuals carrying up to 181 N of what the loads and muscles leave unmatched.
TEST(OpenSimGait2354, TheSetupsResidualSetReplaysWithItsForceSetFile) {
  const std::string d = test::freshDir("gait_replay");
  fs::create_directories(d);
  ASSERT_EQ(
      test::runSinew("solve --opensim-setup " + kGait +
                     "subject01_Setup_StaticOptimization.xml --no-progress --out " + d + "/so"),
      0);
  writeGaitTrial(d + "/trial.yaml");
  const std::string replay = "reconstruct " + kGait + "subject01_simbody.osim " + d +
                             "/trial.yaml " + d + "/so --out " + d + "/rec";
  std::string log;
  EXPECT_EQ(test::runSinew(replay, &log), 1);
  EXPECT_NE(log.find("column 'FX' names no model coordinate"), std::string::npos) << log;
  const int rc =
      test::runSinew(replay + " --force-set " + kGait + "gait2354_CMC_Actuators.xml", &log);
  EXPECT_TRUE(rc == 0 || rc == 3) << log;  // 3: stopped where the free left foot tips
  const nlohmann::json s = test::readSummary(d + "/rec");
  ASSERT_FALSE(s.is_null()) << log;
  EXPECT_GE(s["frames_reached"].get<int>(), 5);
  for (const char* c : {"pelvis_tx", "pelvis_ty", "pelvis_tz"})
    EXPECT_LT(s["coordinates"][c]["max_error"].get<double>(), 0.002) << c;  // m
  for (const char* c : {"pelvis_tilt", "pelvis_list", "pelvis_rotation"})
    EXPECT_LT(s["coordinates"][c]["max_error"].get<double>(), 0.5) << c;  // deg
}

// sinew impedance with the setup's force set: its CoordinateActuators are the reserves and FX..MZ
// the root's residuals, as in OpenSim's SO; the stiffness ranges hold every control after the
// muscles at its least-effort value (the body actuators included) and bracket that value.
TEST(OpenSimGait2354, ImpedanceTakesTheSetupsActuatorsFromItsForceSetFile) {
  const std::string d = test::freshDir("gait_impedance");
  fs::create_directories(d);
  writeGaitTrial(d + "/trial.yaml");
  const std::string run = "impedance " + kGait + "subject01_simbody.osim " + d +
                          "/trial.yaml --time 0.5,0.55 --range knee_angle_r --no-progress " +
                          "--force-set " + kGait + "gait2354_CMC_Actuators.xml --out " + d;
  std::string log;
  ASSERT_EQ(test::runSinew(run + "/imp", &log), 0) << log;
  EXPECT_EQ(log.find("does not use the model's actuators"), std::string::npos) << log;
  const nlohmann::json s = test::readSummary(d + "/imp");
  EXPECT_LT(s["max_torque_residual_Nm"].get<double>(), 1e-6);
  const TimeSeries k = readSto(d + "/imp/stiffness.sto");
  ASSERT_EQ(k.numSamples(), 4);
  for (int f = 0; f < k.numSamples(); ++f) {
    const double lo = k.data(f, k.column("knee_angle_r_min"));
    const double at = k.data(f, k.column("knee_angle_r_least_effort"));
    const double hi = k.data(f, k.column("knee_angle_r_max"));
    EXPECT_LE(lo, at + 1e-6) << k.time[f];
    EXPECT_GE(hi, at - 1e-6) << k.time[f];
    EXPECT_GT(hi, lo) << k.time[f];
  }
  EXPECT_EQ(test::runSinew(run + "/off --reserves off", &log), 1);
  EXPECT_NE(log.find("--reserves off and --force-set contradict"), std::string::npos) << log;
}

}  // namespace
}  // namespace sinew
