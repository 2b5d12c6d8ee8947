#pragma once
// The command-line conventions of the project's programs (trussseg, trussseg_bag), on CLI11: the
// one -o/--out, unsigned options that refuse a sign, --jobs, preset lists in help texts.
#include <CLI/CLI.hpp>

#include <charconv>
#include <cstdint>

#include <string>
#include <utility>
#include <vector>

#include "trussseg/core/error.hpp"

namespace trussseg::cli {
/// `-o,--out`: the one name of every output of every subcommand and tool. `old_name` (e.g.
/// "--output"), when given, is the option's former spelling: still accepted for one release, but
/// hidden from --help; it fills the same value and counts as `-o,--out` for required().
inline CLI::Option* add_out_option(CLI::App& cmd, std::string& out, const std::string& help,
                                   const std::string& old_name = "") {
  CLI::Option* opt = cmd.add_option("-o,--out", out, help);
  if (!old_name.empty()) {
    // Runs after -o's own callback (options are processed in the order they were added), so it
    // adds its value to -o as well: a required -o is then satisfied by the old spelling.
    cmd.add_option(old_name,
                   [&out, opt](const CLI::results_t& r) {
                     out = r.back();
                     opt->add_result(r.back());
                     return true;
                   })
        ->type_name("TEXT")
        ->group("");
  }
  return opt;
}

/// `-o,--out FILE...` of a subcommand with several kinds of output, told apart by the file's
/// extension: `routes` maps each extension (".json") to the value it fills. The former per-kind
/// options (`--json FILE`) fill the same values and stay accepted, hidden from --help, for one
/// release. An unknown extension, or two files of one kind, is an InputError naming the file.
inline void route_outputs(const std::vector<std::string>& outs,
                          const std::vector<std::pair<std::string, std::string*>>& routes) {
  std::string known;
  for (const auto& r : routes) known += (known.empty() ? "" : ", ") + r.first;
  for (const auto& out : outs) {
    std::string* target = nullptr;
    for (const auto& [ext, value] : routes)
      if (out.size() > ext.size() && out.compare(out.size() - ext.size(), ext.size(), ext) == 0) target = value;
    if (!target)
      throw trussseg::InputError("-o " + out + ": unknown kind of output (the name must end in " + known + ")");
    if (!target->empty())
      throw trussseg::InputError("-o " + out + ": a second output of this kind (also " + *target + ")");
    *target = out;
  }
}

/// "a, b, c": for help texts that list presets, so they never go stale.
inline std::string join_names(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

/// CLI11 converts "-1" for an unsigned option by wrapping it (--seed -1 became 2^64 - 1): every
/// unsigned option of `app` and of its subcommands refuses a sign. Signed and bounded options check
/// their own ranges.
inline void refuse_signed_unsigned(CLI::App& app) {
  for (auto* opt : app.get_options())
    if (opt->get_type_name() == "UINT")
      opt->check(CLI::Validator(
          [](std::string& v) {
            return v.find_first_not_of("0123456789") == std::string::npos && !v.empty()
                       ? std::string()
                       : std::string("must be a non-negative integer, got '" + v + "'");
          },
          "UINT"));
  for (auto* sub : app.get_subcommands({})) refuse_signed_unsigned(*sub);
}

/// `--shard I/N` (simulate, evaluate): 0 <= I < N < 2^32. from_chars, not sscanf("%u"): it refuses
/// signs, blanks and values beyond 32 bits, where %u wrapped 4294967297 to 1 and accepted "-1".
inline std::pair<std::uint32_t, std::uint32_t> parse_shard_option(const std::string& s) {
  std::uint32_t i = 0, n = 0;
  const char* end = s.data() + s.size();
  const auto a = std::from_chars(s.data(), end, i);
  const bool ok = a.ec == std::errc() && a.ptr != s.data() && a.ptr < end && *a.ptr == '/' && [&] {
    const auto b = std::from_chars(a.ptr + 1, end, n);
    return b.ec == std::errc() && b.ptr == end && b.ptr != a.ptr + 1;
  }();
  if (!ok || n < 1 || i >= n)
    throw InputError("--shard: '" + s + "' is not I/N with 0 <= I < N < 2^32 (0-based, for example 0/4)");
  return {i, n};
}

/// --jobs of the simulating tools: 0 (all cores) to 4096 threads.
inline void require_jobs(int jobs) {
  if (jobs < 0 || jobs > 4096) throw InputError("--jobs: must be in [0, 4096]");
}

}  // namespace trussseg::cli
