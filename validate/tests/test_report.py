"""The report (issue 14, item 5): rendered in headless Chromium, every image
and link resolves, the page is not blank; relative paths, so a moved copy
redraws or says clearly what it cannot; the headline is the judged run;
polar views for the over-the-pole variants.

The screenshot is kept as a test artifact: build/test-artifacts/report.png
(printed by the test; pytest -s shows it).
"""

from __future__ import annotations

import base64
import html.parser
import json
import math
import shutil
import subprocess
import sys
from pathlib import Path
from urllib.parse import unquote, urlparse

import numpy as np
import pytest

from sphsw_validate.metrics import verdict
from sphsw_validate.report import campaign_report, figures
from tests import synthetic as syn
from tests.test_campaign_faults import campaign

ROOT = Path(__file__).resolve().parents[2]
ARTIFACTS = ROOT / "build" / "test-artifacts"
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")


class Page(html.parser.HTMLParser):
    def __init__(self):
        super().__init__()
        self.images, self.links, self.ids, self.text = [], [], set(), []

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if "id" in a:
            self.ids.add(a["id"])
        if tag == "img":
            self.images.append(a.get("src", ""))
        if tag == "a" and "href" in a:
            self.links.append(a["href"])

    def handle_data(self, data):
        self.text.append(data)


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    """A report of the fake solver's two cases, one of them crashed (ERROR row)."""
    tmp = tmp_path_factory.mktemp("report")
    p = campaign(tmp, env={"FAKE_SPHSW": "W2=crash"})
    assert p.returncode == 1, p.stdout + p.stderr
    (rep,) = (tmp / "reports").iterdir()
    return rep


def check_resolves(rep: Path, page: Page):
    assert page.images, "no image"
    for src in page.images:
        if src.startswith("data:image/png;base64,"):
            data = base64.b64decode(src.split(",", 1)[1])
        else:
            data = (rep / unquote(src)).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n", src[:60]
    assert page.links
    for href in page.links:
        u = urlparse(href)
        assert not u.scheme and not href.startswith("/"), f"not relative: {href}"
        if href.startswith("#"):
            assert href[1:] in page.ids, f"no anchor {href}"
        else:
            assert (rep / unquote(u.path)).exists(), f"link to a missing file: {href}"


def render_in_chromium(folder: Path, screenshot: str, tmp_path: Path) -> str:
    """Renders folder/index.html in headless Chromium: asserts that the
    screenshot (build/test-artifacts/SCREENSHOT) is not blank (a few per cent
    of its pixels far from white: text, tables, maps; a blank or
    unstyled-error page has none) and that every link and image of the DOM
    after the scripts ran resolves; returns that DOM."""
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    shot = ARTIFACTS / screenshot
    shot.unlink(missing_ok=True)
    base = [CHROMIUM, "--headless=new", "--no-sandbox", "--disable-gpu",
            "--disable-dev-shm-usage", f"--user-data-dir={tmp_path / 'profile'}",
            "--window-size=1280,2400"]
    url = (folder / "index.html").as_uri()
    p = subprocess.run([*base, f"--screenshot={shot}", url], capture_output=True, text=True,
                       timeout=180)
    assert p.returncode == 0 and shot.is_file(), p.stderr[-2000:]
    print(f"\nscreenshot: {shot}")
    import matplotlib.image
    img = matplotlib.image.imread(shot)
    ink = np.mean(np.min(img[..., :3], axis=-1) < 0.6)
    assert ink > 0.02, f"blank page? {ink:.3%} of the pixels are dark"
    dom = subprocess.run([*base, "--virtual-time-budget=5000", "--dump-dom", url],
                         capture_output=True, text=True, timeout=180).stdout
    page = Page()
    page.feed(dom)
    check_resolves(folder, page)
    return dom


def test_every_image_and_link_resolves_and_paths_are_relative(folder):
    page = Page()
    page.feed((folder / "index.html").read_text())
    check_resolves(folder, page)
    for want in ("metrics.json", "metrics.csv", "#summary", "#runs", "#provenance"):
        assert want in page.links, want
    assert any(h.endswith("/run.log") for h in page.links)
    assert any(h.endswith("/run.nc") for h in page.links)
    m = json.loads((folder / "metrics.json").read_text())
    for r in m["runs"]:
        for k in ("run_file", "run_folder", "run_log", "reference"):
            assert not r.get(k) or not Path(r[k]).is_absolute(), (k, r[k])
    assert not Path(m["campaign"]["runs_dir"]).is_absolute()
    assert str(ROOT) not in (folder / "metrics.json").read_text()
    # the Markdown links too
    md = (folder / "index.md").read_text()
    assert "[metrics.json](metrics.json)" in md and "/run.log)" in md


