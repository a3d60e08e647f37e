// sphsw: Lagrangian SPH shallow water solver on the rotating sphere.
#include "solver/cli/commands.hpp"

#include "solver/file_contract/provenance.hpp"

#include <mpi.h>

#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <map>
#include <new>

int main(int argc, char** argv) {
  // Started without mpirun (a singleton), Open MPI 4 forks a helper daemon
  // (orted) in MPI_Init in case the process calls MPI_Comm_spawn, which
  // sphsw never does: about 0.25 s of every run's start on the project's
  // machine, a few seconds of a campaign. Under mpirun the parameter is
  // not read; a user's own setting of it is kept.
  setenv("OMPI_MCA_ess_singleton_isolated", "1", 0);
  MPI_Init(&argc, &argv);
  int rank = 0, ranks = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &ranks);
  // Errors are the same on every rank (every rank parses the same command
  // line and follows the same collective path), so rank 0 alone reports.
  auto report = [rank](const std::string& line) {
    if (rank == 0) std::cerr << line << "\n";
  };
  int status = 0;
  {
    CLI::App app{"sphsw: SPH for the shallow water equations on a rotating sphere, descended from the purely\n"
                 "Lagrangian method of Capecelatro (2018); the default scheme remaps the flow onto a fixed\n"
                 "reference set every 10 steps (--remap-every 0: purely Lagrangian). With the standard test\n"
                 "cases of Williamson et al. (1992)."};
    app.require_subcommand(1);
    app.set_version_flag("--version", sphsw::format::version_text("sphsw"), "version, git commit and build type");
    std::map<std::string, sphsw::cli::Command> commands;
    sphsw::cli::Command run;
    try {
      commands["run"] = sphsw::cli::add_run_command(app, argc, argv);
      commands["reference"] = sphsw::cli::add_reference_command(app, argc, argv);
      commands["cases"] = sphsw::cli::add_cases_command(app, argc, argv);
      app.parse(argc, argv);
      for (auto* sub : app.get_subcommands()) {
        if (ranks > 1 && sub->get_name() != "run")
          throw std::runtime_error("sphsw " + sub->get_name() + " runs on one rank; got " + std::to_string(ranks));
        run = commands.at(sub->get_name());
      }
      status = run ? run() : 0;
    } catch (const CLI::CallForHelp& e) {
      status = rank == 0 ? app.exit(e) : 0;
    } catch (const CLI::CallForAllHelp& e) {
      status = rank == 0 ? app.exit(e) : 0;
    } catch (const CLI::CallForVersion& e) {
      status = rank == 0 ? app.exit(e) : 0;
    } catch (const CLI::ParseError& e) {
      // One line, as for every other error; --help has the details. Exit 2
      // for bad usage (README), not CLI11's own codes (104, 106, 109, ...).
      report(std::string("sphsw: error: ") + e.what() + " (see --help)");
      status = 2;
    } catch (const std::bad_alloc&) {
      // Past the up-front estimate (solver/run/memory_estimate.hpp): one
      // line that says what happened, not a bare std::bad_alloc.
      std::cerr << "sphsw: error: out of memory (std::bad_alloc)" << (rank ? " on rank " + std::to_string(rank) : "")
                << "; try fewer --particles, fewer ranks per machine, or free memory\n";
      if (sphsw::cli::in_collective_phase()) MPI_Abort(MPI_COMM_WORLD, 2);
      status = 2;
    } catch (const std::exception& e) {
      if (sphsw::cli::in_collective_phase()) {
        // Maybe this rank alone failed, and the others wait in a collective:
        // say it from here and end the whole job.
        std::cerr << "sphsw: error: " << e.what() << (rank ? " (rank " + std::to_string(rank) + ")" : "") << "\n";
        MPI_Abort(MPI_COMM_WORLD, 2);
      }
      report(std::string("sphsw: error: ") + e.what());
      status = 2;
    }
  }
  MPI_Finalize();
  return status;
}
