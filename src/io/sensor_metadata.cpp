#include "trussseg/io/sensor_metadata.hpp"

#include <cstdint>
#include <nlohmann/json.hpp>

#include "trussseg/core/error.hpp"
#include "trussseg/io/read_file.hpp"

namespace trussseg {

std::vector<int> read_pixel_shift_by_row(const std::filesystem::path& path) {
  const std::string where = path.string();
  const nlohmann::json j = nlohmann::json::parse(read_text_file(path, "sensor metadata file"), nullptr, false);
  if (j.is_discarded() || !j.is_object()) throw InputError(where + ": not a JSON object (an Ouster metadata file)");
  const nlohmann::json* list = nullptr;
  for (const char* section : {"lidar_data_format", "data_format"})
    if (!list && j.contains(section) && j[section].is_object() && j[section].contains("pixel_shift_by_row"))
      list = &j[section]["pixel_shift_by_row"];
  if (!list && j.contains("pixel_shift_by_row")) list = &j["pixel_shift_by_row"];
  if (!list) throw InputError(where + ": no pixel_shift_by_row (in lidar_data_format, data_format or at the top level)");
  std::vector<int> shifts;
  if (list->is_array())
    for (const auto& v : *list) {
      if (!v.is_number_integer() || v.get<std::int64_t>() < -65536 || v.get<std::int64_t>() > 65536) break;
      shifts.push_back(int(v.get<std::int64_t>()));
    }
  if (shifts.empty() || shifts.size() != list->size())
    throw InputError(where + ": pixel_shift_by_row is not a non-empty list of integers");
  return shifts;
}

}  // namespace trussseg
