#pragma once
// Writes an evaluation report to its -o files (evaluate, report merge), each atomically.
#include <string>

#include "trussseg/eval/report.hpp"
#include "trussseg/io/atomic_file.hpp"

namespace trussseg::cli {

inline void write_report_files(const EvaluationReport& report, const std::string& json, const std::string& csv) {
  if (!json.empty())
    write_file_atomically(json, [&](std::ostream& out) {
      // File names need not be UTF-8: invalid bytes become U+FFFD instead of a JSON exception.
      out << to_json(report).dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << "\n";
    });
  if (!csv.empty()) write_file_atomically(csv, [&](std::ostream& out) { out << to_csv(report); });
}

}  // namespace trussseg::cli
