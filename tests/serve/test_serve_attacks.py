"""`skelseg serve` against the requests an attacker (or a careless script) sends: paths and
limits in a request's parameters, other origins and Host names, bodies without a length, heads
without an end, clients that send slowly, bytes that are not UTF-8, a second server on the port,
unknown fields, a short token. Each is answered with one JSON error line and costs the server
neither files, memory, workers nor its state; docs/serve.md's security section lists them.

Run from ctest (Serve.Attacks) with SKELSEG_BIN."""
import json
import os
import signal
import socket
import subprocess
import threading
import time

import pytest

from serve_support import BIN, TOKEN, Server, expect_error, read_answer, run


def not_busy(server):
    status, p = server.request("GET", "/api/progress")
    return status == 200 and p["busy"] is False


def test_a_request_names_no_folder(server, tmp_path):
    folder = tmp_path / "victim"
    folder.mkdir()
    (folder / "keep.bin").write_bytes(b"\0" * 3_000_000)
    for sets in ({"cache.dir": str(folder)}, {"cache.dir": str(folder), "cache.max_mb": 1},
                 {"cache.dir": str(tmp_path / "new" / "deeper")}):
        status, body = server.request("POST", "/api/segment", {"set": {**sets, "voxel.resolution": 32}})
        expect_error((status, body), 400, "cache.dir" if "cache.dir" in sets else "cache.max_mb")
        assert "command line" in body["error"]
    assert sorted(p.name for p in folder.iterdir()) == ["keep.bin"] and (folder / "keep.bin").stat().st_size == 3_000_000
    assert not (tmp_path / "new").exists()
    for key in ("output.grids", "output.zones"):
        expect_error(server.request("POST", "/api/segment", {"set": {key: True}}), 400, key)


@pytest.mark.parametrize("sets, key", [
    ({"voxel.max_resolution": 1024}, "voxel.max_resolution"),
    ({"field.max_memory_gb": 4096}, "field.max_memory_gb"),
    ({"cache.max_mb": 1}, "cache.max_mb"),
    ({"voxel.resolution": 1024}, "voxel.max_resolution"),
    ({"voxel.resolution": 257}, "voxel.max_resolution"),
    ({"voxel.size": 1e-4}, "voxel.max_resolution"),
    ({"voxel.resolution": 1024, "voxel.max_resolution": 1024, "field.max_memory_gb": 4096}, "field.max_memory_gb"),
])
def test_a_request_raises_no_limit(server, sets, key):
    before = server.rss_kb()
    status, body = server.request("POST", "/api/segment", {"set": sets})
    expect_error((status, body), 400, key)
    assert server.rss_kb() - before < 20_000
    assert not_busy(server)


def test_the_cut_takes_no_machine_key_either(server):
    expect_error(server.cut(source=[0], sink=[1], set={"cache.dir": "/tmp"}), 400, "unknown parameter `cache.dir`")


def test_another_origin_is_refused_before_anything_runs(server):
    body = json.dumps({"set": {"voxel.resolution": 32}}).encode()
    # What a page elsewhere can send without a preflight: a text/plain POST with the token in the query.
    for headers in ({"Content-Type": "text/plain", "Origin": "http://evil.example"},
                    {"Content-Type": "application/json", "Origin": "http://evil.example"},
                    {"Content-Type": "application/json", "Origin": "null"},
                    {"Content-Type": "application/json", "Sec-Fetch-Site": "cross-site"}):
        status, answer = server.request("POST", "/api/segment?token=" + server.token, raw=body, token=False,
                                        headers=headers)
        expect_error((status, answer), 403, "refused")
    # The page's own origin, but not JSON: 415.
    expect_error(server.request("POST", "/api/segment", raw=body,
                                headers={"Content-Type": "text/plain", "Origin": "http://" + server.host}),
                 415, "application/json")
    expect_error(server.request("POST", "/api/segment", raw=body,
                                headers={"Content-Type": "application/x-www-form-urlencoded"}), 415, "application/json")
    status, ok = server.request("POST", "/api/segment", raw=body, headers={"Origin": "http://" + server.host})
    assert status == 200 and ok["parts"] >= 1


@pytest.mark.parametrize("host", ["evil.example:{port}", "rebind.attacker.test:{port}", "127.0.0.1:1", "127.0.0.1",
                                  "localhost.evil.example:{port}", ""])
def test_a_wrong_host_is_refused(server, host):
    h = host.format(port=server.port)
    expect_error(server.request("GET", "/api/mesh", headers={"Host": h}), 403, "Host")


def test_the_loopback_names_are_this_server(server):
    for h in (f"127.0.0.1:{server.port}", f"localhost:{server.port}", f"LOCALHOST:{server.port}"):
        assert server.request("GET", "/api/progress", headers={"Host": h})[0] == 200


