"""The serve tests' shared fixtures: a dumbbell mesh and a server of it on loopback, for a module."""
import pytest

from serve_support import Server, run


@pytest.fixture(scope="module")
def mesh(tmp_path_factory):
    d = tmp_path_factory.mktemp("dumbbell")
    run("shape", "dumbbell", "-o", str(d / "dumbbell.off"))
    return d / "dumbbell.off"


@pytest.fixture(scope="module")
def server(mesh):
    s = Server(mesh)
    assert s.url.startswith("http://127.0.0.1:")  # loopback unless told
    yield s
    rc, err = s.stop()
    assert rc == 0 and "skelseg serve: stopped" in err, err
