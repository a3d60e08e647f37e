"""--ranks R: how the campaign builds an SPH run's command under MPI, its
environment and the number of runs at a time. Runs no MPI program (the
launcher, its version and the user id are faked)."""

from __future__ import annotations

from pathlib import Path

import pytest

from sphsw_validate.campaign import execute
from sphsw_validate.campaign.planned_run import Run
from sphsw_validate.__main__ import main as validate_main
from sphsw_validate.errors import ValidationError

OPEN_MPI = "mpirun (Open MPI) 4.1.4\n\nReport bugs to http://www.open-mpi.org/community/help/\n"
MPICH = "HYDRA build details:\n    Version:                                 4.0.2\n"


def which_of(*present):
    return lambda name: f"/opt/mpi/bin/{name}" if name in present else None


def sph_run(tmp: Path) -> Run:
    v = {"name": "default", "alpha": 0.0, "output_days": [1.0]}
    return Run("W2", v, "sph", 642, 1.0, [1.0], tmp, "analytic", {})


def test_launcher_found_in_order_and_flavour():
    l = execute.find_mpi_launcher(which_of("mpirun", "mpiexec"), lambda p: OPEN_MPI)
    assert l == execute.MpiLauncher("/opt/mpi/bin/mpirun", True)
    l = execute.find_mpi_launcher(which_of("mpiexec"), lambda p: MPICH)
    assert l == execute.MpiLauncher("/opt/mpi/bin/mpiexec", False)
    assert execute.is_open_mpi("mpiexec (OpenRTE) 4.1.4")


def test_no_launcher_is_a_clear_error():
    with pytest.raises(ValidationError, match="neither mpirun nor mpiexec is on PATH"):
        execute.find_mpi_launcher(which_of(), lambda p: "")


def test_prefix_oversubscribes_only_past_the_cores_with_open_mpi():
    ompi = execute.MpiLauncher("/usr/bin/mpirun", True)
    assert ompi.prefix(1, 2) == []
    assert ompi.prefix(2, 2) == ["/usr/bin/mpirun", "-n", "2"]
    assert ompi.prefix(4, 2) == ["/usr/bin/mpirun", "-n", "4", "--oversubscribe"]
    mpich = execute.MpiLauncher("/usr/bin/mpiexec", False)
    assert mpich.prefix(4, 2) == ["/usr/bin/mpiexec", "-n", "4"]


def test_runner_command(tmp_path):
    ompi = execute.MpiLauncher("/usr/bin/mpirun", True)
    r = sph_run(tmp_path)
    out = tmp_path / "run.nc"
    one = execute.Runner(Path("/b/sphsw"), None, 1, False, print, None, 2).command(r, out)
    assert one[:2] == ["/b/sphsw", "run"] and "--particles" in one
    four = execute.Runner(Path("/b/sphsw"), None, 4, False, print, ompi, 2).command(r, out)
    assert four == ["/usr/bin/mpirun", "-n", "4", "--oversubscribe", *one]
    two = execute.Runner(Path("/b/sphsw"), None, 2, False, print, ompi, 8).command(r, out)
    assert two == ["/usr/bin/mpirun", "-n", "2", *one]
    # the spectral model runs on one process whatever --ranks is
    s = Run("W2", r.variant, "spectral", 42, 1.0, [1.0], tmp_path, "spectral", {})
    spec = execute.Runner(Path("/b/sphsw"), Path("/b/spectral"), 4, False, print, ompi, 2)
    assert spec.command(s, out)[0] == "/b/spectral"


def test_run_env_as_root_only():
    base = {"PATH": "/usr/bin"}
    env = execute.run_env(base, euid=0)
    assert env["OMPI_ALLOW_RUN_AS_ROOT"] == "1" and env["OMPI_ALLOW_RUN_AS_ROOT_CONFIRM"] == "1"
    assert env["PATH"] == "/usr/bin" and base == {"PATH": "/usr/bin"}
    env = execute.run_env(base, euid=1000)
    assert "OMPI_ALLOW_RUN_AS_ROOT" not in env and "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM" not in env


@pytest.mark.parametrize("jobs,cores,ranks,expected", [
    (0, 8, 1, 8), (0, 8, 2, 4), (0, 8, 3, 2), (0, 2, 4, 1), (3, 8, 2, 3), (6, 8, 2, 4)])
def test_parallel_runs(jobs, cores, ranks, expected):
    assert execute.parallel_runs(jobs, cores, ranks) == expected


def test_campaign_without_launcher_exits_2(tmp_path, monkeypatch, capsys):
    """--ranks 2 with neither mpirun nor mpiexec: exit 2 and one line, before any run."""
    tiers = tmp_path / "tiers.toml"
    tiers.write_text('[tiers.tiny]\ndescription = "x"\nvariants = "first"\n'
                     'ladder = [642]\ndays = 0.2\nspectral = []\n')
    fake = tmp_path / "sphsw"
    fake.write_text("#!/bin/sh\nexit 3\n")
    monkeypatch.setattr(execute.shutil, "which", lambda name: None)
    rc = validate_main(["campaign", "--tier", "tiny", "--tiers", str(tiers), "--cases", "W2",
                        "--ranks", "2", "--sphsw", str(fake), "--no-spectral", "--quiet",
                        "--out", str(tmp_path / "runs"), "--report-dir", str(tmp_path / "rep")])
    err = capsys.readouterr().err
    assert rc == 2, err
    assert "mpirun" in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "runs").exists()


def test_failure_lines_quote_the_program_not_mpirun():
    log = ("sphsw: error: no such case\nsphsw: error: no such case\n" + "-" * 74 +
           "\nPrimary job  terminated normally, but 1 process returned\n"
           "a non-zero exit code.\n" + "-" * 74 + "\n")
    assert execute.failure_lines(log) == "sphsw: error: no such case"
    assert execute.failure_lines("a\nb\n\nc\nd\n") == "b | c | d"
    assert execute.failure_lines("") == ""
