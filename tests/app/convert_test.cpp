// convert_test.cpp: `sinew convert FILE.c3d --out DIR` on walking2.c3d (shared/data/c3d): the
// files it writes read back with sinew's own readers and agree with the C3D reader (markers in the
// file's mm, forces at the centre of pressure, analog channels as scaled), the manifest parses, and
// a truncated file is exit code 1 with the byte offset in the message.
#include "capture/io/c3d.h"
#include "capture/io/sto.h"
#include "capture/io/trc.h"
#include "capture/trial.h"

#include "tests/support/cli.h"
#include "tests/support/scratch.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

namespace sinew {
namespace {

const std::string kWalking2 = std::string(SINEW_SOURCE_DIR) + "/../shared/data/c3d/walking2.c3d";

TEST(ConvertCommand, Walking2ToOpenSimFilesAndManifest) {
  const std::string d = test::scratchPath("convert_walking2");
  std::string log;
  ASSERT_EQ(test::runSinew("convert " + kWalking2 + " --out " + d, &log), 0) << log;
  const C3dData c3d = readC3d(kWalking2);

  std::ifstream trcText(d + "/markers.trc");
  std::string line;
  for (int k = 0; k < 3; ++k) std::getline(trcText, line);
  EXPECT_NE(line.find("\tmm\t"), std::string::npos) << line;  // the file's own units
  const MarkerSeries markers = readTrc(d + "/markers.trc", TrcReadOptions{true});
  ASSERT_EQ(markers.numFrames(), c3d.numFrames());  // every frame
  ASSERT_EQ(markers.names, c3d.pointLabels);
  for (int f = 0; f < c3d.numFrames(); f += 50) {
    for (int k = 0; k < c3d.points.cols(); ++k) {
      const double mm = markers.positions(f, k) * 1e3;
      ASSERT_EQ(std::isnan(mm), std::isnan(c3d.points(f, k)));  // missing stays missing
      if (!std::isnan(mm)) {
        EXPECT_NEAR(mm, c3d.points(f, k), 1e-9 * std::abs(mm));
      }
    }
  }

  const TimeSeries grf = readSto(d + "/grf.mot");
  EXPECT_EQ(grf.numColumns(), 18);
  EXPECT_EQ(grf.numSamples(), c3d.analog.rows());
  const TimeSeries analog = readSto(d + "/analog.sto");
  EXPECT_EQ(analog.labels, c3d.analogLabels);
  EXPECT_EQ(analog.data, c3d.analog);
  ASSERT_NE(analog.findHeader("units_Mx1"), nullptr);
  EXPECT_EQ(*analog.findHeader("units_Mx1"), "Nmm");
  // at 2.5 s the subject stands on plate 2: its lab vertical force is minus the analog Fz2
  // (shared/data/c3d/README.md), about 320 N
  const int fz = grf.column("plate2_force_vz");
  EXPECT_NEAR(grf.data(5000, fz), -analog.data(5000, analog.column("Fz2")), 1e-9);
  EXPECT_GT(grf.data(5000, fz), 300.0);

  const TrialManifest m = readTrialManifest(d + "/trial.yaml");
  EXPECT_EQ(m.name, "walking2");
  EXPECT_EQ(std::filesystem::path(m.markers).filename(), "markers.trc");
  ASSERT_EQ(m.externalLoads.size(), 2u);
  EXPECT_EQ(m.externalLoads[1].segment, "auto");
  EXPECT_EQ(m.externalLoads[1].point[2], "plate2_force_pz");
}

TEST(ConvertCommand, TruncatedFileIsExitOneWithTheByte) {
  const std::string d = test::scratchPath("convert_truncated");
  std::filesystem::create_directories(d);
  std::ifstream in(kWalking2, std::ios::binary);
  std::vector<char> bytes(700000);
  in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  std::ofstream(d + "/cut.c3d", std::ios::binary).write(bytes.data(), 700000);
  std::string log;
  EXPECT_EQ(test::runSinew("convert " + d + "/cut.c3d --out " + d + "/out", &log), 1);
  EXPECT_NE(log.find("cut.c3d: byte "), std::string::npos) << log;
  EXPECT_NE(log.find("ends inside frame"), std::string::npos) << log;
}

}  // namespace
}  // namespace sinew
