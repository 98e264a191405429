"""`skelseg serve` (issue 37) over HTTP on loopback: the API's cut against `skelseg cut` (same
labels for the same terminals, three weights, both graphs), the segmentation against `skelseg
segment`, bad requests (each a 4xx with a one-line JSON error and the server still serving),
one computation at a time, a bounded loop of cuts with memory stable, the start line, the
warning beyond loopback and a clean stop on SIGINT.

Run from ctest (Serve.Api) with SKELSEG_BIN."""
import http.client
import json
import os
import pathlib
import re
import signal
import subprocess
import threading
import time
import urllib.error
import urllib.request

import numpy as np
import pytest

import serve_support
from serve_support import BIN, TOKEN, Server, run


@pytest.fixture(scope="module")
def terminals(server):
    status, m = server.request("GET", "/api/mesh")
    assert status == 200
    v = np.array(m["vertices"]).reshape(-1, 3)
    x = v[:, 0]
    span = x.max() - x.min()
    source = np.flatnonzero(x < x.min() + 0.02 * span).tolist()
    sink = np.flatnonzero(x > x.max() - 0.02 * span).tolist()
    assert 3 <= len(source) < 200 and 3 <= len(sink) < 200
    return m, source, sink


def test_the_mesh_is_the_file(server, mesh, terminals):
    m, _, _ = terminals
    assert m["name"] == "dumbbell.off"
    lines = [l for l in mesh.read_text().splitlines() if l.strip() and not l.startswith("#")]
    nv, nf, _ = map(int, lines[1].split())
    assert len(m["vertices"]) == 3 * nv and len(m["faces"]) == 3 * nf
    assert "labels" not in m


@pytest.mark.parametrize("weight", ["RM", "RKL", "LT"])
@pytest.mark.parametrize("graph", ["vertices", "faces"])
def test_the_api_cut_is_skelseg_cut(server, mesh, terminals, tmp_path, weight, graph):
    _, source, sink = terminals
    status, r = server.cut(source=source, sink=sink, weight=weight, graph=graph)
    assert status == 200, r
    args = ["cut", str(mesh), "--weight", weight, "--graph", graph, "-o", str(tmp_path / "cut")]
    for v in source:
        args += ["--source", str(v)]
    for v in sink:
        args += ["--sink", str(v)]
    run(*args)
    want = np.loadtxt(tmp_path / "cut" / "labels.seg", dtype=int)
    report = json.loads((tmp_path / "cut" / "report.json").read_text())
    assert np.array_equal(np.array(r["labels"]), want)
    assert r["cut_edges"] == report["cut_edges"] and len(r["boundary"]) == 2 * r["cut_edges"]
    assert r["value"] == pytest.approx(report["cut_value"], rel=1e-12)
    assert r["weight"] == weight and r["graph"] == graph
    # The dumbbell's ends are the two terminals' sides: both sides hold faces.
    assert min(r["faces"]) > 0 and set(r["labels"]) == {0, 1}


def test_the_api_segmentation_is_skelseg_segment(server, mesh, tmp_path):
    status, r = server.request("POST", "/api/segment", {"set": {"salience.min_area": 0.02, "voxel.resolution": 64}})
    assert status == 200, r
    run("segment", str(mesh), "-o", str(tmp_path / "seg"), "--set", "salience.min_area=0.02",
        "--set", "voxel.resolution=64")
    want = np.loadtxt(tmp_path / "seg" / "labels.seg", dtype=int)
    assert np.array_equal(np.array(r["labels"]), want)
    assert r["parts"] == len(set(want)) == 3  # the dumbbell: two ends and the bar
    assert r["report"]["parts"] == 3 and set(r["palette"]) == {"0", "1", "2"}
    # Again: the same labels, the upstream stages read back from the server's cache.
    status, again = server.request("POST", "/api/segment", {"set": {"salience.min_area": 0.02, "voxel.resolution": 64}})
    assert status == 200 and again["labels"] == r["labels"]
    assert not any(l["upstream_cached"] for l in r["report"]["levels"])
    assert all(l["upstream_cached"] for l in again["report"]["levels"])


def expect_error(status, body, want_status, fragment):
    serve_support.expect_error((status, body), want_status, fragment)


def test_bad_requests_are_one_line_4xx_and_the_server_serves_on(server, terminals):
    _, source, sink = terminals
    expect_error(*server.request("POST", "/api/cut", raw=b'{"source": [1, 2'), 400, "malformed JSON")
    expect_error(*server.request("POST", "/api/cut", raw=b"[1, 2]"), 400, "a JSON object")
    expect_error(*server.request("POST", "/api/cut", raw=b"x" * (8 * 1024 * 1024 + 1)), 413, "over the limit")
    expect_error(*server.cut(source=source, sink=sink, weight="XX"), 400, "cut.weight")
    expect_error(*server.cut(source=source, sink=sink, graph="edges"), 400, "cut.graph")
    expect_error(*server.cut(source=source, sink=[10 ** 8]), 400, "out of range")
    expect_error(*server.cut(source=[-1], sink=sink), 400, "out of range")
    expect_error(*server.cut(source=[], sink=sink), 400, "non-empty array")
    expect_error(*server.cut(source=["a"], sink=sink), 400, "not a vertex id")
    expect_error(*server.cut(source=source, sink=source[:1]), 400, "both a source and a sink")
    expect_error(*server.cut(source=source, sink=sink, set={"no.such_key": 1}), 400, "unknown parameter")
    expect_error(*server.request("POST", "/api/segment", {"set": {"salience.min_area": -1}}), 400, "salience.min_area")
    expect_error(*server.request("POST", "/api/segment", {"set": {"voxel.resolution": [1]}}), 400, "a string, a number")
    expect_error(*server.request("GET", "/api/mesh", token=False), 403, "token")
    expect_error(*server.request("GET", "/api/mesh", token=False, headers={"Authorization": "Bearer nope"}), 403, "token")
    expect_error(*server.request("GET", "/api/mesh?token=" + "0" * 32, token=False), 403, "token")
    expect_error(*server.request("GET", "/", token=False), 403, "token")
    for path in ["/../etc/passwd", "/api/../../etc/passwd", "/%2e%2e/%2e%2e/etc/passwd", "/api/mesh/../../x", "/runs"]:
        status, body = server.request("GET", path)
        assert 400 <= status < 500 and set(body) == {"error"}, (path, status, body)
    status, body = server.request("GET", "/api/mesh")
    assert status == 200 and len(body["faces"]) > 0
    status, page = server.request("GET", "/?token=" + server.token, token=False)
    assert status == 200 and b"@THREE@" not in page and b"/api/cut" in page


