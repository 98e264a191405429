"""`skelseg view` in a real browser (issue 18): headless Chromium (Debian's chromium, WebGL in
software through SwiftShader) opens the page of the quadruped's segment folder and the index of
a small experiment. Checks: the page reported no JavaScript error and finished drawing, the part
list has one entry per part of report.json, the screenshot's canvas shows every part's colour,
and the index has a row, a thumbnail and a working view link per run.

Run from ctest (View.Chromium) with SKELSEG_BIN; skipped without chromium unless CI=true."""
import html.parser
import json
import os
import pathlib
import shutil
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
         "--disable-sync", "--hide-scrollbars", "--window-size=1200,800", "--virtual-time-budget=8000"]


def chromium(page, tmp_path, *args, fragment=""):
    profile = tmp_path / f"profile-{len(list(tmp_path.glob('profile-*')))}"
    r = subprocess.run([CHROMIUM, *FLAGS, f"--user-data-dir={profile}", *args, page.resolve().as_uri() + fragment],
                       capture_output=True, text=True, timeout=120)
    return r


def dom(page, tmp_path, fragment=""):
    r = chromium(page, tmp_path, "--dump-dom", fragment=fragment)
    assert r.returncode == 0, r.stderr[-2000:]
    return r.stdout


class Elements(html.parser.HTMLParser):
    """The attributes of every element of the dumped DOM, by tag."""

    def __init__(self, text):
        super().__init__()
        self.found = []
        self.texts = {}
        self.items = []  # (class, text) of every list item
        self.feed(text)

    def handle_starttag(self, tag, attrs):
        self.found.append((tag, dict(attrs)))
        self.open = dict(attrs).get("id")
        if tag == "li":
            self.item = dict(attrs).get("class", "")
            self.items.append((self.item, ""))

    def handle_data(self, data):
        if getattr(self, "open", None):
            self.texts[self.open] = self.texts.get(self.open, "") + data
        if getattr(self, "item", None) is not None:
            self.items[-1] = (self.item, self.items[-1][1] + data)

    def handle_endtag(self, tag):
        self.open = None
        if tag == "li":
            self.item = None

    def texts_of_class(self, cls):
        """The text of each list item of the class."""
        return [t for c, t in self.items if cls in c.split()]

    def text_of(self, ident):
        return self.texts.get(ident, "")

    def by_id(self, ident):
        return next(a for t, a in self.found if a.get("id") == ident)

    def all(self, tag, cls=None):
        return [a for t, a in self.found if t == tag and (cls is None or cls in a.get("class", "").split())]


def run(*args, cwd=None):
    subprocess.run([BIN, "--quiet", *args], check=True, cwd=cwd, stdout=subprocess.DEVNULL)


@pytest.fixture(scope="module")
def segment_folder(tmp_path_factory):
    d = tmp_path_factory.mktemp("quadruped")
    run("shape", "quadruped", "-o", str(d / "quadruped.off"))
    run("segment", str(d / "quadruped.off"), "-o", str(d / "seg"), "--set", "voxel.resolution=64")
    run("view", str(d / "seg"))
    return d / "seg"


def test_run_page_draws_every_part_without_errors(segment_folder, tmp_path):
    page = segment_folder / "view.html"
    assert page.stat().st_size > 800_000  # three.js is inlined: the page opens offline
    report = json.loads((segment_folder / "report.json").read_text())
    parts = report["parts"]
    assert parts >= 6
    e = Elements(dom(page, tmp_path))
    status = e.by_id("status")
    assert status.get("data-errors") == "0", status
    assert status.get("data-ready") == "1", status
    assert status.get("data-parts") == str(parts)
    assert len(e.all("li", "part")) == parts

    shot = tmp_path / "shot.png"
    r = chromium(page, tmp_path, f"--screenshot={shot}")
    assert r.returncode == 0 and shot.exists(), r.stderr[-2000:]
    import matplotlib.image
    img = matplotlib.image.imread(str(shot))[:, 270:, :3]  # the canvas, right of the 270 px panel
    pix = img.reshape(-1, 3).astype(float)
    lit = pix[pix.sum(axis=1) > 0.15]
    chroma = lit / lit.sum(axis=1, keepdims=True)
    labels = np.loadtxt(segment_folder / "labels.seg", dtype=int)
    # Each part's colour, as the part list's swatch gives it; Lambert shading scales it, so the
    # chromaticity (r, g, b) / (r + g + b) is what a pixel of that part keeps.
    swatches = [a["style"] for a in e.all("span", "swatch")]
    assert len(swatches) == parts
    seen = 0
    for style in swatches:
        h = style.split("#")[1][:6] if "#" in style else None
        if h is None:  # rgb(r, g, b)
            rgb = np.array([float(x) for x in style[style.index("(") + 1:style.index(")")].split(",")])
        else:
            rgb = np.array([int(h[i:i + 2], 16) for i in (0, 2, 4)], dtype=float)
        target = rgb / rgb.sum()
        close = np.abs(chroma - target).max(axis=1) < 0.02
        seen += int(close.sum() >= 30)
    # Every part faces the first camera except, at most, one hidden behind the body.
    assert seen >= parts - 1, f"{seen} of {parts} part colours on the canvas"
    assert len(np.unique(labels)) == parts


