"""`import skelseg` (issue 18): the quadruped through every function, labels equal to the command
line's, each error type, dict and TOML configs, Ctrl-C. Run from ctest (Python.Module) with
PYTHONPATH at the build's python/ folder and SKELSEG_BIN the command line."""
import os
import pathlib
import signal
import subprocess
import threading
import time

import numpy as np
import pytest

import skelseg

BIN = os.environ["SKELSEG_BIN"]
RES = 64  # the quadruped's legs, tail and head are 6+ voxels thick here: every stage has work


@pytest.fixture(scope="module")
def quadruped(tmp_path_factory):
    path = tmp_path_factory.mktemp("shape") / "quadruped.off"
    subprocess.run([BIN, "--quiet", "shape", "quadruped", "-o", str(path), "--labels", str(path.with_suffix(".seg"))],
                   check=True)
    return path


@pytest.fixture(scope="module")
def truth(quadruped):
    """The quadruped's parts per face: body 0, legs 1-4, head 5, tail 6."""
    return np.array([int(x) for x in quadruped.with_suffix(".seg").read_text().split()])


@pytest.fixture(scope="module")
def mesh(quadruped):
    return skelseg.load_mesh(str(quadruped))


@pytest.fixture(scope="module")
def segmented(mesh):
    V, F = mesh
    return skelseg.segment(V, F, **{"voxel.resolution": RES})


def test_load_mesh_gives_numpy_arrays(mesh, quadruped):
    V, F = mesh
    assert V.dtype == np.float64 and V.ndim == 2 and V.shape[1] == 3
    assert F.dtype == np.int32 and F.ndim == 2 and F.shape[1] == 3
    assert F.min() == 0 and F.max() == len(V) - 1
    # The OFF header's counts.
    header = quadruped.read_text().split("\n")[1].split()
    assert (len(V), len(F)) == (int(header[0]), int(header[1]))


def test_info_is_one_closed_genus_zero_component(mesh):
    info = skelseg.info(*mesh)
    assert info["closed"] is True
    assert len(info["components"]) == 1
    assert info["components"][0]["genus"] == 0
    # Euler: a closed triangle mesh of genus 0 has V - E + F = 2 and E = 3F / 2.
    V, F = mesh
    assert len(V) - 3 * len(F) // 2 + len(F) == 2


def test_voxelize_mask_is_indexed_ijk_with_its_transform(mesh):
    V, F = mesh
    vox = skelseg.voxelize(V, F, **{"voxel.resolution": RES})
    mask, t = vox["mask"], vox["transform"]
    assert mask.shape == tuple(t["dims"]) and mask.dtype == np.uint8
    assert int(mask.sum()) == vox["interior_voxels"] > 0
    # The longest side of the bounding box spans about RES voxels.
    extent = V.max(axis=0) - V.min(axis=0)
    assert abs(extent.max() / t["voxel_size"] - RES) <= 1.0
    # Interior voxel centres lie inside the mesh's bounding box.
    idx = np.argwhere(mask)
    world = np.asarray(t["origin"]) + idx * t["voxel_size"]
    assert (world >= V.min(axis=0) - 1e-9).all() and (world <= V.max(axis=0) + 1e-9).all()


def test_field_is_unit_inside_and_zero_outside(mesh):
    V, F = mesh
    f = skelseg.field(V, F, **{"voxel.resolution": 48})
    force, mask = f["force"], f["mask"].astype(bool)
    assert force.shape == mask.shape + (3,) and force.dtype == np.float32
    norms = np.linalg.norm(force, axis=-1)
    inside = norms[mask]
    assert np.isclose(inside[inside > 0], 1.0, atol=1e-5).all()
    assert (inside > 0).mean() > 0.99  # critical voxels (zero force) are rare
    assert (norms[~mask] == 0).all()
    assert f["divergence"].shape == mask.shape
    # Sinks of the field (the skeleton) have negative divergence: the interior's least is < 0.
    assert f["divergence"][mask].min() < 0


