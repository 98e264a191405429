"""Shared helpers of the figure scripts: running skelseg, reading its outputs, and rendering
with VTK (offscreen; the driver re-runs itself under xvfb-run when there is no display) and
matplotlib. Same camera for every panel of a figure, part colours from the skelseg colour map
(the face colours segment writes)."""
import json
import os
import shutil
import subprocess
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
SKELSEG = os.environ.get("SKELSEG_BIN", os.path.join(ROOT, "build", "release", "skelseg"))
DATA = os.environ.get("SKELSEG_DATA", os.path.join(ROOT, "..", "shared", "data"))
WORK = os.path.join(ROOT, "build", "figures")  # experiment outputs (not committed)
OUT = HERE                                      # the PNGs (committed)


def ensure_display():
    """Re-executes the calling script under xvfb-run when no X display is available."""
    if os.environ.get("DISPLAY") or os.environ.get("SKELSEG_FIG_XVFB"):
        return
    if shutil.which("xvfb-run") is None:
        sys.exit("figures: no display and no xvfb-run (scripts/setup installs xvfb)")
    env = dict(os.environ, SKELSEG_FIG_XVFB="1")
    os.execvpe("xvfb-run", ["xvfb-run", "-a", "-s", "-screen 0 1600x1200x24", sys.executable] + sys.argv, env)


def data(*parts):
    p = os.path.join(DATA, *parts)
    if not os.path.exists(p):
        sys.exit(f"figures: '{p}' not found (set SKELSEG_DATA to the shared data folder)")
    return p


def skelseg(*args, quiet=True):
    cmd = [SKELSEG] + (["--quiet"] if quiet else []) + [str(a) for a in args]
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if r.returncode != 0:
        sys.exit(f"figures: {' '.join(cmd)} failed: {r.stderr.strip()}")
    return r.stdout


def run_experiment(name, inputs, params, force=False):
    """Writes build/figures/<name>.toml and runs it with `skelseg run`; returns the output folder.
    inputs: list of dicts ({"files": path} or {"shape": name}); params: {"voxel.resolution": 96, ...}."""
    os.makedirs(WORK, exist_ok=True)
    out = os.path.join(WORK, name)
    lines = ["[experiment]", f'name = "{name}"', f'output = "{out}"', ""]
    for i in inputs:
        lines.append("[[inputs]]")
        for k, v in i.items():
            lines.append(f'{k} = "{v}"')
        lines.append("")
    tables = {}
    for k, v in params.items():
        sec, key = k.rsplit(".", 1)
        tables.setdefault(sec, []).append(f"{key} = {json.dumps(v) if not isinstance(v, bool) else str(v).lower()}")
    for sec, body in tables.items():
        lines += [f"[{sec}]"] + body + [""]
    path = os.path.join(WORK, name + ".toml")
    with open(path, "w") as f:
        f.write("\n".join(lines))
    args = ["run", path] + (["--force"] if force else [])
    cmd = [SKELSEG, "--quiet"] + args
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if r.returncode != 0:
        sys.exit(f"figures: skelseg run {path} failed: {r.stderr.strip() or r.stdout.strip()}")
    return out


def read_ply(path):
    """The binary PLY skelseg writes: vertices (double xyz), faces (uchar n, int idx[3], uchar rgb)."""
    with open(path, "rb") as f:
        d = f.read()
    h = d.index(b"end_header\n") + 11
    head = d[:h].decode()
    nv = int(head.split("element vertex ")[1].split()[0])
    nf = int(head.split("element face ")[1].split()[0])
    if "property double x" not in head or "uchar red" not in head:
        sys.exit(f"figures: {path}: not a coloured skelseg PLY")
    V = np.frombuffer(d[h:h + nv * 24], dtype="<f8").reshape(nv, 3)
    rec = np.dtype([("n", "u1"), ("i", "<i4", 3), ("c", "u1", 3)])
    F = np.frombuffer(d[h + nv * 24:h + nv * 24 + nf * rec.itemsize], dtype=rec)
    return V.copy(), F["i"].copy(), F["c"].copy()


