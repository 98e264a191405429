#!/usr/bin/python3
"""How long `skelseg serve` takes to answer a cut, on the shared meshes, as a markdown table.

    bench/serve_cut.py [--cuts 20] [--meshes armadillo_15k.obj,horse_48k.ply,armadillo_43k.obj]

One server per mesh (a fresh process, on loopback). The terminals are what a brush stroke of the
page's default radius (2% of the bounding box's diagonal) marks: the vertices within that radius
of a random vertex, one stroke for the source and one for the sink at least a third of the
diagonal away. For each mesh: the answer to GET /api/mesh (bytes and seconds), the first cut
(which computes the weights) and the median and largest of the next --cuts cuts, as the client
sees them (request to parsed JSON), per weight RM and RKL on the vertex graph.
"""
import argparse
import http.client
import json
import os
import re
import signal
import statistics
import subprocess
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--cuts", type=int, default=20)
    ap.add_argument("--meshes", default="armadillo_15k.obj,horse_48k.ply,armadillo_43k.obj")
    ap.add_argument("--bin", default=os.path.join(ROOT, "build", "release", "skelseg"))
    a = ap.parse_args()
    data = os.environ.get("SKELSEG_DATA", os.path.join(ROOT, "..", "shared", "data"))
    rng = np.random.default_rng(1)
    print("| mesh | faces | /api/mesh MB | /api/mesh s | weight | first cut s | median cut s | slowest cut s |")
    print("|---|---|---|---|---|---|---|---|")
    for name in a.meshes.split(","):
        proc = subprocess.Popen([a.bin, "serve", os.path.join(data, "meshes", name), "--port", "0"],
                                stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
        m = re.search(r":(\d+)/\?token=([0-9a-f]+)", proc.stdout.readline())
        port, token = int(m.group(1)), m.group(2)

        def request(method, path, body=None):
            conn = http.client.HTTPConnection("127.0.0.1", port, timeout=300)
            t = time.perf_counter()
            conn.request(method, path, body=json.dumps(body) if body is not None else None,
                         headers={"Authorization": "Bearer " + token, "Content-Type": "application/json"})
            raw = conn.getresponse().read()
            out = json.loads(raw)
            return out, time.perf_counter() - t, len(raw)

        mesh, t_mesh, size = request("GET", "/api/mesh")
        V = np.array(mesh["vertices"]).reshape(-1, 3)
        diag = np.linalg.norm(V.max(axis=0) - V.min(axis=0))

        def stroke(centre):
            return np.flatnonzero(np.linalg.norm(V - V[centre], axis=1) <= 0.02 * diag).tolist()

        def terminals():
            while True:
                s, t = rng.integers(len(V), size=2)
                if np.linalg.norm(V[s] - V[t]) > diag / 3:
                    return stroke(s), stroke(t)

        for weight in ["RM", "RKL"]:
            times = []
            for i in range(a.cuts + 1):
                src, snk = terminals()
                r, t, _ = request("POST", "/api/cut", {"source": src, "sink": snk, "weight": weight})
                assert "labels" in r, r
                times.append(t)
            print(f"| {name} | {len(mesh['faces']) // 3} | {size / 1e6:.1f} | {t_mesh:.2f} | {weight} | {times[0]:.3f} | "
                  f"{statistics.median(times[1:]):.3f} | {max(times[1:]):.3f} |")
        proc.send_signal(signal.SIGINT)
        proc.wait(timeout=30)


if __name__ == "__main__":
    main()