def send_chunked(server, with_token, megabytes=64):
    """A POST whose body comes in chunks, 64 MiB in all unless refused first; the answer read
    after the first MiB."""
    sock = server.connect()
    query = "?token=" + server.token if with_token else ""
    sock.sendall((f"POST /api/cut{query} HTTP/1.1\r\nHost: {server.host}\r\nContent-Type: application/json\r\n"
                  "Transfer-Encoding: chunked\r\n\r\n").encode())
    chunk = b"%x\r\n" % (1 << 20) + b"[" * (1 << 20) + b"\r\n"
    sent = 0
    try:
        for _ in range(megabytes):
            sock.sendall(chunk)
            sent += 1
    except (BrokenPipeError, ConnectionResetError):
        pass
    status, body = read_answer(sock)
    sock.close()
    return status, body, sent


@pytest.mark.parametrize("with_token", [False, True])
def test_a_chunked_body_is_not_read(server, with_token):
    before = server.rss_kb()
    status, body, _ = send_chunked(server, with_token)
    # The answer comes before the body is read; a client still sending may see the connection
    # closed instead, once the server has dropped what it will not read.
    # Without the token the head is refused for that (403), with it for the framing (411).
    assert status in (411 if with_token else 403, None), (status, body)
    if body is not None:
        assert ("Content-Length" if with_token else "token") in body["error"]
    assert server.rss_kb() - before < 20_000
    assert not_busy(server) and server.request("GET", "/api/mesh")[0] == 200


def test_a_million_header_lines_are_not_read(server):
    before = server.rss_kb()
    sock = server.connect()
    sock.sendall(f"GET /api/mesh?token={server.token} HTTP/1.1\r\nHost: {server.host}\r\n".encode())
    line = b"X-Filler: " + b"a" * 96 + b"\r\n"  # 108 bytes: a million is 103 MiB
    block = line * 1000
    try:
        for _ in range(1000):
            sock.sendall(block)
    except (BrokenPipeError, ConnectionResetError):
        pass
    status, body = read_answer(sock)
    sock.close()
    assert status in (431, None), (status, body)
    assert server.rss_kb() - before < 20_000
    # Many short lines within the byte limit: the line limit.
    sock = server.connect()
    sock.sendall(f"GET /api/mesh?token={server.token} HTTP/1.1\r\nHost: {server.host}\r\n".encode() +
                 b"A: b\r\n" * 200 + b"\r\n")
    status, body = read_answer(sock)
    sock.close()
    assert status == 431 and "header lines" in body["error"]


def test_slow_clients_hold_nothing_and_a_stop_is_prompt(mesh):
    s = Server(mesh)
    stop = threading.Event()

    def slow():
        try:
            sock = s.connect(timeout=30)
            sock.sendall(f"GET /api/mesh?token={s.token} HTTP/1.1\r\n".encode())
            while not stop.is_set():
                sock.sendall(b"X-Slow: 1\r\n")
                stop.wait(1.0)
            sock.close()
        except OSError:
            pass  # dropped by the server, as it should

    threads = [threading.Thread(target=slow) for _ in range(16)]
    for t in threads:
        t.start()
    time.sleep(1.5)
    for _ in range(5):
        t0 = time.monotonic()
        status, _ = s.request("GET", "/api/progress")
        assert status == 200 and time.monotonic() - t0 < 1.0
    # Slow clients are dropped at the head's deadline (3 s): the request above still came first.
    t0 = time.monotonic()
    s.proc.send_signal(signal.SIGTERM)
    s.proc.communicate(timeout=10)
    took = time.monotonic() - t0
    stop.set()
    for t in threads:
        t.join(timeout=10)
    assert s.proc.returncode == 0 and took < 2.0, took


def test_a_body_that_is_not_utf8(server):
    raw = b'{"source":[0],"sink":[100],"x":"\xff"}'
    status, body = server.request("POST", "/api/cut", raw=raw)
    expect_error((status, body), 400, "malformed JSON")
    json.dumps(body, ensure_ascii=False).encode("utf-8")  # the answer is valid UTF-8
    assert not_busy(server)
    status, body = server.request("POST", "/api/segment", raw=b'{"set": {"\xc3\x28": 1}}')
    expect_error((status, body), 400, "malformed JSON")
    assert not_busy(server)
    # A parameter name of valid UTF-8 that is no key: named in the error, as valid JSON.
    expect_error(server.request("POST", "/api/segment", {"set": {"voxel.résolution": 1}}), 400, "voxel.résolution")


