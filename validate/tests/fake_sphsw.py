#!/usr/bin/python3
"""A fake sphsw for the campaign's tests: `cases --json` prints a two-case
catalog (W2, and W3 marked expected_failure, both with analytic
references), `run` and `reference` write small files of the file contract
(synthetic.py) within a second. Its behaviour per case comes from
FAKE_SPHSW, e.g. `W3=crash,W2=sleep:3`:

    crash       print an error line and exit 1, no file
    unstable    blow up as sphsw does (exit 3): its "sphsw: unstable: step 7, day 0.5:
                ..." line, and OUT.last-good.nc (completed = 0, `incomplete`)
    S:how       the same, only for a run with --scheme S (e.g. paper:unstable)
    sleep:S     sleep S seconds, then write the run file as usual

Each `run` writes its pid to $FAKE_SPHSW_PIDS/<pid> when that is set, so a
test can check that no run outlives its campaign.

`run --help` lists --scheme and --run-digest unless FAKE_SPHSW_OLD=1 (a
solver before 190bf6f: no --scheme; its runs then refuse --scheme, exit 2).

`cases --json --catalog DIR` prints DIR/catalog.json when there is one (a
test's own catalog, as --cases-dir gives it); a run reads the same file
from $SPHSW_CATALOG_DIR and scales its depth error by the case's `[solver]
eta` (default 1), so a catalog edit changes the result as it would the
solver's. `run --run-digest HEX` stores HEX as the attribute run_digest,
as sphsw does; other options (--cfl 0.4, --jitter ...) are accepted and
scale the error by their values' digits, so 0.4 and 0.4000001 differ.
FAKE_SPHSW_ERROR (default 1e-3) is the depth error of this "build".
"""

import argparse
import json
import os
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # validate/: the package sphsw_validate

VARIANT = {"name": "alpha=0", "slug": "alpha0", "alpha": 0.0, "days": 1.0,
           "output_days": [1.0], "reference": "analytic"}


def entry(cid, thresholds):
    return {"id": cid, "title": f"fake {cid}", "source": "test", "file": f"{cid}.toml",
            "reference": "analytic", "available": True, "reason": "", "physics": {},
            "parameters": {}, "days": 1.0, "output_days": [1.0], "ladder": [642],
            "variants": [dict(VARIANT)], "thresholds": thresholds, "solver": {},
            "spectral": None}


CATALOG = [entry("W2", {}), entry("W3", {"expected_failure": "a fake expected failure"})]


def catalog(folder):
    if folder and (Path(folder) / "catalog.json").is_file():
        return json.loads((Path(folder) / "catalog.json").read_text())
    return CATALOG


def behaviour(case, scheme=None):
    """This run's behaviour: FAKE_SPHSW's CASE=how; how = "S:what" only for a run
    of --scheme S (a run of another scheme, or of the default, behaves normally)."""
    for item in os.environ.get("FAKE_SPHSW", "").split(","):
        if "=" in item:
            k, v = item.split("=", 1)
            if k.strip().upper() == case.upper():
                v = v.strip()
                if ":" in v and v.split(":", 1)[0] not in ("sleep",):
                    want, v = v.split(":", 1)
                    if want != scheme:
                        continue
                return v
    return ""


def main():
    if sys.argv[1:3] == ["cases", "--json"]:
        folder = sys.argv[4] if sys.argv[3:4] == ["--catalog"] else None
        print(json.dumps(catalog(folder)))
        return 0
    old = os.environ.get("FAKE_SPHSW_OLD") == "1"
    if sys.argv[1:3] == ["run", "--help"]:
        print("usage: sphsw run [options]\n  --case ID\n  --out FILE\n  --run-digest HEX"
              + ("" if old else "\n  --scheme NAME=remapped"))
        return 0
    p = argparse.ArgumentParser()
    p.add_argument("command")
    p.add_argument("-q", action="store_true")
    p.add_argument("--case")
    p.add_argument("--alpha", type=float, default=0.0)
    p.add_argument("--particles", type=int, default=642)
    p.add_argument("--days", type=float)
    p.add_argument("--output-days")
    p.add_argument("--out")
    p.add_argument("--variant")
    p.add_argument("--run-digest", help="stored as the attribute run_digest")
    p.add_argument("--scheme")
    a, extra = p.parse_known_args()
    if a.scheme and old:
        print("sphsw: error: unknown option --scheme", file=sys.stderr)
        return 2
    how = behaviour(a.case, a.scheme)
    if a.command == "run":
        if os.environ.get("FAKE_SPHSW_PIDS"):
            Path(os.environ["FAKE_SPHSW_PIDS"], str(os.getpid())).write_text(a.out)
        if how == "crash":
            print("sphsw: error: a fake crash", file=sys.stderr)
            return 1
        if how == "unstable":
            import numpy as np
            from tests import synthetic as syn
            th, _ = syn.lat_lon_mesh()
            fl = {"h": np.broadcast_to(1000 + 0 * th, (1,) + th.shape).copy(),
                  "u": np.zeros((1,) + th.shape), "v": np.zeros((1,) + th.shape)}
            why = "step 7, day 0.5: particle 3: depth h = -3 (must be > 0)"
            last = a.out + ".last-good.nc"
            syn.write(last, [0.43], fl, attrs=syn.run_attrs(
                case=a.case, resolution=f"N{a.particles}", run_days=0.43, completed=0,
                incomplete=f"the run blew up at {why}; this is the last state that passed "
                           f"the stability check"),
                diag=syn.diagnostics(days=0.43))
            print(f"sphsw: unstable: {why}; the last good state (step 6, day 0.43) is in "
                  f"{last} (--restart {last} --cfl C with C below 0.4 continues it; the same "
                  f"options blow up again at the same step); nothing written to {a.out}",
                  file=sys.stderr)
            return 3
        if how.startswith("sleep:"):
            time.sleep(float(how.split(":", 1)[1]))
    import numpy as np
    from tests import synthetic as syn
    days = [float(x) for x in a.output_days.split(",")]
    th, _ = syn.lat_lon_mesh()
    shape = (len(days),) + th.shape
    err = 0.0 if a.command == "reference" else float(os.environ.get("FAKE_SPHSW_ERROR", "1e-3"))
    entry = next((c for c in catalog(os.environ.get("SPHSW_CATALOG_DIR"))
                  if c["id"].upper() == str(a.case).upper()), {})
    err *= float((entry.get("solver") or {}).get("eta", 1.0))
    for w in extra:      # another option's value, digit for digit, changes the result
        try:
            err *= 1.0 + 1e-3 * float(w)
        except ValueError:
            pass
    fl = {"h": np.broadcast_to(1000 + 200 * np.cos(th) ** 2 * (1 + err * np.sin(th)),
                               shape).copy(),
          "u": np.broadcast_to(20 * np.cos(th), shape).copy(), "v": np.zeros(shape)}
    tmp = a.out + f".partial.{os.getpid()}"
    if a.command == "reference":
        syn.write(tmp, days, fl, attrs={"case": a.case, "alpha": a.alpha})
    else:
        attrs = syn.run_attrs(case=a.case, alpha=a.alpha, resolution=f"N{a.particles}",
                              run_days=a.days, completed=1, ranks=1)
        if a.run_digest:
            attrs["run_digest"] = a.run_digest
        syn.write(tmp, days, fl, attrs=attrs,
                  diag=syn.diagnostics(days=days[-1], h_min=1000, h_max=1200))
    os.replace(tmp, a.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
