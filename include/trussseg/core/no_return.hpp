#pragma once
// Which points are no returns (rays that hit nothing). Drivers disagree: most send NaN, Ouster's
// older ROS driver (and bags recorded with it), SICK and several simulators send x = y = z = 0,
// and Ouster's clouds carry a `range` field that is 0 for a no return. Every front end hands the
// rule on to the methods, which turn every no return into NaN before any stage runs, so each
// stage knows one convention (NaN) and a no return is background.
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

namespace trussseg {

enum class NoReturn : std::uint8_t {
  Auto,  ///< NaN or infinite coordinates, and points at exactly (0, 0, 0): the default
  Nan,   ///< NaN or infinite coordinates only: a point at the origin is a measurement
  Zero,  ///< Auto's, and every point whose `range` field (where the cloud has one) is 0
};

/// "auto", "nan", "zero".
const char* to_string(NoReturn rule);
/// InputError "no_return: 'x' is not auto, nan or zero".
NoReturn parse_no_return(std::string_view name);

/// Whether `p` is a no return under `rule`, from its coordinates alone.
inline bool is_no_return(const Eigen::Vector3f& p, NoReturn rule) {
  if (!p.allFinite()) return true;
  return rule != NoReturn::Nan && p.x() == 0 && p.y() == 0 && p.z() == 0;
}

/// How many finite points are no returns under `rule`; `range` holds one value per point (empty:
/// the cloud has no range field) and is read under NoReturn::Zero only.
std::size_t count_no_returns(std::span<const Eigen::Vector3f> points, NoReturn rule,
                             std::span<const float> range = {});
/// Sets every finite no return (count_no_returns') to NaN; returns how many it set.
std::size_t mark_no_returns(std::span<Eigen::Vector3f> points, NoReturn rule, std::span<const float> range = {});

}  // namespace trussseg
