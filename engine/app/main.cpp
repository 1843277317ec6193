// quadmc command line: a thin layer over the engine library (OpenMC's src/main.cpp).
#include <exception>
#include <iostream>

#include "commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"quadmc: Monte Carlo batch studies of quadrotor flight dynamics", "quadmc"};
  app.require_subcommand(1);
  quadmc::app::add_version_command(app);
  quadmc::app::add_validate_command(app);
  quadmc::app::add_plan_command(app);
  quadmc::app::add_run_command(app);
  quadmc::app::add_rerun_command(app);
  quadmc::app::add_info_command(app);
  quadmc::app::add_merge_command(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::RuntimeError& e) {
    return e.get_exit_code();  // a command's own exit status (it printed why)
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : quadmc::app::kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "quadmc: " << e.what() << "\n";
    return quadmc::app::kExitBadInput;
  }
  return 0;
}
