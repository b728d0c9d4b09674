"""index.html in a real headless browser (Debian's chromium): the page loads, a screenshot is taken,
and its tables, images and sorting work. Skips where no browser is installed; in CI (.ci/run
installs chromium) a missing browser is a failure, so the test cannot silently stop running."""
from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
from pathlib import Path
from types import SimpleNamespace

import pytest

from motorde.analysis import report

ROOT = Path(__file__).resolve().parents[2]
BROWSERS = ("chromium", "chromium-browser", "google-chrome")
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
         "--disable-component-update", "--disable-sync", "--no-first-run"]
# Run in the page once it has loaded: count what rendered, sort a table by a click, and write the
# findings into the DOM, which --dump-dom then prints.
PROBE = """<script>
window.addEventListener("load", function () {
  var imgs = Array.prototype.slice.call(document.images);
  var table = document.querySelector("#table-data_quality") || document.querySelector("table.sortable");
  var col = 3, before = [], after = [];
  Array.prototype.forEach.call(table.tBodies[0].rows, function (r) { before.push(r.cells[col].textContent); });
  table.tHead.rows[0].cells[col].click();
  table.tHead.rows[0].cells[col].click();
  Array.prototype.forEach.call(table.tBodies[0].rows, function (r) { after.push(r.cells[col].textContent); });
  var out = {tables: document.querySelectorAll("table.sortable").length,
             images: imgs.length, decoded: imgs.filter(function (i) { return i.complete && i.naturalWidth > 0; }).length,
             details: document.querySelectorAll("td details").length,
             evidence: Array.prototype.map.call(document.querySelectorAll("#table-claims td a"), function (a) {
               return !!document.getElementById(a.getAttribute("href").slice(1)); }),
             sorted: table.tHead.rows[0].cells[col].getAttribute("aria-sort"), before: before, after: after,
             first_heading: document.querySelector("section h2").textContent};
  var pre = document.createElement("pre"); pre.id = "probe"; pre.textContent = JSON.stringify(out);
  document.body.appendChild(pre);
});
</script>"""


def _browser() -> str:
    for name in BROWSERS:
        path = shutil.which(name)
        if path:
            return path
    if os.environ.get("CI"):
        pytest.fail("CI: no headless browser (chromium) installed; .ci/run installs Debian's chromium")
    pytest.skip(f"no headless browser installed (looked for {', '.join(BROWSERS)}); "
                "`apt-get install chromium` to run this test")


def _run(browser: str, tmp: Path, *args: str) -> subprocess.CompletedProcess:
    profile = tmp / f"profile-{len(list(tmp.glob('profile-*')))}"  # a fresh profile for every start
    return subprocess.run([browser, *FLAGS, f"--user-data-dir={profile}", *args], capture_output=True, text=True,
                          timeout=120)


def _probe(browser: str, tmp: Path, report_dir: Path, script: str) -> dict:
    """The findings ``script`` writes into the page once loaded (read back from --dump-dom)."""
    html = (report_dir / "index.html").read_text(encoding="utf-8")
    probe = report_dir / "probe.html"
    probe.write_text(html.replace("</body>", script + "</body>"), encoding="utf-8")
    dom = _run(browser, tmp, "--virtual-time-budget=10000", "--dump-dom", probe.as_uri())
    assert dom.returncode == 0, dom.stderr[-2000:]
    return json.loads(re.search(r'<pre id="probe">(.*?)</pre>', dom.stdout, re.S).group(1).replace("&quot;", '"'))


@pytest.fixture(scope="module")
def page(tmp_path_factory):
    """The committed report's page (what `motorde stats results/` writes: test_fresh_clone_report
    checks it byte for byte, so building it again here would only repeat ~7 s of CPU); built
    afresh where no committed page is found."""
    tmp = tmp_path_factory.mktemp("html")
    committed = ROOT / "results" / "report" / "index.html"
    if committed.is_file():
        (tmp / "report").mkdir()
        shutil.copy2(committed, tmp / "report" / "index.html")  # self-contained: its figures are embedded
        return tmp, SimpleNamespace(out_dir=tmp / "report")
    return tmp, report.build_report(ROOT / "results", tmp / "report", n_boot=100)


