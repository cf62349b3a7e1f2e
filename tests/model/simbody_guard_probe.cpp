// simbody_guard_probe.cpp: never linked. CTest's SimbodyGuard.RefusesNdebug compiles it with
// -DNDEBUG and expects model/simbody_guard.h to refuse (tests/CMakeLists.txt).
#include "model/simbody_guard.h"

int main() { return SimTK::Vec3(1, 2, 3).norm() > 0 ? 0 : 1; }
