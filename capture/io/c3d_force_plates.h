// c3d_force_plates.h: force plates described by a C3D file's FORCE_PLATFORM group -> ground
// reaction force, moment and centre of pressure in the lab frame, per analog sample.
// Plate types (C3D File Format User Guide): 1 = Fx Fy Fz, COP x y, free moment Tz; 2 = Fx Fy Fz
// Mx My Mz about the plate origin (AMTI, Bertec); 3 = Kistler's 8 channels fx12 fx34 fy14 fy23
// fz1..fz4 with ORIGIN = (a, b, az0), the sensor offsets; 4 = type 2 through the 6x6 CAL_MATRIX.
// Plate axes come from CORNERS (corner 1 in the +x+y quadrant, 2 in -x+y, 3 in -x-y, 4 in +x-y;
// z = x × y, into the plate). ORIGIN (types 2 and 4) is the vector from the plate origin to the
// centre of the plate surface in plate axes; the surface is above the origin, so its z is <= 0,
// and a positive z (as many writers store it, walking2.c3d among them) is read negated.
// Everything returned is SI (m, N, N·m) in the lab frame, whatever POINT:UNITS and ANALOG:UNITS
// say. The centre of pressure lies in the plate surface and is NaN (with the free moment) where
// the force normal to the plate is below a threshold. Not here: assigning plates to feet.
#pragma once

#include "capture/io/c3d.h"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace sinew {

/** One plate's geometry and channels, from FORCE_PLATFORM:* (all SI, lab frame). */
struct ForcePlate {
  int type = 2;
  std::vector<int> channels;  ///< (6 or 8) 0-based analog column of each plate channel
  std::vector<double> toSI;   ///< (same) factor from the channel's units to N, N·m or m
  Eigen::Matrix3d R_LP;       ///< columns: the plate's x, y, z axes in the lab frame
  Eigen::Vector3d p_LC;       ///< centre of the plate surface (mean of the corners), m
  Eigen::Vector3d p_PC;       ///< surface centre from the plate origin, plate axes, m
  Eigen::Vector3d kistler;    ///< type 3: a, b, az0 (m); unused otherwise
  Eigen::Matrix<double, 6, 6> calibration;  ///< type 4: [F; M] = calibration * channels
  std::vector<Eigen::Vector3d> corners_L;   ///< (4) m, as stored
  /** The plate origin in the lab frame, m. */
  Eigen::Vector3d originInLab() const { return p_LC - R_LP * p_PC; }
};

/** The plates of FORCE_PLATFORM (USED, TYPE, CHANNEL, CORNERS, ORIGIN, CAL_MATRIX); empty when
 * the file has none. InputError naming the parameter for missing or short arrays, unknown types,
 * channels outside ANALOG:USED, degenerate corners, non-finite values. */
std::vector<ForcePlate> readForcePlates(const C3dData& data);

/** Plate-frame force and moment about the surface centre from one sample of the plate's channels
 * (already in SI): F_P and M_PC (moment about the surface centre), plate axes. */
void calcPlateWrench(const ForcePlate& plate, const double* channelValues, Eigen::Vector3d& F_P,
                     Eigen::Vector3d& M_PC);

/** Centre of pressure on the surface (relative to its centre, plate axes, z = 0) and the free
 * moment about the plate normal, from the force and the moment about the surface centre. NaN for
 * both when |F_P.z| < threshold (N). */
void calcCentreOfPressure(const Eigen::Vector3d& F_P, const Eigen::Vector3d& M_PC, double threshold,
                          Eigen::Vector3d& cop_P, double& freeMoment);

struct ForcePlateOptions {
  double copThreshold = 10.0;  ///< N normal to the plate below which the COP is undefined (NaN)
  bool subtractZero = false;   ///< subtract each channel's mean over FORCE_PLATFORM:ZERO frames
};

/** One plate over every analog sample, lab frame. */
struct ForcePlateSeries {
  Eigen::MatrixXd force;           ///< (ns x 3) N, the force the plate measures
  Eigen::MatrixXd momentAtOrigin;  ///< (ns x 3) N·m about the plate origin (originInLab)
  Eigen::MatrixXd momentAtCentre;  ///< (ns x 3) N·m about the surface centre p_LC
  Eigen::MatrixXd cop;             ///< (ns x 3) m, centre of pressure; NaN below the threshold
  Eigen::MatrixXd freeMoment;      ///< (ns x 3) N·m, about the normal at the COP; NaN with it
};

/** One plate of readForcePlates(data) over data.analog's samples (at data.analogRate). */
ForcePlateSeries calcForcePlateSeries(const C3dData& data, const ForcePlate& plate,
                                      const ForcePlateOptions& options = {});

}  // namespace sinew