def test_page_renders_tables_images_and_sorts(page):
    browser = _browser()
    tmp, res = page
    html = (res.out_dir / "index.html").read_text(encoding="utf-8")
    found = _probe(browser, tmp, res.out_dir, PROBE)
    n_tables = len(re.findall(r'<table class="sortable"', html))
    n_images = len(re.findall(r'<img src="data:image/png;base64,', html))
    assert found["tables"] == n_tables >= 10
    assert found["images"] == n_images >= 1 and found["decoded"] == n_images  # every embedded PNG decodes
    assert found["details"] >= 1                                               # long cells behind a click
    assert len(found["evidence"]) >= 6 and all(found["evidence"])              # C1-C6 evidence: links that resolve
    assert found["first_heading"] == "Summary"
    assert found["sorted"] == "descending" and found["after"] == sorted(found["before"], key=float, reverse=True)


def test_screenshot(page):
    browser = _browser()
    tmp, res = page
    shot = tmp / "index.png"
    p = _run(browser, tmp, "--window-size=1280,2400", f"--screenshot={shot}", (res.out_dir / "index.html").as_uri())
    assert p.returncode == 0 and shot.exists(), p.stderr[-2000:]
    import matplotlib.image as mpimg

    img = mpimg.imread(shot)
    assert img.shape[:2] == (2400, 1280) and img[..., :3].std() > 0.05  # not a blank page


# --- your own experiments: a two-key sweep's sections ---------------------------------------------

SWEEP = {"experiment": "mine", "seeds": 3, "plant": {"t_final": 0.3}, "optimiser": {"NP": 10, "G_max": 3},
         "algorithms": [{"name": "mde", "variants": [{"name": "rand/1/bin", "F": 0.5},
                                                     {"name": "current-to-rand/1", "F": 0.5, "K": 0.4}]},
                        {"name": "nominal"}],
         "sweep": {"F": [0.3, 0.7], "plant.drift": [0.0, 0.2]}}
SWEEP_PROBE = """<script>
window.addEventListener("load", function () {
  var sec = document.getElementById("sweep-mine");
  var imgs = Array.prototype.slice.call(sec.querySelectorAll("img"));
  var head = function (id) { var t = document.getElementById(id);
    return t ? Array.prototype.map.call(t.tHead.rows[0].cells, function (c) { return c.textContent.trim(); }) : null; };
  var rows = function (id) { var t = document.getElementById(id); return t ? t.tBodies[0].rows.length : 0; };
  var out = {images: imgs.length, decoded: imgs.filter(function (i) { return i.complete && i.naturalWidth > 0; }).length,
             summary_cols: head("table-sweep_mine"), summary_rows: rows("table-sweep_mine"),
             test_cols: head("table-sweep_mine_tests"), test_rows: rows("table-sweep_mine_tests"),
             latex_rows: rows("table-sweep_mine_median_iqr"), text: sec.textContent};
  var pre = document.createElement("pre"); pre.id = "probe"; pre.textContent = JSON.stringify(out);
  document.body.appendChild(pre);
});
</script>"""


@pytest.fixture(scope="module")
def sweep_page(tmp_path_factory):
    from motorde.runner.runner import run_experiment

    tmp = tmp_path_factory.mktemp("sweep")
    run_experiment(SWEEP, out=str(tmp / "results"))
    return tmp, report.build_report(tmp / "results", n_boot=100)


def test_sweep_sections_render_with_std_test_and_heat_map(sweep_page):
    browser = _browser()
    tmp, res = sweep_page
    found = _probe(browser, tmp, res.out_dir, SWEEP_PROBE)
    assert found["images"] == found["decoded"] == 2                      # the faceted box plots and the heat map
    assert {"F", "plant.drift", "mean", "std", "median", "IQR", "u violations (runs)"} <= set(found["summary_cols"])
    assert found["summary_rows"] == 4 * 3                                 # 4 points x (2 variants + nominal)
    assert {"test", "p", "post-hoc"} <= set(found["test_cols"]) and found["test_rows"] == 2
    assert found["latex_rows"] == 4 + 1                                   # a row per point and the +/-/= tally
    assert "Friedman" in found["text"] and "heat map" in found["text"]
    shot = tmp / "sweep.png"
    p = _run(browser, tmp, "--window-size=1280,2400", f"--screenshot={shot}", (res.out_dir / "index.html").as_uri()
             + "#sweep-mine")
    assert p.returncode == 0 and shot.exists(), p.stderr[-2000:]
    import matplotlib.image as mpimg

    img = mpimg.imread(shot)
    assert img.shape[:2] == (2400, 1280) and img[..., :3].std() > 0.05
