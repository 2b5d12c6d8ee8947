#include "trussseg/core/no_return.hpp"

#include <limits>
#include <string>

#include "trussseg/core/error.hpp"

namespace trussseg {

const char* to_string(NoReturn rule) {
  switch (rule) {
    case NoReturn::Nan: return "nan";
    case NoReturn::Zero: return "zero";
    case NoReturn::Auto: break;
  }
  return "auto";
}

NoReturn parse_no_return(std::string_view name) {
  for (NoReturn r : {NoReturn::Auto, NoReturn::Nan, NoReturn::Zero})
    if (name == to_string(r)) return r;
  throw InputError("no_return: '" + std::string(name) + "' is not auto, nan or zero");
}

namespace {

// A finite point that the rule calls a no return (NaN ones are marked already).
bool finite_no_return(std::span<const Eigen::Vector3f> points, std::span<const float> range, NoReturn rule,
                      std::size_t i) {
  const Eigen::Vector3f& p = points[i];
  if (!p.allFinite()) return false;
  if (is_no_return(p, rule)) return true;
  return rule == NoReturn::Zero && range.size() == points.size() && range[i] == 0;
}

}  // namespace

std::size_t count_no_returns(std::span<const Eigen::Vector3f> points, NoReturn rule, std::span<const float> range) {
  if (rule == NoReturn::Nan) return 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < points.size(); ++i) n += finite_no_return(points, range, rule, i);
  return n;
}

std::size_t mark_no_returns(std::span<Eigen::Vector3f> points, NoReturn rule, std::span<const float> range) {
  if (rule == NoReturn::Nan) return 0;
  const Eigen::Vector3f nan = Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
  std::size_t n = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!finite_no_return(points, range, rule, i)) continue;
    points[i] = nan;
    ++n;
  }
  return n;
}

}  // namespace trussseg