def test_a_second_server_on_the_port_fails(server, mesh):
    r = subprocess.run([BIN, "serve", str(mesh), "--port", str(server.port), "--token", TOKEN], capture_output=True,
                       text=True, timeout=30)
    assert r.returncode != 0 and r.stderr.count("\n") == 1 and "in use" in r.stderr, r.stderr
    assert server.request("GET", "/api/progress")[0] == 200


def test_unknown_fields_are_named(server):
    expect_error(server.cut(source=[0], sink=[1], weigth="RM"), 400, "unknown field `weigth`")
    expect_error(server.request("POST", "/api/segment", {"sets": {"voxel.resolution": 32}}), 400, "unknown field `sets`")


def test_vertex_ids_are_reported_as_given(server):
    expect_error(server.cut(source=[18446744073709551615], sink=[1]), 400, "vertex 18446744073709551615 is out")
    expect_error(server.cut(source=[-9223372036854775808], sink=[1]), 400, "vertex -9223372036854775808 is out")
    expect_error(server.cut(source=[2 ** 31], sink=[1]), 400, f"vertex {2 ** 31} is out")


def test_a_short_or_unprintable_token_is_refused(mesh):
    for token in ("x", "0123456789abcde", "0123456789abcdef 0123"):
        r = subprocess.run([BIN, "serve", str(mesh), "--port", "0", "--token", token], capture_output=True, text=True,
                           timeout=30)
        assert r.returncode != 0 and r.stderr.count("\n") == 1 and "--token" in r.stderr, (token, r.stderr)


def test_the_printed_address_is_encoded(mesh):
    token = "ab/cd?ef&gh=ij#kl%mn+op"
    proc = subprocess.Popen([BIN, "serve", str(mesh), "--port", "0", "--token", token], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    line = proc.stdout.readline()
    proc.send_signal(signal.SIGINT)
    proc.communicate(timeout=30)
    assert "?token=ab%2Fcd%3Fef%26gh%3Dij%23kl%25mn%2Bop  (Ctrl-C stops)" in line, line


def test_every_answer_carries_the_security_headers(server):
    want = {"X-Content-Type-Options": "nosniff", "Referrer-Policy": "no-referrer", "Cache-Control": "no-store",
            "X-Frame-Options": "DENY"}
    answers = [server.request("GET", "/", full=True), server.request("GET", "/api/mesh", full=True),
               server.request("GET", "/nothing", full=True), server.request("GET", "/api/mesh", token=False, full=True),
               server.request("POST", "/api/cut", raw=b"{", full=True),
               server.request("GET", "/api/mesh", headers={"Host": "evil.example"}, full=True)]
    for status, _, headers in answers:
        for k, v in want.items():
            assert headers.get(k) == v, (status, k, headers)
    assert "frame-ancestors 'none'" in answers[0][2]["Content-Security-Policy"]


def test_methods_and_bodies_out_of_place(server):
    expect_error(server.request("DELETE", "/api/mesh"), 405, "GET only")
    expect_error(server.request("GET", "/api/cut"), 405, "POST only")
    expect_error(server.request("GET", "/api/mesh", raw=b"{}"), 400, "no body")
    sock = server.connect()
    sock.sendall(b"GET /api/mesh HTTP/1.1\r\nHost: " + server.host.encode() + b"\r\n folded\r\n\r\n")
    status, body = read_answer(sock)
    sock.close()
    assert status == 400 and "folded" in body["error"]
    sock = server.connect()
    sock.sendall(b"GET /api/mesh HTTP/2.0\r\nHost: " + server.host.encode() + b"\r\n\r\n")
    assert read_answer(sock)[0] == 505
    sock.close()


def test_expect_continue_and_kept_alive_connections(server):
    body = json.dumps({"source": [0], "sink": [1]}).encode()
    sock = server.connect()
    sock.sendall((f"POST /api/cut HTTP/1.1\r\nHost: {server.host}\r\nAuthorization: Bearer {server.token}\r\n"
                  f"Content-Type: application/json\r\nContent-Length: {len(body)}\r\nExpect: 100-continue\r\n\r\n")
                 .encode())
    assert sock.recv(64).startswith(b"HTTP/1.1 100 Continue\r\n\r\n")
    sock.sendall(body)
    status, answer = read_answer(sock)
    assert status == 200 and answer["cut_edges"] > 0 and len(answer["labels"]) > 0
    # The same connection, kept alive: twenty requests, each answered at once (no Nagle delay).
    times = []
    for _ in range(20):
        t0 = time.monotonic()
        sock.sendall(f"GET /api/progress HTTP/1.1\r\nHost: {server.host}\r\nAuthorization: Bearer {server.token}\r\n\r\n"
                     .encode())
        assert read_answer(sock)[0] == 200
        times.append(time.monotonic() - t0)
    sock.close()
    assert sorted(times)[10] < 0.02, times
