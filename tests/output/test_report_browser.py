"""The report as a browser shows it: headless Chromium renders the page of a failed trim; from
the rendered DOM (``--dump-dom`` after the page's scripts ran) every embedded figure decoded and
the NOT TRIMMED banner has a size, is displayed and is white on dark red; the screenshot is not
blank and its top holds the banner's red."""

from __future__ import annotations

import re
import shutil
import subprocess

import pytest

import mothbem as mb
from mothbem.output.report import build_report

CHROMIUM = next(
    (shutil.which(n) for n in ("chromium", "chromium-browser") if shutil.which(n)), None
)
pytestmark = pytest.mark.skipif(
    CHROMIUM is None, reason="headless Chromium is not installed (apt-get install chromium)"
)

#: Appended to a copy of the page: records what the browser computed for the banner.
PROBE = """<script>
window.addEventListener('load', function () {
  var b = document.querySelector('.banner');
  var out = document.createElement('pre');
  out.id = 'probe';
  if (b) {
    var r = b.getBoundingClientRect(), s = getComputedStyle(b);
    out.textContent = ['h=' + r.height, 'w=' + r.width, 'top=' + (r.top + window.scrollY),
      'display=' + s.display, 'visibility=' + s.visibility, 'color=' + s.color,
      'background=' + s.backgroundColor, 'text=' + b.innerText.split('\\n')[0]].join('|');
  } else { out.textContent = 'none'; }
  document.body.appendChild(out);
});
</script>"""


def _chromium(*args: str) -> subprocess.CompletedProcess[str]:
    assert CHROMIUM is not None
    return subprocess.run(
        [CHROMIUM, "--headless", "--disable-gpu", "--no-sandbox", "--hide-scrollbars", *args],
        capture_output=True,
        text=True,
        timeout=120,
    )


@pytest.fixture(scope="module")
def rendered(tmp_path_factory, moth, kin, failed_trim):
    d = tmp_path_factory.mktemp("browser")
    res = mb.evaluate(moth, kin)
    page = d / "report.html"
    build_report(page, moth, kin, res, trims={"recorded speed": failed_trim}, figure_dir=d)
    probe = d / "probe.html"
    probe.write_text(page.read_text().replace("</body>", PROBE + "</body>"), encoding="utf-8")
    dom = _chromium("--virtual-time-budget=10000", "--dump-dom", probe.as_uri())
    assert dom.returncode == 0, dom.stderr[-2000:]
    shot = d / "shot.png"
    r = _chromium("--window-size=1200,1600", f"--screenshot={shot}", page.as_uri())
    assert r.returncode == 0 and shot.exists(), r.stderr[-2000:]
    return {"html": page.read_text(), "dom": dom.stdout, "shot": shot}


def test_every_figure_loaded(rendered):
    n_embedded = rendered["html"].count("<img ")
    imgs = re.findall(r"<img [^>]*>", rendered["dom"])
    assert n_embedded >= 8 and len(imgs) == n_embedded
    loaded = [re.search(r'data-loaded="([^"]*)"', i) for i in imgs]
    assert [m.group(1) if m else None for m in loaded] == ["1"] * n_embedded


def test_banner_visible(rendered, failed_trim):
    m = re.search(r'<pre id="probe">([^<]*)</pre>', rendered["dom"])
    assert m, "the probe did not run"
    probe = dict(kv.split("=", 1) for kv in m.group(1).split("|"))
    assert float(probe["h"]) > 40 and float(probe["w"]) > 400
    assert float(probe["top"]) < 200  # it opens the page
    assert probe["display"] != "none" and probe["visibility"] == "visible"
    assert probe["color"] == "rgb(255, 255, 255)" and probe["background"] == "rgb(176, 0, 0)"
    assert probe["text"].startswith("NOT TRIMMED")
    e = failed_trim.best.residuals
    assert f"eps1 = {e[0]:+.3e}" in rendered["dom"]


def test_screenshot_not_blank_and_banner_red_on_top(rendered):
    from matplotlib.image import imread

    img = imread(rendered["shot"])[..., :3]
    assert img.shape[0] >= 1000 and img.std() > 0.05  # not a blank page
    top = img[:250]
    red = (top[..., 0] > 0.6) & (top[..., 1] < 0.1) & (top[..., 2] < 0.1)
    assert red.mean() > 0.1, "no banner red in the top of the page"
