#include "trussseg/method/method_spec.hpp"

#include <string>

#include "trussseg/core/error.hpp"

namespace trussseg::method {

const char* to_string(Method method) { return method == Method::Learned ? "learned" : "analytical"; }

Method parse_method(std::string_view name) {
  if (name == "analytical") return Method::Analytical;
  if (name == "learned") return Method::Learned;
  throw InputError("method: '" + std::string(name) + "' is not analytical or learned");
}

std::string FieldNames::operator()(std::string_view field) const {
  std::string s = prefix + std::string(field);
  if (dashes)
    for (std::size_t i = prefix.size(); i < s.size(); ++i)
      if (s[i] == '_') s[i] = '-';
  return s;
}

std::string method_variant(const MethodSpec& s) {
  const plugin::LearnedOptions& l = s.learned;
  if (s.method == Method::Learned)
    return "learned/" + l.model_dir + (l.points > 0 ? ":points=" + std::to_string(l.points) : "") +
           (l.votes > 0 ? ":votes=" + std::to_string(l.votes) : "") +
           (l.precision.empty() ? "" : ":precision=" + l.precision);
  const AnalyticalSpec& a = s.analytical;
  if (!a.config.empty()) return "analytical/" + a.config + (a.mode.empty() ? "" : ":" + a.mode);
  return "analytical/" + (a.mode.empty() ? std::string("improved") : a.mode);
}

}  // namespace trussseg::method
