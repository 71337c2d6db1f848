"""Open HTML pages in headless Chromium (Debian's ``chromium`` + ``chromium-driver``, driven by selenium).

:func:`chromium` starts one browser; :func:`check_page` loads a page, measures it
in the browser (:data:`CHECK_JS`) and saves a full-page screenshot. Used by
tests/test_reports.py. ``.ci/run`` installs Chromium; where it is missing the
test fails, unless ``TAILMORPH_SKIP_BROWSER=1`` is set outside CI (then it skips).
"""

from __future__ import annotations

import os
import tempfile
from contextlib import contextmanager
from pathlib import Path

CHROMIUM = Path("/usr/bin/chromium")
CHROMEDRIVER = Path("/usr/bin/chromedriver")
#: Flags that work in a container as root with no display and no network.
FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--disable-dev-shm-usage", "--hide-scrollbars")
WIDTH, HEIGHT = 1280, 900

#: Measured in the page after load. A table is clipped when an ancestor that is not a scroll box
#: (overflow-x visible/hidden/clip) is narrower than its content, or when the table (outside any
#: scroll box) runs past the page's right edge; a scroll box itself must fit the page.
CHECK_JS = r"""
const vw = document.documentElement.clientWidth;
const out = {images: [], broken_images: [], clipped: [], errors: [], page_overflow: 0, height: 0};
const name = e => e.tagName.toLowerCase() + (e.id ? '#' + e.id : '') + (e.className && typeof e.className === 'string' ? '.' + e.className.trim().split(/\s+/).join('.') : '');
const scrolls = e => ['auto', 'scroll'].includes(getComputedStyle(e).overflowX);
for (const img of document.images) {
  out.images.push(img.src.slice(0, 40));
  if (!img.complete || img.naturalWidth === 0) out.broken_images.push(img.src.slice(0, 80));
}
for (const t of document.querySelectorAll('table')) {
  let box = null, cut = null;
  for (let e = t.parentElement; e && e !== document.body; e = e.parentElement) {
    if (scrolls(e)) { box = e; break; }
    if (e.scrollWidth > e.clientWidth + 1 && getComputedStyle(e).overflowX !== 'visible') { cut = e; break; }
  }
  const r = (box || t).getBoundingClientRect();
  const label = name(t) + ' "' + t.innerText.slice(0, 60).replace(/\s+/g, ' ') + '"';
  if (cut) out.clipped.push(label + ' cut by ' + name(cut) + ' (' + cut.scrollWidth + ' > ' + cut.clientWidth + ' px)');
  else if (r.right > vw + 1 || r.left < -1) out.clipped.push(label + (box ? ' in a scroll box' : '') + ' runs past the page (' + Math.round(r.left) + '..' + Math.round(r.right) + ' px of ' + vw + ')');
}
const text = document.body.innerText;
for (const marker of ['Traceback (most recent call last)', 'An Exception was encountered', 'Error:']) {
  for (const e of document.querySelectorAll('.jp-OutputArea-output, pre')) {
    if (e.innerText.includes(marker) && !out.errors.some(x => x.includes(marker))) out.errors.push(marker + ' … ' + e.innerText.slice(0, 200));
  }
}
for (const e of document.querySelectorAll('[data-mime-type="application/vnd.jupyter.stderr"]')) {
  if (/Traceback|Error/.test(e.innerText)) out.errors.push('stderr: ' + e.innerText.slice(0, 200));
}
out.page_overflow = document.documentElement.scrollWidth - vw;
out.height = document.documentElement.scrollHeight;
out.text = text;
return out;
"""


def missing() -> str | None:
    """Why Chromium cannot be driven here (None when it can)."""
    for path in (CHROMIUM, CHROMEDRIVER):
        if not path.exists():
            return f"{path} is missing (Debian: apt-get install chromium chromium-driver; .ci/run does it)"
    try:
        import selenium  # noqa: F401
    except ImportError:
        return "the selenium package is missing (pip install -e '.[test]')"
    return None


def may_skip() -> bool:
    """Whether a missing browser may skip the test: only with TAILMORPH_SKIP_BROWSER=1 and outside CI."""
    return os.environ.get("TAILMORPH_SKIP_BROWSER") == "1" and not os.environ.get("CI")


@contextmanager
def chromium():
    """A headless Chromium (selenium WebDriver) with a new empty profile; quit on exit."""
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    with tempfile.TemporaryDirectory(prefix="tailmorph-chromium-") as profile:
        opts = webdriver.ChromeOptions()
        opts.binary_location = str(CHROMIUM)
        for flag in (*FLAGS, f"--user-data-dir={profile}", f"--window-size={WIDTH},{HEIGHT}"):
            opts.add_argument(flag)
        driver = webdriver.Chrome(service=Service(str(CHROMEDRIVER)), options=opts)
        driver.set_page_load_timeout(120)
        try:
            yield driver
        finally:
            driver.quit()


def check_page(driver, page: Path, screenshot: Path) -> dict:
    """Load ``page``, return :data:`CHECK_JS`'s measures, save a full-page PNG to ``screenshot``."""
    driver.set_window_size(WIDTH, HEIGHT)
    driver.get(page.resolve().as_uri())
    driver.execute_script("return document.fonts ? document.fonts.ready : null")
    found = driver.execute_script(CHECK_JS)
    # Full page: Chrome's capture beyond the viewport (DevTools Page.captureScreenshot).
    import base64

    shot = driver.execute_cdp_cmd("Page.captureScreenshot", {"format": "png", "captureBeyondViewport": True})
    screenshot.write_bytes(base64.b64decode(shot["data"]))
    return found