def read_obj_lines(path):
    """Vertices and polylines of an OBJ with `l` records."""
    V, L = [], []
    with open(path) as f:
        for line in f:
            t = line.split()
            if not t:
                continue
            if t[0] == "v":
                V.append([float(x) for x in t[1:4]])
            elif t[0] == "l":
                L.append([int(x) - 1 for x in t[1:]])
    return np.array(V) if V else np.zeros((0, 3)), L


def read_csv(path):
    import csv
    with open(path) as f:
        return list(csv.DictReader(f))


class Scene:
    """One VTK panel: a mesh with face colours, optional wireframe, lines as tubes, points as spheres."""

    def __init__(self):
        import vtk
        self.vtk = vtk
        self.renderer = vtk.vtkRenderer()
        self.renderer.SetBackground(1, 1, 1)
        self.bounds = None

    def _grow(self, pts):
        lo, hi = pts.min(0), pts.max(0)
        if self.bounds is None:
            self.bounds = [lo, hi]
        else:
            self.bounds = [np.minimum(self.bounds[0], lo), np.maximum(self.bounds[1], hi)]

    def _points(self, V):
        pts = self.vtk.vtkPoints()
        for p in V:
            pts.InsertNextPoint(*p)
        return pts

    def mesh(self, V, F, colours=None, opacity=1.0, wireframe=False, colour=(0.8, 0.8, 0.8)):
        vtk = self.vtk
        pts = self._points(V)
        cells = vtk.vtkCellArray()
        for f in F:
            cells.InsertNextCell(3, [int(i) for i in f])
        poly = vtk.vtkPolyData()
        poly.SetPoints(pts)
        poly.SetPolys(cells)
        if colours is not None:
            arr = vtk.vtkUnsignedCharArray()
            arr.SetNumberOfComponents(3)
            for c in colours:
                arr.InsertNextTuple3(*[int(x) for x in c])
            poly.GetCellData().SetScalars(arr)
        normals = vtk.vtkPolyDataNormals()
        normals.SetInputData(poly)
        normals.ComputeCellNormalsOn()
        normals.SplittingOff()
        m = vtk.vtkPolyDataMapper()
        m.SetInputConnection(normals.GetOutputPort())
        if colours is None:
            m.ScalarVisibilityOff()
        a = vtk.vtkActor()
        a.SetMapper(m)
        a.GetProperty().SetColor(*colour)
        a.GetProperty().SetOpacity(opacity)
        a.GetProperty().SetInterpolationToFlat()
        if wireframe:
            a.GetProperty().EdgeVisibilityOn()
            a.GetProperty().SetEdgeColor(0.55, 0.55, 0.55)
            a.GetProperty().SetLineWidth(0.3)
        self.renderer.AddActor(a)
        self._grow(np.asarray(V))
        return a

    def lines(self, V, L, colour=(0, 0, 0), radius=None, closed=False):
        if len(V) == 0:
            return
        vtk = self.vtk
        pts = self._points(V)
        cells = vtk.vtkCellArray()
        for l in L:
            ids = list(l) + ([l[0]] if closed and l[0] != l[-1] else [])
            cells.InsertNextCell(len(ids), [int(i) for i in ids])
        poly = vtk.vtkPolyData()
        poly.SetPoints(pts)
        poly.SetLines(cells)
        src = poly
        m = vtk.vtkPolyDataMapper()
        if radius:
            tube = vtk.vtkTubeFilter()
            tube.SetInputData(poly)
            tube.SetRadius(radius)
            tube.SetNumberOfSides(8)
            m.SetInputConnection(tube.GetOutputPort())
        else:
            m.SetInputData(src)
        a = vtk.vtkActor()
        a.SetMapper(m)
        a.GetProperty().SetColor(*colour)
        a.GetProperty().SetLineWidth(2)
        self.renderer.AddActor(a)

    def points(self, P, colour=(1, 0, 0), radius=0.01):
        vtk = self.vtk
        for p in P:
            s = vtk.vtkSphereSource()
            s.SetCenter(*p)
            s.SetRadius(radius)
            s.SetThetaResolution(16)
            s.SetPhiResolution(12)
            m = vtk.vtkPolyDataMapper()
            m.SetInputConnection(s.GetOutputPort())
            a = vtk.vtkActor()
            a.SetMapper(m)
            a.GetProperty().SetColor(*colour)
            self.renderer.AddActor(a)

    def actor(self, a, pts=None):
        self.renderer.AddActor(a)
        if pts is not None:
            self._grow(np.asarray(pts))

    def diagonal(self):
        return float(np.linalg.norm(self.bounds[1] - self.bounds[0]))