def test_a_mesh_above_the_face_budget_is_shown_decimated_with_every_part(segment_folder, tmp_path):
    labels = np.loadtxt(segment_folder / "labels.seg", dtype=int)
    budget = len(labels) // 4
    page = tmp_path / "small.html"
    run("view", str(segment_folder), "-o", str(page), "--max-faces", str(budget))
    assert page.stat().st_size < (segment_folder / "view.html").stat().st_size
    e = Elements(dom(page, tmp_path))
    status = e.by_id("status")
    assert status.get("data-errors") == "0", status
    assert status.get("data-parts") == str(len(np.unique(labels)))
    note = e.text_of("decimated")
    shown = int(note.split("Shown decimated: ")[1].split(" of ")[0])
    assert budget * 0.9 <= shown <= budget, note
    assert f" of {len(labels)} faces" in note, note
    # The part list counts the whole mesh's faces, not the ones shown.
    listed = sorted(int(t.split("(")[1].split(" faces")[0]) for t in e.texts_of_class("part"))
    assert listed == sorted(np.bincount(labels)[np.unique(labels)].tolist())


def test_hovering_a_cutting_point_gives_its_reason_and_profile(segment_folder, tmp_path):
    import csv
    rows = list(csv.DictReader(open(segment_folder / "cutting_points.csv")))
    rejected = [i for i, r in enumerate(rows) if r["accepted"] == "0"]
    assert rejected, "the quadruped at 64 has rejected cutting points"
    # The rejected point farthest from every other cutting point: the cursor on it finds it.
    pos = np.array([[float(r["x"]), float(r["y"]), float(r["z"])] for r in rows])
    apart = [min(np.linalg.norm(pos[i] - pos[j]) for j in range(len(rows)) if j != i) for i in rejected]
    i = rejected[int(np.argmax(apart))]
    e = Elements(dom(pathlib.Path(f"{segment_folder / 'view.html'}"), tmp_path, f"#cut={i}"))
    assert e.by_id("status").get("data-errors") == "0"
    assert e.by_id("tip").get("data-cut") == str(i)
    assert e.text_of("tip") == f"{rows[i]['kind']} at level {rows[i]['level']}: rejected: {rows[i]['reason']}"
    assert e.by_id("profile").get("data-profile") is not None


def test_experiment_index_lists_every_run_with_a_view(tmp_path):
    (tmp_path / "exp.toml").write_text(
        '[experiment]\nname = "two-shapes"\noutput = "out"\n\n[[inputs]]\nshape = "star"\n\n'
        '[[inputs]]\nshape = "dumbbell"\n\n[voxel]\nresolution = 48\n')
    run("run", "exp.toml", "--jobs", "2", cwd=tmp_path)
    run("view", str(tmp_path / "out"))
    index = tmp_path / "out" / "index.html"
    e = Elements(dom(index, tmp_path))
    status = e.by_id("status")
    assert status.get("data-errors") == "0" and status.get("data-ready") == "1", status
    assert status.get("data-rows") == "2"
    imgs = e.all("img")
    assert len(imgs) == 2 and all(a["src"].startswith("data:image/png;base64,") for a in imgs)
    links = [a["href"] for a in e.all("a")]
    assert sorted(links) == ["runs/shape-dumbbell/view.html", "runs/shape-star/view.html"]
    for link in links:
        page = index.parent / link
        s = Elements(dom(page, tmp_path)).by_id("status")
        assert s.get("data-errors") == "0" and s.get("data-ready") == "1", (link, s)


def test_bad_folders_are_one_line_errors(tmp_path):
    r = subprocess.run([BIN, "view", str(tmp_path)], capture_output=True, text=True)
    assert r.returncode == 1
    assert r.stderr.count("\n") == 1 and "not a segment, skeleton, experiment or sweep" in r.stderr
