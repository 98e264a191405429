#!/usr/bin/python3
"""Seeded mutation fuzzing of the command line: small meshes in the four formats (OFF, OBJ, PLY
ASCII and binary, STL ASCII and binary) and TOML configs, byte- and token-mutated, each run
through `skelseg` with a time bound. Every case must exit 0 (accepted) or 1 (one-line input
error): an exit by signal, an internal error (3), a multi-line error or a hang past the bound is
a failure, and the case is kept in OUT/failures/ with the command that reproduces it.

usage: fuzz_cli.py SKELSEG OUT [--cases N] [--seed S] [--timeout T] [--jobs J]
       fuzz_cli.py --write-corpus DIR   (the libFuzzer corpus committed in tests/fuzz/corpus)
Mesh cases run `info` (the readers and the topology report); every fourth also runs `segment`
at a coarse grid. Config cases run `segment` of a small mesh with the mutated `--config` (at
most --timeout seconds each: a mutation that asks for a fine grid is a slow run, not a hang,
so the grid is held by `--set voxel.resolution=20`, which a config cannot override)."""
import argparse
import concurrent.futures
import os
import random
import shutil
import struct
import subprocess
import sys
import time

# A unit cube, outward triangles (and quads for OBJ/OFF), the seeds of the mesh mutations.
CUBE_V = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (0, 0, 1), (1, 0, 1), (1, 1, 1), (0, 1, 1)]
CUBE_T = [(0, 2, 1), (0, 3, 2), (4, 5, 6), (4, 6, 7), (0, 1, 5), (0, 5, 4),
          (1, 2, 6), (1, 6, 5), (2, 3, 7), (2, 7, 6), (3, 0, 4), (3, 4, 7)]
CUBE_Q = [(0, 3, 2, 1), (4, 5, 6, 7), (0, 1, 5, 4), (1, 2, 6, 5), (2, 3, 7, 6), (3, 0, 4, 7)]


def cube_seeds():
    """Hand-written cubes in every format and encoding, by file name."""
    out = {}

    def put(name, data):
        out[name] = data if isinstance(data, bytes) else data.encode()

    put("cube.off", "OFF\n8 6 0\n" + "".join("%g %g %g\n" % v for v in CUBE_V) + "".join("4 %d %d %d %d\n" % q for q in CUBE_Q))
    put("cube.obj", "# cube\n" + "".join("v %g %g %g\n" % v for v in CUBE_V) + "".join("f %d/1 %d/1 %d/1 %d/1\n" % tuple(i + 1 for i in q) for q in CUBE_Q))
    put("cube.ply", "ply\nformat ascii 1.0\nelement vertex 8\nproperty float x\nproperty float y\nproperty float z\n"
        "element face 12\nproperty list uchar int vertex_indices\nend_header\n"
        + "".join("%g %g %g\n" % v for v in CUBE_V) + "".join("3 %d %d %d\n" % t for t in CUBE_T))
    binply = (b"ply\nformat binary_little_endian 1.0\nelement vertex 8\nproperty float x\nproperty float y\nproperty float z\n"
              b"element face 12\nproperty list uchar int vertex_indices\nend_header\n"
              + b"".join(struct.pack("<3f", *v) for v in CUBE_V) + b"".join(struct.pack("<B3i", 3, *t) for t in CUBE_T))
    put("cube-bin.ply", binply)

    def tri_normal(t):
        a, b, c = (CUBE_V[i] for i in t)
        u = [b[k] - a[k] for k in range(3)]
        w = [c[k] - a[k] for k in range(3)]
        return (u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0])

    stl = "solid cube\n"
    for t in CUBE_T:
        stl += " facet normal %g %g %g\n  outer loop\n" % tri_normal(t)
        stl += "".join("   vertex %g %g %g\n" % CUBE_V[i] for i in t) + "  endloop\n endfacet\n"
    put("cube.stl", stl + "endsolid cube\n")
    binstl = b"\0" * 80 + struct.pack("<I", len(CUBE_T))
    for t in CUBE_T:
        binstl += struct.pack("<3f", *tri_normal(t)) + b"".join(struct.pack("<3f", *CUBE_V[i]) for i in t) + b"\0\0"
    put("cube-bin.stl", binstl)
    return out


