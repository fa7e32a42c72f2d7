#pragma once
/// Subcommands of `rov-design`, the home of every offline design tool. Each file cmd_<name>.cpp adds one.
#include <string>

namespace firmware::cli {
class App;
}

namespace firmware::design {

void add_model_command(cli::App& app);
void add_allocation_command(cli::App& app);
void add_lqr_command(cli::App& app);
void add_zn_command(cli::App& app);
void add_magcal_command(cli::App& app);
void add_bound_command(cli::App& app);
void add_identify_command(cli::App& app);

}  // namespace firmware::design
