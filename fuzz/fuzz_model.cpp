// libFuzzer target for the model descriptions: the architecture of model.json and of run.json (an
// unfinished training's) through model_spec_from_json, as load_model_dir and `train --resume` read
// them. A bad description must end in InputError naming the source; anything else (another
// exception, a sanitizer report, a timeout, a huge allocation) is a finding. An accepted one must
// survive to_json -> model_spec_from_json unchanged.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <string>

#include "trussseg/core/error.hpp"
#include "trussseg/learn/model_spec.hpp"

namespace {

[[noreturn]] void finding(const char* what) {
  std::fprintf(stderr, "fuzz_model finding: %s\n", what);
  std::abort();
}

bool starts_with(const char* text, const char* prefix) { return std::string(text).rfind(prefix, 0) == 0; }

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const nlohmann::json j = nlohmann::json::parse(data, data + size, nullptr, false);
  if (j.is_discarded()) return 0;  // the loaders refuse malformed JSON before the architecture
  // A whole model.json or run.json holds it under "architecture"; a bare one is tried as well.
  const nlohmann::json& arch = j.is_object() && j.contains("architecture") ? j["architecture"] : j;
  using namespace trussseg::learn;
  try {
    const ModelSpec spec = model_spec_from_json(arch, "fuzz.json");
    const nlohmann::json again = to_json(spec);
    if (to_json(model_spec_from_json(again, "again.json")) != again) finding("architecture changed in a round trip");
  } catch (const trussseg::InputError& e) {
    if (!starts_with(e.what(), "fuzz.json") && !starts_with(e.what(), "again.json"))
      finding("error message does not start with the file name");
  }
  return 0;
}
