// c3d_tables.h: a C3D file's contents as the tables the rest of sinew reads (capture/io): markers
// as a MarkerSeries (metres), analog channels as a TimeSeries (the file's units), force plates as
// an OpenSim ExternalLoads-style table (forces at the centre of pressure, SI). Times start at 0 at
// the first frame; analog sample j is at j / analogRate. Not here: the model (which segment a plate
// loads is decided in capture/trial.cpp).
#pragma once

#include "capture/io/c3d.h"
#include "capture/io/c3d_force_plates.h"
#include "capture/io/time_series.h"
#include "capture/io/trc.h"

#include <array>
#include <string>
#include <vector>

namespace sinew {

/** Every 3D point as a marker (POINT:LABELS), metres, NaN where missing, at POINT:RATE. */
MarkerSeries c3dMarkers(const C3dData& data);

/** Every analog channel (ANALOG:LABELS) after scaling, at the analog rate; the header holds
 * DataRate and one `units_<label>=<ANALOG:UNITS>` line per channel with units. */
TimeSeries c3dAnalog(const C3dData& data);

/** Column names of plate k (1-based) in c3dGroundReactions: force vx vy vz (N), point px py pz
 * (m, the centre of pressure), torque x y z (N·m, the free moment), as OpenSim's ExternalForce. */
std::array<std::string, 3> plateForceColumns(int k);
std::array<std::string, 3> plateForcePointColumns(int k);
std::array<std::string, 3> plateTorqueColumns(int k);

/** One group of 9 columns per plate (plateForceColumns ...), at the analog rate, lab frame. Where
 * the normal force is below options.copThreshold the force and torque are written as 0 and the
 * point as the plate's surface centre (the load is off, OpenSim's tools then apply nothing). */
TimeSeries c3dGroundReactions(const C3dData& data, const std::vector<ForcePlate>& plates,
                              const ForcePlateOptions& options = {});

}  // namespace sinew
