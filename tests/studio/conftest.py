"""Fixtures of the studio tests: a copy of the shuttle example, the app
in-process (Starlette's TestClient) and a real server on 127.0.0.1 (uvicorn in
a thread) for the browser tests."""
from __future__ import annotations

import shutil
import socket
import threading
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SHUTTLE = ROOT / "examples" / "shuttle"
CHROMIUM = "/usr/bin/chromium"


@pytest.fixture
def shuttle(tmp_path) -> Path:
    """examples/shuttle copied to a temporary directory; its mission file."""
    d = tmp_path / "shuttle"
    d.mkdir()
    for name in ("mission.yaml", "atlantis.csv"):
        shutil.copyfile(SHUTTLE / name, d / name)
    return d / "mission.yaml"


@pytest.fixture
def client_for():
    from starlette.testclient import TestClient

    from lincov.studio import create_app

    made = []

    def make(mission):
        c = TestClient(create_app(mission), base_url="http://127.0.0.1:8765")
        made.append(c)
        return c

    yield make
    for c in made:
        c.close()


class Server:
    def __init__(self, mission):
        import uvicorn

        from lincov.studio import create_app

        self.app = create_app(mission)
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        self.sock.bind(("127.0.0.1", 0))
        self.url = f"http://127.0.0.1:{self.sock.getsockname()[1]}/"
        self.server = uvicorn.Server(uvicorn.Config(self.app, log_level="warning", lifespan="off"))
        self.thread = threading.Thread(target=self.server.run, kwargs={"sockets": [self.sock]}, daemon=True)

    def __enter__(self):
        self.thread.start()
        while not self.server.started:
            if not self.thread.is_alive():
                raise RuntimeError("the studio server did not start")
            time.sleep(0.02)
        return self

    def __exit__(self, *exc):
        self.server.should_exit = True
        self.thread.join(30)
        self.sock.close()


@pytest.fixture
def serve():
    servers = []

    def start(mission):
        s = Server(mission).__enter__()
        servers.append(s)
        return s

    yield start
    for s in servers:
        s.__exit__(None, None, None)


@pytest.fixture
def browser():
    if not Path(CHROMIUM).is_file():
        pytest.skip("chromium is not installed (apt-get install -y chromium): the studio's browser tests need it")
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, headless=True)
        try:
            yield b
        finally:
            b.close()
