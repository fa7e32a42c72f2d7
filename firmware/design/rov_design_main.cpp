// rov-design: offline design tools (model check, allocation, LQR/LQI, Ziegler–Nichols, bounds). Nothing here runs
// in the control loop; what it designs is written to files the firmware loads.
#include <iostream>

#include "firmware/configio/toml_doc.hpp"
#include "firmware/design/commands.hpp"
#include "firmware/util/cli.hpp"

namespace cli = firmware::cli;

int main(int argc, char** argv) {
  cli::App app{"rov-design: offline design tools for rovctl (model, allocation, lqr, zn, identify, ...)"};
  app.require_subcommand(1);
  firmware::design::add_model_command(app);
  firmware::design::add_allocation_command(app);
  firmware::design::add_lqr_command(app);
  firmware::design::add_zn_command(app);
  firmware::design::add_magcal_command(app);
  firmware::design::add_bound_command(app);
  firmware::design::add_identify_command(app);
  try {
    app.parse(argc, argv);
  } catch (const cli::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  } catch (const firmware::config::ConfigError& e) {
    std::cerr << "rov-design: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "rov-design: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
