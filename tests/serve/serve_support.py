"""What the serve tests share: a `skelseg serve` process on loopback, its JSON requests, its
resident memory, and raw sockets for requests no HTTP library sends."""
import http.client
import json
import os
import re
import signal
import socket
import subprocess

BIN = os.environ["SKELSEG_BIN"]
TOKEN = "0123456789abcdef0123456789abcdef"


def run(*args, cwd=None):
    subprocess.run([BIN, "--quiet", *args], check=True, cwd=cwd, stdout=subprocess.DEVNULL)


class Server:
    def __init__(self, mesh, *args, token=TOKEN):
        self.proc = subprocess.Popen([BIN, "serve", str(mesh), "--port", "0", *(["--token", token] if token else []),
                                      *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        line = self.proc.stdout.readline()
        m = re.match(r"skelseg serve: (http://[0-9.]+:(\d+)/\?token=([0-9a-f]+))  \(Ctrl-C stops\)$", line.strip())
        assert m, (line, self.proc.stderr.read() if self.proc.poll() is not None else "")
        self.url, self.port, self.token = m.group(1), int(m.group(2)), m.group(3)
        self.host = f"127.0.0.1:{self.port}"

    def request(self, method, path, body=None, token=True, raw=None, headers=None, full=False):
        conn = http.client.HTTPConnection("127.0.0.1", self.port, timeout=120)
        h = dict(headers or {})
        if token:
            h["Authorization"] = "Bearer " + self.token
        data = raw if raw is not None else (json.dumps(body).encode() if body is not None else None)
        if data is not None:
            h.setdefault("Content-Type", "application/json")
        conn.request(method, path, body=data, headers=h)
        r = conn.getresponse()
        payload = r.read()
        conn.close()
        parsed = json.loads(payload) if r.getheader("Content-Type", "").startswith("application/json") else payload
        return (r.status, parsed, dict(r.getheaders())) if full else (r.status, parsed)

    def cut(self, **body):
        return self.request("POST", "/api/cut", body)

    def rss_kb(self):
        for line in open(f"/proc/{self.proc.pid}/status"):
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
        raise AssertionError("no VmRSS")

    def stop(self, sig=signal.SIGINT, timeout=30):
        self.proc.send_signal(sig)
        out, err = self.proc.communicate(timeout=timeout)
        return self.proc.returncode, err

    def connect(self, timeout=10):
        return socket.create_connection(("127.0.0.1", self.port), timeout=timeout)


def expect_error(answer, want_status, fragment):
    """`answer` (status, body, ...) is the error `want_status` with one line holding `fragment`."""
    status, body = answer[0], answer[1]
    assert status == want_status, answer
    assert isinstance(body, dict) and set(body) == {"error"}, body
    assert "\n" not in body["error"] and fragment in body["error"], body


def read_answer(sock):
    """The status and the JSON body of one answer read from a raw socket (None, None when the
    server closed the connection without one)."""
    data = b""
    try:
        while b"\r\n\r\n" not in data:
            chunk = sock.recv(65536)
            if not chunk:
                return None, None
            data += chunk
        head, _, rest = data.partition(b"\r\n\r\n")
        status = int(head.split(b" ")[1])
        m = re.search(rb"(?i)\r\ncontent-length: *(\d+)", head)
        length = int(m.group(1)) if m else 0
        while len(rest) < length:
            chunk = sock.recv(65536)
            if not chunk:
                break
            rest += chunk
    except (ConnectionResetError, BrokenPipeError):
        return (None, None) if not data else (int(data.split(b" ")[1]), None)
    return status, json.loads(rest[:length]) if length else None