@pytest.mark.skipif(not CHROMIUM, reason="needs chromium (tests/install_dependencies.sh)")
def test_renders_in_headless_chromium(folder, tmp_path):
    """Chromium renders the page (the DOM after the scripts ran has the tables) and the
    screenshot is not blank: a few per cent of its pixels are far from white (text,
    tables, maps; a blank or unstyled-error page has none)."""
    dom = render_in_chromium(folder, "report.png", tmp_path)
    assert "ERROR" in dom and "a fake crash" in dom
    assert 'title="sort"' in dom, "the sorting script did not run"


def test_a_moved_copy_keeps_its_maps_or_says_it_cannot(folder, tmp_path):
    """validate report on a copy elsewhere: the run files are not found relative to it,
    so the maps are kept from the copy and stderr says so; without them, it says which
    map is missing and why. Exit 0 in both: the report is written."""
    copy = tmp_path / "elsewhere" / "copy"
    shutil.copytree(folder, copy)
    cmd = [sys.executable, "-m", "sphsw_validate", "report", str(copy / "metrics.json")]
    p = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    assert "map of W3 kept from the earlier report" in p.stderr and "not found" in p.stderr
    assert (copy / "map_W3.png").is_file()
    assert "kept from the earlier report" in (copy / "index.html").read_text()
    (copy / "map_W3.png").unlink()
    p = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    assert "no map of W3:" in p.stderr and "run.nc" in p.stderr
    assert not (copy / "map_W3.png").exists()
    # the original, where the run files are, redraws its maps
    p = subprocess.run([sys.executable, "-m", "sphsw_validate", "report",
                        str(folder / "metrics.json")], cwd=ROOT, capture_output=True,
                       text=True, timeout=300)
    assert p.returncode == 0 and p.stderr == "", p.stderr
    assert (folder / "map_W3.png").is_file()


def test_figures_drawn_in_workers_are_those_drawn_inline(folder, tmp_path, monkeypatch):
    """The figures are drawn in worker processes when there are cores for them
    (figures.figure_pool); on one core, in this process: the same files, byte
    for byte (Agg draws the same pixels in either), and the same pages."""
    m = json.loads((folder / "metrics.json").read_text())
    pooled, inline = tmp_path / "pooled", tmp_path / "inline"
    monkeypatch.setattr(figures.os, "sched_getaffinity", lambda pid: {0, 1})
    with figures.figure_pool() as pool:
        assert not isinstance(pool, figures.InlinePool)
    campaign_report.write(pooled, m, base=folder)
    monkeypatch.setattr(figures.os, "sched_getaffinity", lambda pid: {0})
    with figures.figure_pool() as pool:
        assert isinstance(pool, figures.InlinePool)
    campaign_report.write(inline, m, base=folder)
    names = sorted(f.name for f in pooled.iterdir())
    assert names == sorted(f.name for f in inline.iterdir())
    assert sum(n.endswith(".png") for n in names) >= 3, names
    for n in names:
        assert (pooled / n).read_bytes() == (inline / n).read_bytes(), n


def test_headline_is_the_run_the_verdict_judged():
    """W3 in issue 14: the headline showed another run's l2 beside the verdict's reason."""
    rows = [{"case": "W3", "method": "sph", "n": 40962, "days": 5.0, "l2_h": 5.9e-3,
             "thresholds": {}, "thresholds_missed": []},
            {"case": "W3", "method": "sph", "n": 10242, "days": 5.0, "l2_h": 6.56e-3,
             "thresholds": {"l2_h": 2e-3}, "thresholds_missed": ["l2_h = 0.00656 > 0.002"]},
            {"case": "W3", "method": "sph", "n": 2562, "days": 5.0, "l2_h": 1.0e-2,
             "thresholds": {}, "thresholds_missed": []}]
    assert verdict.headline_run(rows)["n"] == 10242
    assert verdict.headline_run([rows[0], rows[2]])["n"] == 40962   # none judged


def test_polar_views_for_over_the_pole_variants(tmp_path):
    th, la = syn.lat_lon_mesh()
    h = (1000 + 200 * np.cos(th) ** 2)[None]
    fl = {"h": h, "u": 0 * h, "v": 0 * h}
    run = syn.write(tmp_path / "run.nc", [1.0], {**fl, "h": h * 1.001})
    ref = syn.write(tmp_path / "ref.nc", [1.0], fl)
    sizes = {}
    for alpha in (0.0, math.pi / 2):
        r = {"case": "W2", "variant": f"alpha={alpha:g}", "resolution": "N642",
             "time_days": 1.0, "run_file": str(run), "reference": str(ref),
             "reference_kind": "analytic", "variant_parameters": {"alpha": alpha}}
        out = tmp_path / f"a{alpha:g}"
        out.mkdir()
        assert figures.over_the_pole(r) == (alpha > 1)
        name = figures.map_figure(r, out)
        import matplotlib.image
        sizes[alpha] = matplotlib.image.imread(out / name).shape[0]
    assert sizes[math.pi / 2] > 1.3 * sizes[0.0]   # a row of polar views more
