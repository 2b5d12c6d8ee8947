// trussseg: command-line front end. All real work is in the library; this file only wires the
// subcommands and maps failures to exit codes (0 ok, 2 bad usage or bad input, 1 internal error).
#include <cstdio>
#include <exception>
#include <iostream>

#include "commands.hpp"
#include "trussseg/core/allocator.hpp"
#include "trussseg/core/environment_error.hpp"
#include "trussseg/core/error.hpp"
#include "trussseg/core/printable.hpp"
#include "trussseg/version.hpp"

int main(int argc, char** argv) {
  // segment / evaluate / tune run scan after scan: keep freed buffers instead of page-faulting them
  // back in for every scan (core/allocator.hpp).
  trussseg::retain_freed_memory();
  CLI::App app{"trussseg: find the bars of lattice structures (trusses) in 3D LiDAR scans"};
  app.name("trussseg");
  app.set_version_flag("--version", std::string("trussseg ") + trussseg::kVersion);
  app.require_subcommand(1);
  app.fallthrough(false);

  using namespace trussseg::cli;
  add_info_command(app);
  add_truss_command(app);
  add_simulate_command(app);
  add_render_command(app);
  add_segment_command(app);
  add_evaluate_command(app);
  add_tune_command(app);
  add_train_command(app);
  add_verify_command(app);
  add_faces_command(app);
  add_map_command(app);
  add_report_command(app);

  refuse_signed_unsigned(app);

  // CLI11 reports an unknown first word only as "a subcommand is required"; name it instead.
  if (argc > 1 && argv[1][0] != '-') {
    bool known = false;
    for (const auto* sub : app.get_subcommands({})) known = known || sub->check_name(argv[1]);
    if (!known) {
      std::cerr << "trussseg: error: unknown subcommand '" << trussseg::printable(argv[1])
                << "' (run 'trussseg --help')\n";
      return 2;
    }
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // Point at the help of the subcommand whose options were wrong, where those options are listed.
    const auto used = app.get_subcommands();
    const std::string help = used.empty() ? "trussseg --help" : "trussseg " + used.front()->get_name() + " --help";
    std::cerr << "trussseg: error: " << trussseg::printable(e.what()) << " (run '" << help << "')\n";
    return 2;
  } catch (const trussseg::InputError& e) {
    // printable(): messages quote file names and file contents; no raw byte reaches the terminal.
    std::cerr << "trussseg: error: " << trussseg::printable(e.what()) << "\n";
    return 2;
  } catch (const trussseg::EnvironmentError& e) {
    std::cerr << "trussseg: error: " << e.what() << "\n";
    return 2;
  } catch (const std::bad_alloc&) {
    std::cerr << "trussseg: error: out of memory\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "trussseg: internal error: " << trussseg::printable(e.what()) << "\n";
    return 1;
  }
  return 0;
}
