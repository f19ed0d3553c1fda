"""The websocket guard, through a live ``python -m app`` and raw websocket clients: oversized
messages refused with the server's memory unchanged, foreign origins refused, same-origin and
Origin-less clients accepted, malformed messages end only their own connection."""

from __future__ import annotations

import re
import socket
import subprocess
import sys
import time
from pathlib import Path

import msgspec
import pytest
import viser
from websockets.exceptions import ConnectionClosed, InvalidStatus
from websockets.sync.client import connect

from app import guard

ROOT = Path(__file__).resolve().parent.parent
SUBPROTOCOLS = [f"viser-v{viser.__version__}"]
START_SECONDS = 120  # hang detectors, not speed tests
MiB = 2**20


class Server:
    """A ``python -m app --port 0`` subprocess: its port, pid and stderr so far."""

    def __init__(self, tmp: Path) -> None:
        self.log = tmp / "server.err"
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "app", "--port", "0"],
            cwd=ROOT,
            stdout=subprocess.PIPE,
            stderr=self.log.open("w"),
            text=True,
        )
        deadline = time.monotonic() + START_SECONDS
        line = ""
        while "dqfabrik app:" not in line:
            line = self.proc.stdout.readline()
            assert line or self.proc.poll() is None, self.stderr()
            assert time.monotonic() < deadline, "the app did not start"
        self.port = int(re.search(r"127\.0\.0\.1:(\d+)", line).group(1))
        self.url = f"ws://127.0.0.1:{self.port}"

    def stderr(self) -> str:
        return self.log.read_text()

    def memory_mib(self) -> tuple[float, float]:
        """(resident, peak resident) memory of the server process, MiB."""
        status = Path(f"/proc/{self.proc.pid}/status").read_text()
        values = dict(re.findall(r"^(VmRSS|VmHWM):\s+(\d+) kB", status, re.M))
        return int(values["VmRSS"]) / 1024, int(values["VmHWM"]) / 1024

    def alive(self) -> bool:
        return self.proc.poll() is None

    def stop(self) -> None:
        self.proc.terminate()
        try:
            self.proc.wait(10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait(10)


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    srv = Server(tmp_path_factory.mktemp("guard"))
    yield srv
    srv.stop()


def opens_a_session(url: str, **kwargs) -> bool:
    """Connect like viser's client and receive the first message of the scene."""
    with connect(url, subprotocols=SUBPROTOCOLS, open_timeout=30, **kwargs) as ws:
        return len(ws.recv(timeout=30)) > 0


def raw_handshake(port: int, host: str, origin: str | None) -> int:
    """The HTTP status of a websocket handshake sent by hand (any Host header we like)."""
    lines = [
        "GET / HTTP/1.1",
        f"Host: {host}",
        "Upgrade: websocket",
        "Connection: Upgrade",
        "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==",
        "Sec-WebSocket-Version: 13",
        f"Sec-WebSocket-Protocol: {SUBPROTOCOLS[0]}",
    ]
    if origin is not None:
        lines.append(f"Origin: {origin}")
    with socket.create_connection(("127.0.0.1", port), timeout=30) as sock:
        sock.sendall(("\r\n".join(lines) + "\r\n\r\n").encode())
        return int(sock.recv(200).split()[1])


def test_scripts_and_same_origin_pages_are_accepted(server):
    """No Origin (a script) and the server's own Origin open a session."""
    assert opens_a_session(server.url)
    assert opens_a_session(server.url, origin=f"http://127.0.0.1:{server.port}")
    assert opens_a_session(
        f"ws://localhost:{server.port}", origin=f"http://localhost:{server.port}"
    )


@pytest.mark.parametrize(
    "origin", ["http://evil.example", "http://127.0.0.1:1", "null", "file://", "ftp://127.0.0.1"]
)
def test_foreign_origin_is_refused(server, origin):
    """A page from any other origin cannot open a session: HTTP 403 before the handshake."""
    with pytest.raises(InvalidStatus) as info:
        opens_a_session(server.url, origin=origin)
    assert info.value.response.status_code == 403
    assert "refused a websocket from 127.0.0.1" in server.stderr()


def test_dns_rebinding_host_is_refused(server):
    """A foreign name that resolves to us (DNS rebinding) is refused even with a matching Origin;
    this machine's names and addresses are fine."""
    port = server.port
    assert raw_handshake(port, f"evil.example:{port}", f"http://evil.example:{port}") == 403
    assert raw_handshake(port, f"evil.example:{port}", None) == 403
    assert raw_handshake(port, f"localhost:{port}", f"http://localhost:{port}") == 101
    assert raw_handshake(port, f"127.0.0.1:{port}", None) == 101


@pytest.mark.parametrize(
    "payload",
    [
        b"\xc1\xff\x00 not msgpack",
        "a text frame",
        msgspec.msgpack.encode({"type": "NoSuchMessage"}),
        msgspec.msgpack.encode([1, 2, 3]),
        msgspec.msgpack.encode({"type": "TransformControlsUpdateMessage", "name": 5}),
    ],
    ids=["garbage", "text", "unknown_type", "not_a_map", "wrong_fields"],
)
def test_malformed_message_ends_only_its_connection(server, payload):
    """The sender is disconnected (or ignored) with one log line; the server keeps serving."""
    with connect(server.url, subprotocols=SUBPROTOCOLS, open_timeout=30) as ws:
        ws.send(payload)
        try:
            while True:
                ws.recv(timeout=3)
        except (ConnectionClosed, TimeoutError):
            pass
    assert server.alive()
    assert opens_a_session(server.url)
    assert "Traceback" not in server.stderr()


class Page:
    """A page without a browser: a raw websocket client of the app (it says where its camera
    is, so that the server counts it as a tab and builds its session) that decodes the
    message windows the server sends it."""

    def __init__(self, url: str) -> None:
        self.ws = connect(url, subprotocols=SUBPROTOCOLS, open_timeout=30, max_size=None)
        camera = {
            "type": "ViewerCameraMessage",
            "wxyz": [1.0, 0.0, 0.0, 0.0],
            "position": [2.0, 2.0, 2.0],
            "fov": 1.0,
            "near": 0.01,
            "far": 100.0,
            "image_height": 480,
            "image_width": 640,
            "look_at": [0.0, 0.0, 0.0],
            "up_direction": [0.0, 0.0, 1.0],
        }
        self.send(camera)

    def send(self, message: dict) -> None:
        self.ws.send(msgspec.msgpack.encode(message))

    def wait_for(self, found, timeout: float = 120.0) -> dict:
        """The first message the server sends for which ``found(message)`` holds."""
        import zstandard

        while True:
            raw = self.ws.recv(timeout=timeout)
            size = int.from_bytes(raw[8:16], "little")
            window = msgspec.msgpack.decode(zstandard.decompress(raw[16 : 16 + size]))
            for message in window["messages"]:
                if found(message):
                    return message

    def close(self) -> None:
        self.ws.close()


def test_bad_panel_values_from_a_page_are_dropped(server):
    """A page's own session: wrong-typed values for its "Max iterations" field and "Method"
    dropdown, sent over the socket, are dropped with one line each in the server's log and no
    traceback, and the page is sent the value in force again; a good value is taken."""
    page = Page(server.url)
    try:
        made = {}

        def widget(m: dict) -> bool:
            label = (m.get("props") or {}).get("label")
            if label in ("Max iterations", "Method"):
                made[label] = m
            return len(made) == 2

        page.wait_for(widget)
        for label, bad in (("Max iterations", "abc"), ("Method", "no such method")):
            uuid, value = made[label]["uuid"], made[label]["value"]
            page.send({"type": "GuiUpdateMessage", "uuid": uuid, "updates": {"value": bad}})
            back = page.wait_for(
                lambda m, uuid=uuid: m["type"] == "GuiUpdateMessage" and m["uuid"] == uuid
            )
            assert back["updates"] == {"value": value}
            assert server.stderr().count(f"{label!r} = {bad!r}") == 1
        uuid = made["Max iterations"]["uuid"]
        page.send({"type": "GuiUpdateMessage", "uuid": uuid, "updates": {"value": 300}})
        page.send({"type": "GuiUpdateMessage", "uuid": uuid, "updates": {"value": None}})
        back = page.wait_for(lambda m: m["type"] == "GuiUpdateMessage" and m["uuid"] == uuid)
        assert back["updates"] == {"value": 300}  # the good value is in force, None dropped
    finally:
        page.close()
    assert "Traceback" not in server.stderr() and server.alive()


def test_oversized_message_is_refused_and_memory_stays_low(server):
    """A gizmo update with 5 million floats (43 MiB) is refused at its header: code 1009, the
    server's peak memory barely moves (without the guard it rose by about 330 MiB), and other
    sessions still open."""
    big = msgspec.msgpack.encode(
        {
            "type": "TransformControlsUpdateMessage",
            "name": "/target",
            "wxyz": [1.0, 0.0, 0.0, 0.0],
            "position": [0.1] * 5_000_000,
        }
    )
    assert len(big) > 40 * MiB
    _, peak_before = server.memory_mib()
    code = None
    with connect(server.url, subprotocols=SUBPROTOCOLS, open_timeout=30) as ws:
        try:
            ws.send(big)
            while True:
                ws.recv(timeout=30)
        except ConnectionClosed as exc:
            code = exc.rcvd.code if exc.rcvd is not None else None
    assert code == 1009  # refused at the header: the peak (a high-water mark) is final
    rss_after, peak_after = server.memory_mib()
    print(f"server memory: peak {peak_before:.0f} -> {peak_after:.0f} MiB, now {rss_after:.0f}")
    assert peak_after - peak_before < 20
    assert server.alive() and opens_a_session(server.url)


def _upload_start(size: int) -> bytes:
    return msgspec.msgpack.encode(
        {
            "type": "FileTransferStartUpload",
            "source_component_uuid": "any",
            "transfer_uuid": "t1",
            "filename": "lesson.json",
            "mime_type": "application/json",
            "part_count": 1 + size // (200 * 1024),
            "size_bytes": size,
        }
    )


def _upload_part(index: int, nbytes: int) -> bytes:
    return msgspec.msgpack.encode(
        {
            "type": "FileTransferPart",
            "source_component_uuid": "any",
            "transfer_uuid": "t1",
            "part_index": index,
            "content": bytes(nbytes),
        }
    )


def _close_code(url: str, messages: list[bytes]) -> int | None:
    with connect(url, subprotocols=SUBPROTOCOLS, open_timeout=30) as ws:
        try:
            for message in messages:
                ws.send(message)
            while True:
                ws.recv(timeout=10)
        except ConnectionClosed as exc:
            return exc.rcvd.code if exc.rcvd is not None else None
        except TimeoutError:
            return None


def test_uploads_over_the_budget_end_the_connection(server):
    """viser keeps upload parts in memory: announcing a 50 MB upload, or sending more than
    1 MiB of parts in messages that are each small enough, closes the connection (1009)."""
    assert _close_code(server.url, [_upload_start(50 * MiB)]) == 1009
    parts = [_upload_part(i, 200 * 1024) for i in range(8)]  # 1.6 MB in 200 kB messages
    assert _close_code(server.url, parts) == 1009
    assert "uploads over the 1024 kB allowed" in server.stderr()
    assert server.alive() and opens_a_session(server.url)


def test_a_large_render_answer_nobody_asked_for_is_refused(server):
    """Only while the server waits for a render of the page may a message be over 256 kB: an
    unasked "render answer" of 300 kB is refused at its header (1009) like any other."""
    fake = msgspec.msgpack.encode(
        {"type": "GetRenderResponseMessage", "payload": bytes(300 * 1024), "render_uuid": "x"}
    )
    assert _close_code(server.url, [fake]) == 1009
    assert server.alive() and opens_a_session(server.url)


def test_a_small_upload_is_not_refused(server):
    """A lesson-sized upload (here to no button, which viser ignores) keeps the connection."""
    assert _close_code(server.url, [_upload_start(5000), _upload_part(0, 5000)]) is None


# --------------------------------------------------------------------------------------
# the header rules themselves
# --------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("headers", "refused"),
    [
        ({"Host": "127.0.0.1:8080"}, False),
        ({"Host": "[::1]:8080", "Origin": "http://[::1]:8080"}, False),
        ({"Host": "192.168.1.7:8080", "Origin": "http://192.168.1.7:8080"}, False),
        ({"Host": "localhost", "Origin": "http://localhost:80"}, False),
        ({"Host": "localhost:443", "Origin": "https://localhost"}, False),
        ({"Host": "LOCALHOST:8080", "Origin": "http://localhost:8080"}, False),
        ({"Host": "127.0.0.1:8080", "Origin": "http://127.0.0.1:8081"}, True),
        ({"Host": "127.0.0.1:8080", "Origin": "https://127.0.0.1:8080/x"}, True),
        ({"Host": "127.0.0.1:8080", "Origin": "chrome-extension://abc"}, True),
        ({"Host": f"{socket.gethostname()}.local:8080"}, False),
        ({"Host": "evil.example:8080"}, True),
        ({"Host": "127.0.0.1:notaport"}, True),
        ({}, True),
    ],
)
def test_refusal_rules(headers, refused):
    """Host must be this machine (address, localhost, own name); Origin, if any, that host."""
    assert (guard.refusal(headers) is not None) == refused, guard.refusal(headers)


def test_allowed_host_names():
    """A name given to install() (--allow-host) is accepted as this machine's."""
    headers = {"Host": "robots.example.org", "Origin": "https://robots.example.org"}
    assert guard.refusal(headers) is not None
    assert guard.refusal(headers, hosts=["robots.example.org"]) is None


def test_guard_is_installed_for_the_app():
    """Importing the app guards every viser server it starts."""
    import app.__main__  # noqa: F401

    assert guard.installed()
