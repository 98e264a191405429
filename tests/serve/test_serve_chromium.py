"""`skelseg serve`'s page in a real browser: headless Chromium (Debian's chromium, WebGL in
software through SwiftShader) opens the page of a served dumbbell with its token and a test
hook. #test draws a source stroke at 30% and a sink stroke at 70% of the canvas' width through
the page's own brush code; the page cuts through the API. Checks: no JavaScript error, the mesh
drawn, one cut with two sides, and the screenshot's canvas showing both sides' colours. #segment
runs a segmentation: its progress bar stays in view and never falls, and the parts come; a
parameter line without `=`, a value out of range and a machine key are errors shown and counted
in data-errors. Without the token the page gets no mesh.

Run from ctest (Serve.Chromium) with SKELSEG_BIN; skipped without chromium unless CI=true."""
import os
import pathlib
import re
import shutil
import signal
import subprocess

import numpy as np
import pytest


BIN = os.environ["SKELSEG_BIN"]
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
if CHROMIUM is None:
    if os.environ.get("CI") == "true":
        raise RuntimeError("chromium is not installed (scripts/setup installs it); CI must run this test")
    pytest.skip("chromium not installed", allow_module_level=True)

FLAGS = ["--headless", "--no-sandbox", "--use-gl=angle", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
         "--disable-gpu-sandbox", "--no-first-run", "--disable-background-networking", "--disable-component-update",
         "--disable-sync", "--hide-scrollbars", "--window-size=1200,800", "--virtual-time-budget=15000"]
SOURCE, SINK = (232, 120, 110), (110, 160, 222)  # serve.js: SIDE


def chromium(url, tmp_path, *args):
    profile = tmp_path / f"profile-{len(list(tmp_path.glob('profile-*')))}"
    return subprocess.run([CHROMIUM, *FLAGS, f"--user-data-dir={profile}", *args, url], capture_output=True, text=True,
                          timeout=180)


def status_of(dom):
    m = re.search(r'<div id="status"([^>]*)>([^<]*)<', dom)
    assert m, dom[-2000:]
    attrs = dict(re.findall(r'data-([a-z-]+)="([^"]*)"', m.group(1)))
    return attrs, m.group(2)


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    d = tmp_path_factory.mktemp("dumbbell")
    subprocess.run([BIN, "--quiet", "shape", "dumbbell", "-o", str(d / "dumbbell.off")], check=True)
    proc = subprocess.Popen([BIN, "serve", str(d / "dumbbell.off"), "--port", "0"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    line = proc.stdout.readline()
    m = re.match(r"skelseg serve: (\S+)", line)
    assert m, line
    yield m.group(1)
    proc.send_signal(signal.SIGINT)
    proc.communicate(timeout=30)
    assert proc.returncode == 0


def test_two_strokes_draw_a_cut_in_two_colours(server, tmp_path):
    r = chromium(server + "#test", tmp_path, "--dump-dom")
    assert r.returncode == 0, r.stderr[-2000:]
    attrs, text = status_of(r.stdout)
    assert attrs.get("errors") == "0", (attrs, text)
    assert attrs.get("ready") == "1", (attrs, text)
    assert attrs.get("cuts") == "1" and attrs.get("sides") == "2", (attrs, text)

    shot = tmp_path / "shot.png"
    r = chromium(server + "#test", tmp_path, f"--screenshot={shot}")
    assert r.returncode == 0 and shot.exists(), r.stderr[-2000:]
    import matplotlib.image
    img = matplotlib.image.imread(str(shot))[:, 290:, :3]  # the canvas, right of the 280 px panel
    pix = img.reshape(-1, 3).astype(float)
    lit = pix[pix.sum(axis=1) > 0.15]
    chroma = lit / lit.sum(axis=1, keepdims=True)
    for rgb in (SOURCE, SINK):
        target = np.array(rgb, dtype=float) / sum(rgb)
        close = np.abs(chroma - target).max(axis=1) < 0.02
        assert close.sum() > 500, f"{close.sum()} pixels of the side coloured {rgb}"


def test_the_progress_bar_rises_in_view_and_the_parts_come(server, tmp_path):
    # A segmentation of a few seconds (no cache, a fine grid), started by the page's hook.
    r = chromium(server + "#segment=voxel.resolution = 160;cache.enable = false", tmp_path, "--dump-dom")
    assert r.returncode == 0, r.stderr[-2000:]
    attrs, text = status_of(r.stdout)
    assert attrs.get("errors") == "0", (attrs, text)
    assert attrs.get("parts") == "3", (attrs, text)  # the dumbbell: two ends and the bar
    updates = int(attrs.get("progress-updates", "0"))
    assert updates >= 4, attrs  # the start, polls while it ran, the end
    assert attrs.get("progress-falls", "0") == "0" and attrs.get("progress-hidden", "0") == "0", attrs
    assert attrs.get("progress") == "1", attrs


@pytest.mark.parametrize("lines, fragment", [("salience.min_area", "write key = value"),
                                             ("voxel.resolution = 4096", "voxel.resolution"),
                                             ("cache.dir = /tmp", "cache.dir")])
def test_an_error_is_shown_and_counted(server, tmp_path, lines, fragment):
    r = chromium(server + "#segment=" + lines, tmp_path, "--dump-dom")
    assert r.returncode == 0, r.stderr[-2000:]
    attrs, text = status_of(r.stdout)
    assert attrs.get("errors") == "1" and text.startswith("error: ") and fragment in text, (attrs, text)
    assert "class=\"error\"" in r.stdout


def test_without_the_token_the_page_gets_nothing(server, tmp_path):
    bare = server.split("?")[0]
    r = chromium(bare, tmp_path, "--dump-dom")
    assert r.returncode == 0
    assert "token" in r.stdout and 'id="status"' not in r.stdout