def seeds(skelseg, work):
    """Seed files by name: the cubes, and a star from `skelseg shape` in each format."""
    out = cube_seeds()
    for ext in ("off", "obj", "ply", "stl"):
        path = os.path.join(work, "star." + ext)
        r = subprocess.run([skelseg, "--quiet", "shape", "star", "--set", "resolution=40", "-o", path],
                           stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        if r.returncode != 0:
            sys.exit("fuzz: cannot make the star seed: " + r.stderr.decode(errors="replace"))
        with open(path, "rb") as f:
            out["star." + ext] = f.read()
    return out


def write_corpus(folder):
    """The libFuzzer corpus of tests/fuzz/fuzz_readers.cpp: a kind byte (0 OFF, 1 OBJ, 2 PLY,
    3 STL, 4 TOML) before each cube seed, and a config of the target's keys."""
    os.makedirs(folder, exist_ok=True)
    kind = {".off": 0, ".obj": 1, ".ply": 2, ".stl": 3}
    files = {name: bytes([kind[os.path.splitext(name)[1]]]) + data for name, data in cube_seeds().items()}
    files["config.toml"] = bytes([4]) + b'[voxel]\nresolution = 64\n[sweep]\npeak = 0.5\n[crease]\nenable = false\n[boundary]\nweight = "KL"\n'
    for name, data in files.items():
        with open(os.path.join(folder, name), "wb") as f:
            f.write(data)



INTERESTING = [b"0", b"-1", b"1e308", b"-1e308", b"1e-308", b"nan", b"inf", b"-inf", b"4294967296", b"2147483647",
               b"-2147483648", b"99999999999999999999", b"0.0", b"-0", b"1e30", b"1e-30", b"\"\"", b"true", b"[]", b"{}"]


def mutate(data, rng):
    """One to four mutations: byte flips, inserted or deleted runs, numbers replaced by extremes,
    lines duplicated, swapped or dropped, truncation."""
    b = bytearray(data)
    for _ in range(1 if rng.random() < 0.5 else rng.randint(2, 4)):
        op = rng.randrange(9)
        n = len(b)
        if n == 0:
            b += bytes(rng.randrange(256) for _ in range(rng.randint(1, 16)))
            continue
        i = rng.randrange(n)
        if op == 0:
            b[i] ^= 1 << rng.randrange(8)
        elif op == 1:
            b[i] = rng.randrange(256)
        elif op == 2:
            b[i:i] = bytes(rng.randrange(256) for _ in range(rng.randint(1, 8)))
        elif op == 3:
            del b[i:i + rng.randint(1, 32)]
        elif op == 4:
            del b[i:]
        elif op == 5 or op == 6:
            # a number token replaced by an extreme or odd value
            starts = [k for k in range(n) if chr(b[k]) in "0123456789-." and (k == 0 or chr(b[k - 1]) in " \n\t=/")]
            if starts:
                k = rng.choice(starts)
                e = k
                while e < n and chr(b[e]) not in " \n\t/":
                    e += 1
                b[k:e] = rng.choice(INTERESTING)
        else:
            lines = bytes(b).split(b"\n")
            j = rng.randrange(len(lines))
            if op == 7:
                lines.insert(j, lines[rng.randrange(len(lines))])
            elif len(lines) > 1:
                k = rng.randrange(len(lines))
                lines[j], lines[k] = lines[k], lines[j]
            b = bytearray(b"\n".join(lines))
    return bytes(b)


def run_case(skelseg, case_dir, args, timeout):
    """Runs one command; returns (ok, what describes a failure, the command, exit code or None)."""
    out = os.path.join(case_dir, "out")
    cmd = [skelseg, "--quiet", "--threads", "1"] + [a.replace("{out}", out) for a in args]
    t = time.monotonic()
    try:
        r = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, timeout=timeout)
    except subprocess.TimeoutExpired:
        return False, "hang: no exit within %g s" % timeout, cmd, None
    err = r.stderr.decode(errors="replace")
    if r.returncode < 0:
        return False, "signal %d after %.1f s: %s" % (-r.returncode, time.monotonic() - t, err.strip()[:300]), cmd, None
    if r.returncode not in (0, 1):
        return False, "exit %d: %s" % (r.returncode, err.strip()[:300]), cmd, r.returncode
    if r.returncode == 1 and (err.count("\n") != 1 or not err.startswith("skelseg: error: ")):
        return False, "exit 1 without exactly one error line: %r" % err[:300], cmd, 1
    return True, "", cmd, r.returncode


