// simbody_layout_test.cpp: guards the NDEBUG trap. Debian's Simbody is built without NDEBUG and its
// State layout depends on it; a mismatch crashes in realizeTopology or corrupts State contents.
// This test builds a model, copies States and realizes every stage, checking values survive the
// round trip through the library's own accessors. That the guard header refuses -DNDEBUG at
// compile time is CTest's SimbodyGuard.RefusesNdebug (tests/CMakeLists.txt).
#include "model/kinematics.h"
#include "model/simbody_guard.h"
#include "tests/support/test_models.h"

#include <gtest/gtest.h>

namespace sinew {
namespace {

TEST(SimbodyLayout, StateRoundTripsThroughTheLibrary) {
  const auto model = test::makeModel(test::kChain3d);
  SimTK::State s = model->system().getDefaultState();
  EXPECT_EQ(s.getNQ(), model->nq());
  for (int j = 0; j < model->nq(); ++j) s.updQ()[j] = 0.01 * (j + 1);
  SimTK::State copy = s;
  model->system().realize(copy, SimTK::Stage::Acceleration);
  EXPECT_EQ(copy.getSystemStage(), SimTK::Stage::Acceleration);
  for (int j = 0; j < model->nq(); ++j) EXPECT_DOUBLE_EQ(copy.getQ()[j], 0.01 * (j + 1));
  EXPECT_NEAR(model->matter().calcSystemMass(copy), model->totalMass(), 1e-12);
}

}  // namespace
}  // namespace sinew
