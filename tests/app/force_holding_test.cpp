// force_holding_test.cpp: `sinew impedance-force-holding` end to end on arm2_6m_horizontal at
// shoulder 45, elbow 90 deg. Checks what the JSON promises against itself and the physics: every
// condition solved with its torque Jᵀ F_h (the horizontal arm: gravity makes no in-plane torque;
// the hand point's Jacobian from the closed form of the 0.28 / 0.25 m links, tolerance 1e-9 N·m),
// the limiting joint at the fraction of its MVC-like torque, the least-effort unloaded arm at zero
// stiffness, co-contraction raising the unloaded and the mean diagonal stiffness, and the fitted
// lines reproducing the points they were fitted to (intercept + slope · |τ| within the reported
// RMS). Bad options exit 1 naming the option or value.
#include "tests/support/cli.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <string>

namespace sinew {
namespace {

TEST(ForceHoldingCommand, ConditionsTorquesAndFitsOnTheHorizontalArm) {
  const std::string out = test::freshDir("force_holding");
  std::string log;
  ASSERT_EQ(test::runSinew("impedance-force-holding arm2_6m_horizontal --directions 6 "
                           "--fractions 0.1,0.3 --activation 0,0.05 --out " +
                               out,
                           &log),
            0)
      << log;
  std::ifstream in(out + "/force_holding.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  ASSERT_EQ(j["levels"].size(), 2u);
  const double q1 = 45 * M_PI / 180, q2 = 90 * M_PI / 180, l1 = 0.28, l2 = 0.25;
  // hand = l1 (sin q1, −cos q1) + l2 (sin(q1+q2), −cos(q1+q2)) for q = 0 hanging down
  const double j11 = l1 * std::cos(q1) + l2 * std::cos(q1 + q2), j12 = l2 * std::cos(q1 + q2);
  const double j21 = l1 * std::sin(q1) + l2 * std::sin(q1 + q2), j22 = l2 * std::sin(q1 + q2);
  const auto& up = j["max_torque_Nm"]["positive"];
  const auto& down = j["max_torque_Nm"]["negative"];
  for (int l = 0; l < 2; ++l) {
    const auto& conditions = j["levels"][l]["conditions"];
    ASSERT_EQ(conditions.size(), 1u + 6 * 2);
    for (const auto& c : conditions) {
      ASSERT_EQ(c["status"], "Solved");
      const double fx = c["hand_force_N"][0], fy = c["hand_force_N"][1];
      const double ts = c["torque_Nm"][0], te = c["torque_Nm"][1];
      EXPECT_NEAR(ts, j11 * fx + j21 * fy, 1e-9);
      EXPECT_NEAR(te, j12 * fx + j22 * fy, 1e-9);
      const double used = std::max(ts / (ts > 0 ? up[0].get<double>() : down[0].get<double>()),
                                   te / (te > 0 ? up[1].get<double>() : down[1].get<double>()));
      EXPECT_NEAR(used, c["fraction"].get<double>(), 1e-9);
    }
    // the unloaded least-effort arm has no activation, so no stiffness
    if (l == 0) {
      EXPECT_NEAR(conditions[0]["Kq_Nm_per_rad"][0][0].get<double>(), 0.0, 1e-9);
    }
    for (const char* key : {"ss", "ee"}) {
      const auto& fit = j["levels"][l]["fits"][key];
      const int own = fit["own_torque"];
      const int e = key[0] == 's' ? 0 : 1;
      const double a = fit["own"]["coeff"][0], b = fit["own"]["coeff"][1];
      EXPECT_GT(b, 0.0);
      double ss = 0.0;
      for (const auto& c : conditions) {
        const double res = c["Kq_Nm_per_rad"][e][e].get<double>() -
                           (a + b * std::abs(c["torque_Nm"][own].get<double>()));
        ss += res * res;
      }
      EXPECT_NEAR(std::sqrt(ss / conditions.size()), fit["own"]["rms"].get<double>(), 1e-9);
    }
  }
  // co-contraction stiffens the unloaded arm and, on average, the loaded one (not at every
  // condition: the activations closest to the level need not include the least-effort ones)
  for (int e = 0; e < 2; ++e) {
    double mean[2] = {0.0, 0.0};
    for (int l = 0; l < 2; ++l)
      for (const auto& c : j["levels"][l]["conditions"])
        mean[l] += c["Kq_Nm_per_rad"][e][e].get<double>();
    EXPECT_GT(mean[1], mean[0] + 13.0) << "joint " << e;
    EXPECT_GT(j["levels"][1]["conditions"][0]["Kq_Nm_per_rad"][e][e].get<double>(), 10.0);
  }
}

TEST(ForceHoldingCommand, BadOptionsExitOneNamingThem) {
  auto expectError = [](const std::string& args, const std::string& needle) {
    std::string log;
    EXPECT_EQ(test::runSinew("impedance-force-holding " + args + " --out " +
                                 test::freshDir("force_holding_bad"),
                             &log),
              1)
        << args;
    EXPECT_NE(log.find(needle), std::string::npos) << args << "\n" << log;
  };
  expectError("--pose 45", "--pose");
  expectError("--fractions 0.1,1.5", "1.5");
  expectError("--activation 2", "--activation");
  expectError("--segment nope", "'nope'");
  expectError("wholebody", "2-coordinate");
}

}  // namespace
}  // namespace sinew