def main():
    if len(sys.argv) == 3 and sys.argv[1] == "--write-corpus":
        write_corpus(sys.argv[2])
        return
    ap = argparse.ArgumentParser()
    ap.add_argument("skelseg")
    ap.add_argument("out")
    ap.add_argument("--cases", type=int, default=520)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--timeout", type=float, default=20.0)
    ap.add_argument("--jobs", type=int, default=2)
    a = ap.parse_args()

    shutil.rmtree(a.out, ignore_errors=True)
    work = os.path.join(a.out, "work")
    os.makedirs(work)
    mesh_seeds = seeds(a.skelseg, work)
    names = sorted(mesh_seeds)
    cube = os.path.join(work, "seed-cube.off")
    with open(cube, "wb") as f:
        f.write(mesh_seeds["cube.off"])
    # The config seed: every key segment has, as a run resolves and writes them.
    r = subprocess.run([a.skelseg, "--quiet", "segment", cube, "--set", "voxel.resolution=20", "-o", os.path.join(work, "seed-run")],
                       stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    if r.returncode != 0:
        sys.exit("fuzz: the seed run failed: " + r.stderr.decode(errors="replace"))
    with open(os.path.join(work, "seed-run", "config.toml"), "rb") as f:
        config_seed = f.read()

    # The cases, made up front from the seed so that a run is reproducible at any --jobs.
    rng = random.Random(a.seed)
    cases = []
    for i in range(a.cases):
        case_dir = os.path.join(work, "c%04d" % i)
        if i % 5 == 4:  # a config case
            data = mutate(config_seed, rng)
            path = os.path.join(case_dir, "config.toml")
            args = ["segment", cube, "--config", path, "--set", "voxel.resolution=20", "-o", "{out}"]
        else:
            seed_name = names[rng.randrange(len(names))]
            data = mutate(mesh_seeds[seed_name], rng)
            path = os.path.join(case_dir, "mesh" + os.path.splitext(seed_name)[1])
            if i % 4 == 0:
                args = ["segment", path, "--set", "voxel.resolution=20", "--set", "hierarchy.max_level=1", "-o", "{out}"]
            else:
                args = ["info", path]
        cases.append((case_dir, path, data, args))

    def one(case):
        case_dir, path, data, args = case
        os.makedirs(case_dir)
        with open(path, "wb") as f:
            f.write(data)
        ok, what, cmd, code = run_case(a.skelseg, case_dir, args, a.timeout)
        if ok:
            shutil.rmtree(case_dir, ignore_errors=True)
        return ok, what, cmd, case_dir, (args[0], code)

    t = time.monotonic()
    failures = []
    passed = 0
    codes = {}
    with concurrent.futures.ThreadPoolExecutor(max_workers=a.jobs) as pool:
        for ok, what, cmd, case_dir, key in pool.map(one, cases):
            passed += ok
            codes[key] = codes.get(key, 0) + 1
            if not ok:
                kept = os.path.join(a.out, "failures", os.path.basename(case_dir))
                shutil.copytree(case_dir, kept, dirs_exist_ok=True)
                failures.append("%s: %s\n  reproduce: %s" % (kept, what, " ".join(cmd)))
    took = time.monotonic() - t
    print("fuzz: %d cases (seed %d) in %.1f s: %d passed, %d failed" % (a.cases, a.seed, took, passed, len(failures)))
    print("  by command and exit: " + ", ".join("%s %s: %d" % (k[0], "timeout/signal" if k[1] is None else "exit %d" % k[1], n)
                                              for k, n in sorted(codes.items(), key=lambda kv: (kv[0][0], -1 if kv[0][1] is None else kv[0][1]))))
    for f in failures:
        print(f)
    shutil.rmtree(work, ignore_errors=True)
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