def test_one_computation_at_a_time(server, terminals):
    _, source, sink = terminals
    done = {}
    slow = threading.Thread(target=lambda: done.update(r=server.request(
        "POST", "/api/segment", {"set": {"voxel.resolution": 192, "cache.enable": False}})))
    slow.start()
    busy = False
    for _ in range(600):
        status, p = server.request("GET", "/api/progress")
        assert status == 200
        if p["busy"]:
            busy = True
            break
        time.sleep(0.01)
    if busy:
        expect_error(*server.cut(source=source, sink=sink), 503, "busy")
    slow.join()
    assert done["r"][0] == 200
    assert busy, "the segmentation at 192 was over before the progress showed it"
    assert server.cut(source=source, sink=sink)[0] == 200


def test_five_hundred_cuts_without_a_failure_or_growth(server, terminals):
    _, source, sink = terminals
    rng = np.random.default_rng(3)
    weights = ["RM", "RKL", "RLT"]
    before = None
    for i in range(500):
        s = rng.choice(source, size=3, replace=False).tolist()
        t = rng.choice(sink, size=3, replace=False).tolist()
        status, r = server.cut(source=s, sink=t, weight=weights[i % 3], graph=("vertices", "faces")[i % 2])
        assert status == 200, (i, r)
        if i == 99:
            before = server.rss_kb()
    after = server.rss_kb()
    assert after - before < 20_000, f"resident memory grew from {before} kB to {after} kB over 400 cuts"


def test_sigint_stops_a_running_segmentation(mesh):
    s = Server(mesh)
    result = {}
    slow = threading.Thread(target=lambda: result.update(r=s.request(
        "POST", "/api/segment", {"set": {"voxel.resolution": 256, "cache.enable": False}})))
    slow.start()
    for _ in range(600):
        if s.request("GET", "/api/progress")[1]["busy"]:
            break
        time.sleep(0.01)
    rc, err = s.stop()
    slow.join(timeout=30)
    assert rc == 0 and "skelseg serve: stopped" in err, err
    assert not slow.is_alive()
    # Stopped, not finished: the request was answered "cancelled" or its connection closed.
    assert "r" not in result or (result["r"][0] == 500 and result["r"][1]["error"] == "cancelled"), result


def test_start_line_warning_and_errors(mesh, tmp_path):
    s = Server(mesh, "--host", "0.0.0.0", token=None)
    assert len(s.token) == 32 and s.url.startswith("http://0.0.0.0:")
    assert s.request("GET", "/api/progress")[0] == 200
    rc, err = s.stop()
    assert rc == 0 and "warning: listening beyond this machine" in err
    r = subprocess.run([BIN, "serve", str(tmp_path / "none.off")], capture_output=True, text=True, timeout=30)
    assert r.returncode != 0 and r.stderr.count("\n") == 1, r.stderr
    r = subprocess.run([BIN, "serve", str(tmp_path)], capture_output=True, text=True, timeout=30)
    assert r.returncode != 0 and "not a segment folder" in r.stderr and r.stderr.count("\n") == 1, r.stderr
    r = subprocess.run([BIN, "serve", str(mesh), "--set", "cut.weight=XX"], capture_output=True, text=True, timeout=30)
    assert r.returncode != 0 and "cut.weight" in r.stderr and r.stderr.count("\n") == 1, r.stderr


def test_a_segment_folder_is_served_with_its_labels(mesh, tmp_path):
    run("segment", str(mesh), "-o", str(tmp_path / "seg"), "--set", "voxel.resolution=48")
    s = Server(tmp_path / "seg")
    status, m = s.request("GET", "/api/mesh")
    s.stop()
    assert status == 200
    want = np.loadtxt(tmp_path / "seg" / "labels.seg", dtype=int)
    assert m["name"] == "dumbbell.off" and np.array_equal(np.array(m["labels"]), want)
    assert set(m["palette"]) == {str(l) for l in set(want.tolist())}
    (tmp_path / "exp" / "runs").mkdir(parents=True)
    (tmp_path / "exp" / "summary.csv").write_text("name\n")
    r = subprocess.run([BIN, "serve", str(tmp_path / "exp")], capture_output=True, text=True, timeout=30)
    assert r.returncode != 0 and "serve one of its runs" in r.stderr and r.stderr.count("\n") == 1, r.stderr
