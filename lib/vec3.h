// Small linear-algebra vocabulary shared by every layer (core).
// Vec3/Mat3 are Eigen fixed-size types; Int3 is a periodic image shift (whole periods per axis).
#pragma once
#include <Eigen/Core>
#include <array>
#include <cstdint>

namespace suff {
using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Int3 = Eigen::Vector3i;
}  // namespace suff
