"""The expression editor in a real browser: Voilà serves it, headless Chromium moves a slider.

The notebook ``tests/data/editor_app.ipynb`` is served by Voilà on a free localhost port and
driven with Playwright in Debian's Chromium (``/usr/bin/chromium``; never a browser of
Playwright's own download). Every request that leaves localhost is refused, so the test
also shows that the editor needs no network: the widget JavaScript comes from the local
``jupyterlab_widgets`` labextension that Voilà serves.

Without Chromium, Voilà or Playwright the test is skipped, unless the environment variable
``CI`` is set: then it fails, so CI cannot skip it silently.
"""

import importlib.util
import os
import shutil
import signal
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.request
from pathlib import Path

import pytest

from lianpu.bank.patternbank import PatternBank
from paths import TESTS

CHROMIUM = Path("/usr/bin/chromium")
NOTEBOOK = TESTS / "data" / "editor_app.ipynb"
START_TIMEOUT = 60.0  # s: Voilà up and answering
RENDER_TIMEOUT = 90_000  # ms: kernel started, lianpu imported, makeup bound, SVG drawn
STEP_TIMEOUT = 30_000  # ms: one slider change to the kernel and the new SVG back

# Voilà's lab template links Font Awesome's stylesheets from a CDN (button icons, which the
# editor does not use; the widgets render without them). Refused like every other request
# that leaves localhost; any other outside request fails the test.
TOLERATED_OUTSIDE = ("https://cdn.jsdelivr.net/npm/@fortawesome/fontawesome-free@",)


def _require(ok: bool, reason: str) -> None:
    if ok:
        return
    if os.environ.get("CI"):
        pytest.fail(f"{reason} (CI is set, so the browser test must run)")
    pytest.skip(reason)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _log_tail(path: Path) -> str:
    text = path.read_text(encoding="utf-8", errors="replace") if path.exists() else ""
    return "\n".join(text.splitlines()[-40:])


@pytest.fixture(scope="module")
def voila(tmp_path_factory):
    """The editor notebook served by Voilà: yields ``(url, log path)``."""
    _require(CHROMIUM.is_file(), f"{CHROMIUM} not found (apt-get install chromium)")
    for module in ("voila", "playwright"):
        _require(importlib.util.find_spec(module) is not None, f"{module} is not installed")
    home = tmp_path_factory.mktemp("voila")
    # Jupyter's per-user folders go to a scratch folder: the user's own configuration
    # cannot change what is tested, and nothing is written to their home.
    env = dict(os.environ, JUPYTER_CONFIG_DIR=str(home / "config"),
               JUPYTER_DATA_DIR=str(home / "data"), JUPYTER_RUNTIME_DIR=str(home / "runtime"),
               IPYTHONDIR=str(home / "ipython"))
    # The export buttons write next to the notebook: serve a copy in the scratch folder.
    notebook = home / NOTEBOOK.name
    shutil.copyfile(NOTEBOOK, notebook)
    port = _free_port()
    url = f"http://127.0.0.1:{port}/"
    log_path = home / "voila.log"
    with open(log_path, "wb") as log:
        proc = subprocess.Popen(
            [sys.executable, "-m", "voila", "--no-browser", f"--port={port}",
             "--Voila.ip=127.0.0.1", "--show_tracebacks=True", str(notebook)],
            stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL, env=env,
            cwd=home, start_new_session=True)  # its own process group: Voilà and its kernels
    try:
        deadline = time.monotonic() + START_TIMEOUT
        while True:
            # A static file: asking for the notebook itself would start a kernel.
            try:
                with urllib.request.urlopen(url + "voila/static/voila.js", timeout=2) as r:
                    if r.status == 200:
                        break
            except (urllib.error.URLError, OSError):
                pass
            if proc.poll() is not None:
                pytest.fail(f"Voilà exited with {proc.returncode}:\n{_log_tail(log_path)}")
            if time.monotonic() > deadline:
                pytest.fail(f"Voilà did not answer within {START_TIMEOUT:.0f} s:\n"
                            f"{_log_tail(log_path)}")
            time.sleep(0.2)
        yield url, log_path
    finally:
        proc.terminate()  # Voilà shuts its kernels down on SIGTERM
        try:
            proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)  # the group we started: kernels included
            proc.wait(timeout=20)


def test_a_slider_redraws_the_face_in_chromium(voila):
    from playwright.sync_api import Error as PlaywrightError
    from playwright.sync_api import sync_playwright

    url, log_path = voila
    makeup = PatternBank().makeup("guan_yu")
    (brow,) = [makeup.layer_id(i) for i, layer in enumerate(makeup.layers)
               if layer.pattern.class_ == "brow"]
    (mouth,) = [makeup.layer_id(i) for i, layer in enumerate(makeup.layers)
                if layer.pattern.class_ == "mouth_corner"]
    svg = 'svg[data-makeup="guan_yu"]'
    local, outside = [], []

    def only_localhost(route):
        if route.request.url.startswith(url):
            local.append(route.request.url)
            route.continue_()
        else:
            outside.append(route.request.url)
            route.abort()

    def path_data(page, layer):
        return page.eval_on_selector_all(f"{svg} g#{layer} path",
                                         "paths => paths.map(p => p.getAttribute('d'))")

    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=str(CHROMIUM), args=["--no-sandbox"],
                                    timeout=STEP_TIMEOUT)
        try:
            page = browser.new_page()
            page.set_default_timeout(STEP_TIMEOUT)
            page.route("**/*", only_localhost)
            page.goto(url, timeout=RENDER_TIMEOUT)
            try:
                page.wait_for_selector(svg, timeout=RENDER_TIMEOUT)
            except PlaywrightError as e:
                pytest.fail(f"the editor's SVG did not appear: {e}\n{_log_tail(log_path)}")
            brow_before, mouth_before = path_data(page, brow), path_data(page, mouth)
            assert len(brow_before) == 2  # the right brow and its mirrored copy

            # Move AU4R (brow lowerer, subject's right) by keyboard: ten steps of 0.01.
            row = page.locator('.widget-slider:has(label:text-is("AU4R"))')
            handle = row.locator(".noUi-handle")
            handle.focus()
            for _ in range(10):
                handle.press("ArrowRight")
            page.wait_for_function(
                """([sel, before]) => {
                    const d = [...document.querySelectorAll(sel)].map(p => p.getAttribute('d'));
                    return d.length === 2 && d.every((x, k) => x !== before[k]);
                }""",
                arg=[f"{svg} g#{brow} path", brow_before])
            # The lock moved the subject's left side too, and its slider shows it.
            partner = page.locator('.widget-slider:has(label:text-is("AU4L")) .widget-readout')
            page.wait_for_function("el => el.textContent.trim() === '0.10'",
                                   arg=partner.element_handle())
            assert row.locator(".widget-readout").inner_text().strip() == "0.10"
            assert path_data(page, mouth) == mouth_before  # AU4 does not move the mouth
        finally:
            browser.close()

    widget_js = [u for u in local if "/voila/labextensions/@jupyter-widgets/" in u]
    assert widget_js, "the widget JavaScript did not come from the local labextension"
    unexpected = [u for u in outside if not u.startswith(TOLERATED_OUTSIDE)]
    assert not unexpected, f"the page asked outside localhost for {unexpected}"