def render(scene, path, size=(500, 500), azimuth=0.0, elevation=0.0, up=(0, 1, 0), view=(0, 0, 1), bounds=None):
    """Renders a scene to PNG with a camera looking along -view at the bounds' centre."""
    vtk = scene.vtk
    w = vtk.vtkRenderWindow()
    w.SetOffScreenRendering(1)
    w.SetSize(*size)
    w.AddRenderer(scene.renderer)
    b = bounds if bounds is not None else scene.bounds
    centre = (b[0] + b[1]) / 2
    radius = float(np.linalg.norm(b[1] - b[0])) / 2
    cam = scene.renderer.GetActiveCamera()
    v = np.asarray(view, float)
    v /= np.linalg.norm(v)
    cam.SetFocalPoint(*centre)
    cam.SetPosition(*(centre + v * radius * 4))
    cam.SetViewUp(*up)
    cam.SetViewAngle(30)
    cam.Azimuth(azimuth)
    cam.Elevation(elevation)
    cam.OrthogonalizeViewUp()
    scene.renderer.ResetCameraClippingRange()
    light = vtk.vtkLight()
    light.SetLightTypeToCameraLight()
    light.SetPosition(0.3, 0.6, 1)
    scene.renderer.AddLight(light)
    w.Render()
    f = vtk.vtkWindowToImageFilter()
    f.SetInput(w)
    f.Update()
    wr = vtk.vtkPNGWriter()
    wr.SetFileName(path)
    wr.SetInputConnection(f.GetOutputPort())
    wr.Write()


