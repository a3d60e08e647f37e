"""What a campaign prints when it is done: one row per case, the runs that
failed, the run groups' verdicts, the overall verdict and where the files are.
"""

from __future__ import annotations

from pathlib import Path


def print_summary(m: dict, report_dir: Path, no_report: bool) -> None:
    c = m["campaign"]
    print(f"\n{'case':<6} {'status':<6} {'runs':>4} {'wall s':>8} {'core s':>8}  "
          f"{'headline l2(h)':<34} reasons")
    for s in m["cases"]:
        h = s["headline"]
        head = "-" if not h or h["l2_h"] is None else (
            f"{h['l2_h']:.3e} ({h['resolution']}, day {h['time_days']:g})")
        why = "; ".join(s["reasons"] + s["convergence_failures"])
        print(f"{s['case']:<6} {s['status']:<6} {s['runs']:>4} {s['wall_seconds']:>8.1f} "
              f"{s['core_seconds']:>8.1f}  {head:<34} {why[:120]}")
    result = m["overall"]
    err = [r for r in m["runs"] if r["status"] == "ERROR"]
    fail = [r for r in m["runs"] if r["status"] == "FAIL" and r.get("judged") is not False]
    if err:
        print("\nFailed to run or score:")
        for r in err:
            print(f"  {r['case']} {r['variant']} {r['resolution']}: {'; '.join(r['reasons'])}")
    if fail:
        print("\nMissed thresholds or invalid:")
        for r in fail:
            print(f"  {r['case']} {r['variant']} {r['resolution']}: {'; '.join(r['reasons'])}")
    measured = [r for r in m["runs"] if r.get("judged") is False]
    left = [sk for sk in m.get("skipped") or [] if sk.get("scheme")]
    if measured or left:
        print("\nMeasured, not judged (tiers.toml schemes: the catalog's thresholds are the "
              "default scheme's):")
        for r in measured:
            l2 = r.get("l2_h")
            what = (f"l2(h) {l2:.3e} at day {r['time_days']:g}" if l2 is not None
                    else "; ".join(r["reasons"]) or r["status"])
            if r.get("blow_up"):
                what = "; ".join(r["reasons"])
            print(f"  {r['case']} {r['variant']} {r['resolution']} {r.get('scheme')}: "
                  f"{r['status']}: {what[:160]}")
    for sk in left[:10]:
        print(f"  {sk['case']} {sk['scheme']}: {sk['reason']}")
    if len(left) > 10:
        print(f"  ... and {len(left) - 10} more left out")
    if m.get("groups"):
        print("\nVerdicts (validate/sphsw_validate/tiers.toml groups):")
        for g in m["groups"]:
            for v in g["verdicts"]:
                mark = "met" if v["met"] else "NOT MET" if v["met"] is False else "not run"
                if g.get("judged") is False and v["met"] is False:
                    mark = "not met (measured)"
                print(f"  {g['id']:<28} {mark:<8} {v['rule'][:60]:<60} {'; '.join(v['figures'])[:150]}")
    extra = result.get("measured_run_counts")
    print(f"\n{result['status']}: " + ", ".join(f"{v} {k}" for k, v in result["run_counts"].items())
          + " runs" + (" (and measured, not judged: " + ", ".join(
              f"{v} {k}" for k, v in extra.items()) + ")" if extra else "")
          + f"; campaign {c['id']} took {c['wall_seconds']:.0f} s")
    print(f"metrics: {report_dir / 'metrics.json'}")
    if not no_report:
        print(f"report:  {report_dir / 'index.html'}  ({report_dir / 'index.md'})")
