// trussseg verify DIR: checks a simulated dataset against its manifest (see sim/dataset.hpp).
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>

#include "commands.hpp"
#include "trussseg/core/error.hpp"
#include "trussseg/core/printable.hpp"
#include "trussseg/sim/dataset.hpp"

namespace trussseg::cli {

void add_verify_command(CLI::App& app) {
  auto dir = std::make_shared<std::string>();
  auto* cmd = app.add_subcommand("verify", "Check a simulated dataset: every scan present and matching its manifest");
  cmd->add_option("DIR", *dir, "Dataset directory (written by trussseg simulate)")->required();
  cmd->callback([dir] {
    const std::vector<DatasetProblem> problems = verify_dataset(*dir);
    if (problems.empty()) {
      std::printf("verify: %s: every scan is present and matches its manifest\n", dir->c_str());
      return;
    }
    constexpr std::size_t kShown = 20;
    for (std::size_t i = 0; i < problems.size() && i < kShown; ++i)
      std::fprintf(stderr, "verify: %s\n",
                   printable(*dir + "/" + problems[i].file + ": " + problems[i].what).c_str());
    if (problems.size() > kShown) std::fprintf(stderr, "verify: ... and %zu more\n", problems.size() - kShown);
    std::uint64_t scans = 0;
    for (const auto& p : problems) scans += p.scans;
    throw InputError(*dir + ": " + std::to_string(scans) +
                     " scan(s) missing or damaged; re-run the same simulate command to redo them");
  });
}

}  // namespace trussseg::cli