def montage(panels, titles, path, caption=None, cols=None, panel_size=3.2):
    """Puts rendered PNG panels side by side with titles (matplotlib), and deletes the panels."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.image as mpimg
    n = len(panels)
    cols = cols or n
    rows = (n + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(panel_size * cols, panel_size * rows + (0.5 if caption else 0)))
    axes = np.atleast_1d(axes).ravel()
    for ax in axes:
        ax.axis("off")
    for ax, p, t in zip(axes, panels, titles):
        if p.endswith(".png"):
            ax.imshow(mpimg.imread(p))
        ax.set_title(t, fontsize=9)
    if caption:
        fig.text(0.5, 0.01, caption, ha="center", fontsize=8, wrap=True)
    fig.tight_layout(rect=(0, 0.05 if caption else 0, 1, 1))
    fig.savefig(path, dpi=100)
    plt.close(fig)
    for p in panels:
        if p.endswith(".png") and os.path.dirname(os.path.abspath(p)) == os.path.abspath(WORK):
            os.remove(p)


def voxel_actor(vdb_path, grid="interior"):
    """The voxels of a BoolGrid as blocks (VTK threshold of an image), world coordinates."""
    import pyopenvdb as vdb
    import vtk
    from vtk.util import numpy_support
    g = vdb.read(vdb_path, grid)
    (i0, j0, k0), (i1, j1, k1) = g.evalActiveVoxelBoundingBox()
    a = np.zeros((i1 - i0 + 1, j1 - j0 + 1, k1 - k0 + 1), dtype=bool)
    g.copyToArray(a, ijk=(i0, j0, k0))
    h = g.transform.voxelSize()[0]
    img = vtk.vtkImageData()
    # Cells are voxels: points at voxel corners.
    img.SetDimensions(a.shape[0] + 1, a.shape[1] + 1, a.shape[2] + 1)
    img.SetSpacing(h, h, h)
    img.SetOrigin((i0 - 0.5) * h, (j0 - 0.5) * h, (k0 - 0.5) * h)
    arr = numpy_support.numpy_to_vtk(a.astype(np.uint8).ravel(order="F"), deep=True)
    arr.SetName("inside")
    img.GetCellData().SetScalars(arr)
    th = vtk.vtkThreshold()
    th.SetInputData(img)
    th.SetInputArrayToProcess(0, 0, 0, vtk.vtkDataObject.FIELD_ASSOCIATION_CELLS, "inside")
    th.SetLowerThreshold(0.5)
    th.SetUpperThreshold(1.5)
    th.SetThresholdFunction(vtk.vtkThreshold.THRESHOLD_BETWEEN)
    surf = vtk.vtkDataSetSurfaceFilter()
    surf.SetInputConnection(th.GetOutputPort())
    m = vtk.vtkPolyDataMapper()
    m.SetInputConnection(surf.GetOutputPort())
    m.ScalarVisibilityOff()
    act = vtk.vtkActor()
    act.SetMapper(m)
    act.GetProperty().SetColor(0.55, 0.7, 0.9)
    act.GetProperty().EdgeVisibilityOn()
    act.GetProperty().SetEdgeColor(0.3, 0.4, 0.55)
    act.GetProperty().SetLineWidth(0.2)
    lo = np.array([(i0 - 0.5) * h, (j0 - 0.5) * h, (k0 - 0.5) * h])
    hi = np.array([(i1 + 0.5) * h, (j1 + 0.5) * h, (k1 + 0.5) * h])
    return act, np.array([lo, hi]), int(a.sum())


def field_slice(vdb_path, axis=2, at=None):
    """A slice of the force field normal to `axis` through voxel index `at` (default: the middle):
    returns (u, v coordinates, in-plane force components, interior mask) for a quiver plot."""
    import pyopenvdb as vdb
    f = vdb.read(vdb_path, "force")
    m = vdb.read(vdb_path, "interior")
    lo, hi = f.evalActiveVoxelBoundingBox()
    F = np.zeros(tuple(np.array(hi) - np.array(lo) + 1) + (3,), dtype=np.float32)
    f.copyToArray(F, ijk=lo)
    M = np.zeros(F.shape[:3], dtype=bool)
    m.copyToArray(M, ijk=lo)
    k = (F.shape[axis] // 2) if at is None else at - lo[axis]
    sl = [slice(None)] * 3
    sl[axis] = k
    Fs, Ms = F[tuple(sl)], M[tuple(sl)]
    axes = [a for a in range(3) if a != axis]
    h = f.transform.voxelSize()[0]
    U, V = np.meshgrid((np.arange(Fs.shape[0]) + lo[axes[0]]) * h, (np.arange(Fs.shape[1]) + lo[axes[1]]) * h, indexing="ij")
    return U, V, Fs[..., axes[0]], Fs[..., axes[1]], Ms


def segmentation_panel(run, png, view=(0, 0, 1), up=(0, 1, 0), size=(600, 600), skeleton=False, transparent=False):
    """One run folder as a picture: parts coloured (or a transparent grey mesh), optionally the
    skeleton as tubes with the cutting points (red: cut, grey: rejected)."""
    V, F, C = read_ply(os.path.join(run, "segmented.ply"))
    s = Scene()
    if transparent:
        s.mesh(V, F, None, colour=(0.85, 0.85, 0.85), opacity=0.25)
    else:
        s.mesh(V, F, C, opacity=0.45 if skeleton else 1.0)
    if skeleton:
        d = s.diagonal()
        sv, sl = read_obj_lines(os.path.join(run, "skeleton", "skeleton.obj"))
        s.lines(sv, sl, colour=(0.1, 0.1, 0.1), radius=0.003 * d)
        cps = [c for c in read_csv(os.path.join(run, "cutting_points.csv")) if c["level"] == "0"]
        s.points([[float(c["x"]), float(c["y"]), float(c["z"])] for c in cps if c["accepted"] == "1"], (0.85, 0.1, 0.1), 0.012 * d)
        s.points([[float(c["x"]), float(c["y"]), float(c["z"])] for c in cps if c["accepted"] != "1"], (0.55, 0.55, 0.55), 0.007 * d)
    render(s, png, size=size, view=view, up=up)
    return png


def add_skeleton_and_parts(panels, titles, run, png_stem, skeleton_title, parts_title, **view):
    """Appends two panels of one run: its skeleton with the cutting points over the transparent
    mesh, and its parts."""
    panels.append(segmentation_panel(run, os.path.join(WORK, f"{png_stem}_s.png"), skeleton=True, transparent=True, **view))
    titles.append(skeleton_title)
    panels.append(segmentation_panel(run, os.path.join(WORK, f"{png_stem}_p.png"), **view))
    titles.append(parts_title)


def summary_rows(out):
    return {r["name"]: r for r in read_csv(os.path.join(out, "summary.csv"))}


def label_colour(label):
    """skelseg's part colour map (core/labels.cpp), for labels that come from elsewhere."""
    palette = [(31, 120, 180), (227, 26, 28), (51, 160, 44), (255, 127, 0), (106, 61, 154), (177, 89, 40),
               (166, 206, 227), (251, 154, 153), (178, 223, 138), (253, 191, 111), (202, 178, 214), (255, 255, 153)]
    if 0 <= label < len(palette):
        return palette[label]
    import colorsys
    r, g, b = colorsys.hsv_to_rgb((label * 137.50776405 % 360.0) / 360.0, 0.65, 0.9)
    return (int(round(r * 255)), int(round(g * 255)), int(round(b * 255)))