def test_skeleton_has_a_terminal_per_limb(mesh):
    V, F = mesh
    sk = skelseg.skeleton(V, F, **{"voxel.resolution": RES})
    pts, edges = sk["points"], sk["edges"]
    assert pts.shape[1] == 3 and edges.shape[1] == 2
    assert edges.min() >= 0 and edges.max() < len(pts)
    assert len(sk["node_types"]) == len(pts)
    # Four legs, a tail and a head: at least six terminals, and no ring on a genus-0 shape.
    assert sk["node_types"].count("terminal") >= 6
    assert sk["rings"] == 0
    assert all(c["type"] in ("attracting", "repelling", "saddle", "reversal") for c in sk["critical_points"])
    # The skeleton lies inside the bounding box, to a voxel (terminals reach the voxel surface).
    h = sk["transform"]["voxel_size"]
    assert (pts >= V.min(axis=0) - h).all() and (pts <= V.max(axis=0) + h).all()


def test_the_crossings_interior_gives_the_command_lines_labels(mesh, quadruped, truth, tmp_path):
    """voxel.method=crossings reads the soup's points in double: the arrays and the file agree."""
    V, F = mesh
    labels = skelseg.segment(V, F, **{"voxel.resolution": RES, "voxel.method": "crossings"})["labels"]
    out = tmp_path / "cli"
    subprocess.run([BIN, "--quiet", "segment", str(quadruped), "-o", str(out), "--set", f"voxel.resolution={RES}",
                    "--set", "voxel.method=crossings"], check=True, stdout=subprocess.DEVNULL)
    assert (np.loadtxt(out / "labels.seg", dtype=int) == labels).all()
    assert len(np.unique(labels)) == len(np.unique(truth))


def test_segment_labels_equal_the_command_lines(mesh, quadruped, segmented, tmp_path):
    V, F = mesh
    labels = segmented["labels"]
    assert labels.shape == (len(F),)
    assert segmented["parts"] == len(np.unique(labels)) >= 6
    assert segmented["report"]["parts"] == segmented["parts"]
    out = tmp_path / "cli"
    subprocess.run([BIN, "--quiet", "segment", str(quadruped), "-o", str(out), "--set", f"voxel.resolution={RES}"],
                   check=True, stdout=subprocess.DEVNULL)
    cli = np.loadtxt(out / "labels.seg", dtype=int)
    assert (cli == labels).all()
    accepted = [c for c in segmented["cuts"] if c["accepted"]]
    assert len(accepted) == segmented["parts"] - 1
    assert all(c["reason"] for c in segmented["cuts"] if not c["accepted"])
    # A cut on a branch names its profile; a sheet cut (a flat appendage) none.
    for c in segmented["cuts"]:
        if c["kind"] == "sheet":
            assert c["profile"] is None and c["sample"] is None
        else:
            assert c["profile"] < len(segmented["levels"][c["run"]]["profiles"])
    level0 = segmented["levels"][0]
    assert level0["level"] == 0 and level0["profiles"]
    p = level0["profiles"][0]
    assert len(p["g"]) == len(p["area"]) == len(p["samples"]) > 0


def test_cut_separates_the_head(mesh, truth):
    V, F = mesh
    # The vertex nearest the box's lowest corner (a back foot) and nearest the corner of largest x
    # and z at the lowest y (the head's side): the cheapest cut is the neck, which takes the head
    # off with nothing else.
    lo, hi = V.min(axis=0), V.max(axis=0)
    a = int(np.argmin(np.linalg.norm(V - np.array([lo[0], lo[1], lo[2]]), axis=1)))
    b = int(np.argmin(np.linalg.norm(V - np.array([hi[0], lo[1], hi[2]]), axis=1)))
    cut = skelseg.cut(V, F, a, b, weight="RM")
    labels = cut["labels"]
    assert cut["faces"][0] + cut["faces"][1] == len(F)
    assert cut["value"] > 0
    sink = labels == labels[np.nonzero((F == b).any(axis=1))[0][0]]  # the side of b's faces
    head = truth == 5
    assert (sink & head).sum() >= 0.95 * head.sum()
    assert (sink & ~head).sum() <= 0.02 * (~head).sum()
    # A point terminal picks its nearest vertex: the same cut.
    again = skelseg.cut(V, F, tuple(V[a]), [b], weight="RM")
    assert (again["labels"] == labels).all()


def test_evaluate_scores_a_segmentation_against_itself_as_perfect(mesh, segmented):
    V, F = mesh
    labels = segmented["labels"]
    s = skelseg.evaluate(V, F, labels, [labels])
    assert s["mean"]["one_minus_rand_index"] == pytest.approx(0.0, abs=1e-12)
    assert s["mean"]["hamming"] == pytest.approx(0.0, abs=1e-12)
    one = np.zeros_like(labels)
    worse = skelseg.evaluate(V, F, one, [labels])
    assert worse["mean"]["one_minus_rand_index"] > 0.1


