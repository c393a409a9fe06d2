// Basic types of the dem engine. SI units everywhere inside the engine.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <numbers>
#include <stdexcept>
#include <string>

namespace dem {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Index = std::int32_t;

inline constexpr double kPi = std::numbers::pi;

// Error raised by the engine for invalid use (bad parameters, bad checkpoint file, ...). Library code
// never exits; clients catch this at their boundary.
class DemError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace dem
