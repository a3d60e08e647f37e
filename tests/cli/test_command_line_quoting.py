"""The command line a file records (attributes command_line and history) is
the command as a POSIX shell reads it (issue 37, "identities exact";
solver/file_contract/shell_quote.hpp): words with spaces or shell
characters are single-quoted, so that pasting the line runs the same
command. Before, sphsw-spectral --variant 'u0 doubled' was recorded as
--variant u0 doubled, which a shell reads as two words."""
import os
import shlex
import subprocess

import pytest

netCDF4 = pytest.importorskip("netCDF4")


def recorded(path):
    with netCDF4.Dataset(path) as ds:
        return ds.getncattr("command_line"), ds.getncattr("history")


def check_round_trip(path, args):
    line, history = recorded(path)
    words = shlex.split(line)
    # argv[0] is the program's portable path; an absolute path elsewhere is
    # recorded by its file name (file_contract.md, command_line)
    assert words[1:] == [os.path.basename(a) if os.path.isabs(a) else a for a in args], line
    assert history.endswith(" " + line)
    return line


def test_spectral_records_a_command_a_shell_reruns(spectral, tmp_path):
    out = tmp_path / "it's a run.nc"
    args = ["run", "--case", "W2", "--variant", "u0 doubled", "-T", "10", "--days", "0.1", "--dt", "4320", "-q",
            "--out", str(out)]
    p = subprocess.run([spectral] + args, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    line = check_round_trip(out, args)
    assert "--variant 'u0 doubled'" in line and "'it'\\''s a run.nc'" in line
    # pasted into sh (in the output's folder, where the file name now points)
    rerun = line.replace(shlex.split(line)[0], shlex.quote(spectral), 1)
    (tmp_path / "again").mkdir()
    p = subprocess.run(["sh", "-c", rerun], cwd=tmp_path / "again", capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    assert (tmp_path / "again" / "it's a run.nc").exists()


def test_reference_records_a_quoted_command(sphsw, tmp_path):
    out = tmp_path / "ref erence.nc"
    args = ["reference", "--case", "W2", "--variant", "u0 doubled", "--output-days", "0,1", "--out", str(out)]
    p = subprocess.run([sphsw] + args, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    line = check_round_trip(out, args)
    assert "--variant 'u0 doubled'" in line and "'ref erence.nc'" in line
