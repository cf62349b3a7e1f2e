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

}  // namespace
}  // namespace sinew
