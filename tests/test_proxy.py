"""A larger hall (issue 18): two app servers behind nginx, as the README sets it up. Tabs that
speak viser's protocol open the page and drag through the proxy; each server takes its share
of the tabs, each tab sees its own arm follow, and the page itself comes through. Without
nginx these tests skip, except with ``CI=true`` (CI installs it), where they fail."""

from __future__ import annotations

import asyncio
import math
import os
import shutil
import socket
import subprocess
import time
import urllib.request
from pathlib import Path

import pytest

from app.load import PROTOCOL, FakeTab, _serve

NGINX = shutil.which("nginx") or "/usr/sbin/nginx"

CONFIG = """
daemon off;
worker_processes 1;
pid {dir}/nginx.pid;
error_log {dir}/error.log warn;
events {{ worker_connections 1024; }}
http {{
    access_log off;
    client_body_temp_path {dir}/body;
    proxy_temp_path {dir}/proxy;
    fastcgi_temp_path {dir}/fastcgi;
    uwsgi_temp_path {dir}/uwsgi;
    scgi_temp_path {dir}/scgi;
{upstream}
    server {{
        listen 127.0.0.1:{port};
        location / {{
            proxy_pass http://dqfabrik;
            proxy_http_version 1.1;
            proxy_set_header Upgrade $http_upgrade;
            proxy_set_header Connection "upgrade";
            proxy_set_header Host $http_host;
            proxy_read_timeout 1h;
        }}
    }}
}}
"""


def hall_config(directory: Path, port: int, backends: list[int], sticky: bool = True) -> str:
    """nginx's configuration for app servers on ``backends`` behind 127.0.0.1:``port``, the
    one the README gives (``sticky``: a student's address always reaches the same server,
    ``ip_hash``); the test spreads its tabs, which all come from 127.0.0.1, in turn."""
    servers = "".join(f"        server 127.0.0.1:{p};\n" for p in backends)
    upstream = "    upstream dqfabrik {\n" + ("        ip_hash;\n" if sticky else "") + servers
    upstream += "    }"
    return CONFIG.format(dir=directory, port=port, upstream=upstream)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture
def hall(tmp_path):
    if not Path(NGINX).exists():
        missing = f"{NGINX} not found (apt-get install nginx)"
        if os.environ.get("CI") == "true":
            pytest.fail(f"the reverse-proxy test must run in CI: {missing}")
        pytest.skip(missing)
    servers = [_serve("ur5", max_tabs=10) for _ in range(2)]
    port = _free_port()
    conf = tmp_path / "nginx.conf"
    conf.write_text(hall_config(tmp_path, port, [s.get_port() for s in servers], sticky=False))
    proxy = subprocess.Popen(
        [NGINX, "-p", str(tmp_path), "-c", str(conf), "-e", str(tmp_path / "error.log")],
        stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
    )  # fmt: skip
    try:
        end = time.monotonic() + 30
        while True:  # nginx listens (a bound on a hang, not a speed check)
            try:
                socket.create_connection(("127.0.0.1", port), timeout=1).close()
                break
            except OSError:
                if proxy.poll() is not None or time.monotonic() > end:
                    pytest.fail(f"nginx did not start: {proxy.stderr.read().decode()[-500:]}")
                time.sleep(0.05)
        yield port, servers
    finally:
        proxy.terminate()
        proxy.wait(10)
        for s in servers:
            s.stop()


def test_tabs_through_nginx_are_shared_by_two_servers_and_each_drag_is_shown(hall):
    port, servers = hall
    page = urllib.request.urlopen(f"http://127.0.0.1:{port}/", timeout=30)
    assert page.status == 200 and b"<html" in page.read().lower()

    async def tabs() -> tuple[list[int], list[tuple[float, float]]]:
        clients = [FakeTab(f"ws://127.0.0.1:{port}", PROTOCOL) for _ in range(4)]
        await asyncio.gather(*(c.open() for c in clients))
        served = [len(s.get_clients()) for s in servers]
        out = [await c.drag(3) for c in clients]
        await asyncio.gather(*(c.close() for c in clients))
        return served, out

    served, results = asyncio.run(tabs())
    assert served == [2, 2]  # in turn: each server holds two of the four tabs
    for shown, drawn in results:
        assert math.isfinite(shown) and math.isfinite(drawn)  # its move and its release


def test_the_readme_gives_a_sticky_configuration(tmp_path):
    """The configuration the README shows is this file's, with ip_hash (checked by nginx
    itself when it is installed)."""
    readme = (Path(__file__).resolve().parent.parent / "README.md").read_text()
    text = hall_config(Path("/srv/dqfabrik"), 8000, [8081, 8082])
    assert "ip_hash;" in text
    lines = [
        "upstream dqfabrik {",
        "ip_hash;",
        "server 127.0.0.1:8081;",
        "proxy_set_header Upgrade $http_upgrade;",
        'proxy_set_header Connection "upgrade";',
        "proxy_set_header Host $http_host;",
    ]
    for line in lines:
        assert line in text and line in readme
    if Path(NGINX).exists():
        conf = tmp_path / "nginx.conf"
        conf.write_text(hall_config(tmp_path, _free_port(), [8081, 8082]))
        check = subprocess.run(
            [NGINX, "-t", "-p", str(tmp_path), "-c", str(conf), "-e", str(tmp_path / "e.log")],
            capture_output=True, text=True,
        )  # fmt: skip
        assert check.returncode == 0, check.stderr