def test_dict_toml_and_keyword_configs_agree(mesh, segmented, tmp_path):
    V, F = mesh
    toml = tmp_path / "c.toml"
    toml.write_text(f"[voxel]\nresolution = {RES}\n")
    by_dict = skelseg.segment(V, F, {"voxel": {"resolution": RES}})
    by_toml = skelseg.segment(V, F, str(toml))
    by_path = skelseg.segment(V, F, pathlib.Path(toml))
    for r in (by_dict, by_toml, by_path):
        assert (r["labels"] == segmented["labels"]).all()
    # Keywords override the config.
    coarse = skelseg.skeleton(V, F, {"voxel.resolution": 64}, **{"voxel.resolution": 32})
    fine = skelseg.skeleton(V, F, {"voxel.resolution": 64})
    assert coarse["transform"]["voxel_size"] == pytest.approx(2 * fine["transform"]["voxel_size"])


def test_bad_input_and_bad_config_are_value_errors(mesh):
    V, F = mesh
    with pytest.raises(ValueError, match=r"\(n, 3\)"):
        skelseg.info(V[:, :2], F)
    bad = F.copy()
    bad[0, 0] = len(V) + 5
    with pytest.raises(ValueError, match="refers to vertex"):
        skelseg.info(V, bad)
    with pytest.raises(ValueError, match="no_such_key"):
        skelseg.segment(V, F, **{"sweep.no_such_key": 1})
    with pytest.raises(ValueError, match="voxel.resolution"):
        skelseg.voxelize(V, F, {"voxel.resolution": 2})
    with pytest.raises(ValueError):
        skelseg.segment(V, F, 42)
    with pytest.raises(ValueError, match="does not exist"):
        skelseg.load_mesh("/nonexistent/mesh.off")
    with pytest.raises(ValueError, match="F must be an integer array"):
        skelseg.info(V, F + 0.5)  # refused, not truncated
    with pytest.raises(ValueError, match="labels must be an integer array"):
        skelseg.evaluate(V, F, np.zeros(len(F)) + 0.5, [np.zeros(len(F), dtype=int)])
    assert skelseg.info(V, F.astype(np.uint32))["closed"] is True  # any integer type
    with pytest.raises(ValueError, match="one label per face"):
        skelseg.evaluate(V, F, np.zeros(3, dtype=int), [np.zeros(len(F), dtype=int)])


def test_internal_errors_are_runtime_errors():
    with pytest.raises(RuntimeError, match="internal"):
        skelseg._raise_internal_error_for_tests()


def test_ctrl_c_stops_a_long_call(mesh):
    V, F = mesh
    timer = threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT))
    t0 = time.monotonic()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        skelseg.segment(V, F, **{"voxel.resolution": 256})
    timer.cancel()
    # At 256 the segmentation takes far longer than this; it stopped at its next step.
    assert time.monotonic() - t0 < 10.0
    # And the module works afterwards.
    assert skelseg.info(V, F)["closed"] is True


def test_example_script_prints_metrics_and_plots_a_profile(tmp_path):
    root = pathlib.Path(__file__).resolve().parents[2]
    data = pathlib.Path(os.environ.get("SKELSEG_DATA", root.parent / "shared" / "data"))
    if not (data / "psb-dev" / "off" / "1.off").exists():
        if os.environ.get("CI") == "true":
            pytest.fail(f"shared data not found at {data} and CI=true: the data-dependent tests must run")
        pytest.skip(f"shared data not found at {data} (set SKELSEG_DATA)")
    out = tmp_path / "profile.png"
    r = subprocess.run(["/usr/bin/python3", str(root / "experiments" / "python_example.py"), "1", "-o", str(out),
                        "--resolution", "64"], capture_output=True, text=True, env={**os.environ, "SKELSEG_DATA": str(data)})
    assert r.returncode == 0, r.stderr
    assert "1-RI" in r.stdout and "references" in r.stdout
    ri = float(r.stdout.split("1-RI ")[1].split()[0])
    assert 0.0 <= ri < 0.5  # a score, of a segmentation into parts
    assert out.stat().st_size > 10_000
