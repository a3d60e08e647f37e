// Subcommands of the sphsw executable. Each adds itself to the CLI11 app and
// returns the function that runs it.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>

namespace sphsw::cli {

using Command = std::function<int()>;

Command add_run_command(CLI::App& app, int argc, const char* const* argv);
Command add_reference_command(CLI::App& app, int argc, const char* const* argv);
Command add_cases_command(CLI::App& app, int argc, const char* const* argv);

// True while the ranks are inside collective calls of a run (from the
// Simulation's construction to the last gather). An error raised on one rank
// there could leave the others waiting in a collective for ever, so main()
// aborts the whole job instead of returning.
bool& in_collective_phase();

} // namespace sphsw::cli