def compact(labels):
    """Relabels to 0..k-1 in order of first appearance (as skelseg does)."""
    seen = {}
    return [seen.setdefault(l, len(seen)) for l in labels]


def run_config(run):
    """The resolved config of a run folder, as dotted keys."""
    import tomllib
    with open(os.path.join(run, "config.toml"), "rb") as f:
        t = tomllib.load(f)
    out = {}

    def walk(d, prefix):
        for k, v in d.items():
            if isinstance(v, dict):
                walk(v, prefix + k + ".")
            else:
                out[prefix + k] = v
    walk(t, "")
    return out


def code_stamp():
    """'<commit> on <date>' of the code the figures are made from; '+ uncommitted changes' when the
    tracked sources differ from the commit (the figure outputs themselves aside)."""
    import datetime
    def git(*args):
        r = subprocess.run(["git", "-C", ROOT] + list(args), stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
        return r.stdout.strip() if r.returncode == 0 else ""
    commit = git("rev-parse", "--short", "HEAD") or "unknown commit"
    # Changes to the manual (Markdown) and to the figures themselves do not change what is made.
    changed = [line[3:] for line in git("status", "--porcelain", "--untracked-files=no").splitlines()]
    dirty = [p for p in changed if not p.endswith((".md", ".png")) and not p.startswith("docs/")]
    date = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d")
    return f"{commit}{' + uncommitted changes' if dirty else ''} on {date}"


def stamp_outputs(since):
    """Stamps every PNG and table in OUT written after the time `since` (seconds): a caption strip
    under each PNG and a first line in each table naming the commit and date they were made at."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.image as mpimg
    stamp = code_stamp()
    for name in sorted(os.listdir(OUT)):
        path = os.path.join(OUT, name)
        if os.path.getmtime(path) < since or name == "README.md":
            continue
        if name.endswith(".png"):
            img = mpimg.imread(path)
            h, w = img.shape[:2]
            strip, dpi = 22, 100
            fig = plt.figure(figsize=(w / dpi, (h + strip) / dpi), dpi=dpi)
            fig.patch.set_facecolor("white")
            fig.figimage(img, 0, strip)
            fig.text(0.5 / w * 8, strip / 2 / (h + strip), f"skelseg {stamp}: experiments/figures/{name}",
                     fontsize=8, color="0.35", va="center")
            fig.savefig(path, dpi=dpi)
            plt.close(fig)
        elif name.endswith(".md"):
            with open(path) as f:
                lines = f.read().splitlines()
            if lines and lines[0].startswith("<!-- made by experiments/figures/make_all.sh"):
                lines = lines[1:]
            lines.insert(0, f"<!-- made by experiments/figures/make_all.sh at {stamp} -->")
            with open(path, "w") as f:
                f.write("\n".join(lines) + "\n")


if __name__ == "__main__" and len(sys.argv) == 3 and sys.argv[1] == "--stamp-since":
    stamp_outputs(float(sys.argv[2]))
