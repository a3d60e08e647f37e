"""Command line: sphsw-validate {score,convergence,find-reference,campaign,report,
                                     compare,bitwise,wave-phase,history} ...

Exit status: 0 verdict PASS, 1 verdict FAIL (the JSON is still printed),
2 bad input or usage (one line on stderr, nothing on stdout).
"""

from __future__ import annotations

import argparse
import os
import sys

from .campaign import command as campaign_command, options as campaign_options
from .compare import bitwise, command as compare_command
from .errors import ValidationError
from .history import command as history_command
from .metrics import commands as metric_commands, wave_phase
from .report import campaign_report, models as models_report
from .version import version_text

EXIT_INPUT = 2

# Each subcommand's main(args) -> exit status.
COMMANDS = {"score": metric_commands.score_main, "convergence": metric_commands.convergence_main,
            "find-reference": metric_commands.find_reference_main,
            "campaign": campaign_command.main, "report": lambda a: _report(a),
            "compare": compare_command.main, "bitwise": bitwise.main,
            "wave-phase": wave_phase.main, "history": history_command.main}


def _report(a) -> int:
    """validate report: a campaign's report redrawn, or other models' (--models)."""
    if a.models is None:
        return campaign_report.main(a)
    if a.metrics is not None:
        raise ValidationError("give METRICS.json (a campaign's report) or --models (with "
                              "--campaign METRICS.json), not both")
    return models_report.main(a)


class OneLineParser(argparse.ArgumentParser):
    """Usage errors as one line on stderr and exit status 2 (argparse's own
    print the whole usage first); subcommands' parsers are of this class too."""

    def error(self, message):
        self.exit(EXIT_INPUT, f"{self.prog}: error: {message} (see --help)\n")


def _parser(prog: str = "python3 -m sphsw_validate") -> argparse.ArgumentParser:
    p = OneLineParser(
        prog=prog,
        description="Score sphsw field files against references "
                    "(Williamson et al. 1992, sec. 4). Talks to the solver only through files.",
        epilog="Exit status: 0 PASS, 1 FAIL (JSON still printed), 2 bad input.")
    p.add_argument("--version", action="version", version=version_text(prog),
                   help="version, git commit and where the code comes from")
    sub = p.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    metric_commands.add_parsers(sub)
    campaign_options.add_parser(sub)
    campaign_report.add_parser(sub)
    compare_command.add_parser(sub)
    bitwise.add_parser(sub)
    wave_phase.add_parser(sub)
    history_command.add_parser(sub)
    return p


def main(argv=None, prog: str = "python3 -m sphsw_validate") -> int:
    a = _parser(prog).parse_args(argv)
    try:
        return COMMANDS[a.command](a)
    except ValidationError as e:
        print(f"validate: {e}", file=sys.stderr)
        return EXIT_INPUT
    except Exception as e:  # a malformed file can upset netCDF4/numpy in other ways
        if os.environ.get("VALIDATE_DEBUG"):
            raise
        msg = " ".join(f"{type(e).__name__}: {e}".split())
        print(f"validate: unexpected error (set VALIDATE_DEBUG=1 for a traceback): {msg}",
              file=sys.stderr)
        return EXIT_INPUT


def console() -> None:
    """The `sphsw-validate` command."""
    sys.exit(main(prog="sphsw-validate"))


if __name__ == "__main__":
    sys.exit(main())
