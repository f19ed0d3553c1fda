"""A guard in front of viser's websocket: a message size limit and an Origin/Host check.

viser 1.1.1 serves its page and its websocket from one ``websockets.asyncio.server.serve(...)``
call inside ``viser.infra._infra`` (with ``max_size=50 MB`` and no Origin check). :func:`install`
gives that module a ``websockets`` of its own whose ``serve`` is wrapped, so every viser server
started afterwards

* refuses incoming messages over :data:`MAX_MESSAGE_BYTES` (websockets reads the frame header,
  closes the connection with code 1009 and never buffers the payload; while a render the server
  asked the page for is pending, its answer may be up to :data:`MAX_RENDER_BYTES`), and closes
  a connection that uploads more than :data:`MAX_UPLOAD_BYTES` through upload buttons (viser
  keeps every part of an upload in memory until it is complete);
* accepts a websocket only when its ``Host`` header names this machine (an IP address,
  ``localhost``, the machine's own host name, or a name given to :func:`install`) and its
  ``Origin``, when there is one, is that same host and port: a page served from anywhere else
  (or a DNS-rebinding name) gets HTTP 403; scripts that send no Origin are accepted;
* logs one line, instead of a traceback, when a client's message cannot be decoded, and closes
  only that connection;
* gives each connection a message budget (:class:`MessageBudget`: :data:`MESSAGE_RATE` a second
  on average, bursts of :data:`MESSAGE_BURST`): beyond it a gizmo or camera update is held back
  and replaced by the next one (only the newest pose matters; it is delivered when the budget
  allows, and always before the next message of another kind, so a release solves the last
  pose), other messages are read more slowly, and a connection that stays over its budget for
  :data:`FLOOD_SECONDS` is closed with one log line. A page sends at most 20 gizmo updates a
  second (one per 50 ms) and a few camera and panel messages: it never comes near the budget.

Nothing else in viser changes, and the websockets package itself is not patched: other users of
websockets in the same process are not affected.

Panel values (:func:`check_panel`): viser hands a widget's new value from the socket to the
widget, cast to the widget's type (``int("abc")`` raises in its message handler, ``bool("abc")``
ticks a checkbox, a dropdown takes any string), and then to the app's callbacks. A session puts
one check in front of that handler for its panel: each value is checked against what the
widget declares (its type, its options, its min and max, whether it is enabled), like a gizmo
pose is checked before use, and a value the page could not have sent is dropped with one log
line, while the page is sent the value in force again. The app's callbacks only ever see
values of the widget's own type and range.
"""

from __future__ import annotations

import asyncio
import functools
import ipaddress
import logging
import math
import socket
import time
from collections.abc import Callable, Iterable
from http import HTTPStatus
from types import SimpleNamespace
from urllib.parse import urlsplit

import msgspec
import websockets
import websockets.asyncio.server

__all__ = [
    "MAX_MESSAGE_BYTES",
    "MAX_PANEL_NUMBER",
    "MAX_UPLOAD_BYTES",
    "check_panel",
    "install",
    "installed",
    "panel_refusal",
    "refusal",
]

MAX_MESSAGE_BYTES = 256 * 1024
"""Largest message accepted from a browser (the page's were at most 231 bytes, measured)."""

MAX_RENDER_BYTES = 16 * 1024 * 1024
"""Largest answer to a render the server asked the page for (a PNG of its canvas: about 1 MB
at 1280x720): allowed on a connection only while such a request is pending there."""

MAX_UPLOAD_BYTES = 1024 * 1024
"""Most one connection may upload through upload buttons (a saved lesson is a few kB)."""

MESSAGE_RATE = 200.0
"""Messages a second one connection may send on average (a page sends about 30 while dragging)."""
MESSAGE_BURST = 400
"""Messages one connection may send at once before its budget holds it back."""
FLOOD_SECONDS = 10.0
"""A connection over its budget this long without a pause of a second is closed."""
COALESCED = (b"TransformControlsUpdateMessage", b"ViewerCameraMessage")
"""Messages of which only the newest matters: held back, and replaced, beyond the budget."""

MAX_PANEL_NUMBER = 1e15
"""Largest magnitude of a number from the panel: no field comes near it (the largest is 50,000
targets), and a page's number field cannot even hold whole numbers beyond 2**53 (9e15)."""

MAX_PANEL_TEXT = 10_000
"""Longest text a text field may send (the panel has none; a guard for later ones)."""

_log = logging.getLogger(__name__)
_REAL_SERVE = websockets.asyncio.server.serve
_settings = {"max_size": MAX_MESSAGE_BYTES, "max_upload": MAX_UPLOAD_BYTES, "hosts": frozenset(),
             "rate": MESSAGE_RATE, "burst": MESSAGE_BURST,
             "max_render": MAX_RENDER_BYTES}  # fmt: skip


def _own_names() -> frozenset[str]:
    names = {"localhost"}
    try:
        host = socket.gethostname().lower()
        names.update({host, f"{host}.local"})  # .local: the name mDNS gives it on a LAN
    except OSError:
        pass
    return frozenset(names)


_OWN_NAMES = _own_names()


def _host_port(netloc: str, default_port: int | None) -> tuple[str, int | None] | None:
    """``(hostname, port)`` of a ``host[:port]`` string, lower case; None if malformed."""
    try:
        parts = urlsplit("//" + netloc)
        return (parts.hostname or "", parts.port if parts.port is not None else default_port)
    except ValueError:
        return None


def _is_own_host(name: str, extra: Iterable[str]) -> bool:
    try:
        ipaddress.ip_address(name)
        return True
    except ValueError:
        return name in _OWN_NAMES or name in extra


def refusal(headers: object, hosts: Iterable[str] = ()) -> str | None:
    """Why a websocket handshake with these request ``headers`` is refused (None: accepted)."""
    host_header = headers.get("Host")
    if not host_header:
        return "no Host header"
    host = _host_port(host_header.strip(), None)
    if host is None or not host[0]:
        return f"malformed Host {host_header!r}"
    extra = {h.lower() for h in hosts}
    if not _is_own_host(host[0], extra):
        return f"Host {host_header!r} is not this machine"
    origin = headers.get("Origin")
    if origin is None:
        return None  # a script, not a browser page
    try:
        parts = urlsplit(origin.strip())
        scheme = parts.scheme
        origin_port = parts.port
    except ValueError:
        return f"malformed Origin {origin!r}"
    if scheme not in ("http", "https") or not parts.hostname or parts.path or parts.query:
        return f"Origin {origin!r} is not a web page of this server"
    default = 443 if scheme == "https" else 80
    theirs = (parts.hostname, origin_port if origin_port is not None else default)
    ours = (host[0], host[1] if host[1] is not None else default)
    if theirs != ours:
        return f"Origin {origin!r} is not this server ({host_header})"
    return None


def _guard_request(viser_process_request):
    """viser's ``process_request`` with the Origin/Host check in front of websocket upgrades."""

    def process_request(connection, request):
        if "websocket" in " ".join(request.headers.get_all("Upgrade")).lower():
            try:
                reason = refusal(request.headers, _settings["hosts"])
            except Exception as exc:  # e.g. two Host headers: refuse, do not guess
                reason = f"malformed headers ({type(exc).__name__})"
            if reason is not None:
                peer = connection.remote_address[0] if connection.remote_address else "?"
                _log.warning(f"refused a websocket from {peer}: {reason}")
                return connection.respond(HTTPStatus.FORBIDDEN, f"refused: {reason}\n")
        if viser_process_request is None:
            return None
        return viser_process_request(connection, request)

    return process_request


class _UploadBudget:
    """Bytes a connection has sent through viser's upload buttons: viser buffers every part of
    an upload in memory until it is complete, so without a budget many small messages add up."""

    def __init__(self, limit: int) -> None:
        self.limit = limit
        self.used = 0

    def refusal(self, raw: object) -> str | None:
        """Why this incoming message ends the connection (None: it does not)."""
        if not isinstance(raw, bytes) or b"FileTransfer" not in raw:
            return None  # the cheap test: every upload message names its type
        try:
            message = msgspec.msgpack.decode(raw)
        except msgspec.DecodeError:
            return None  # viser's consumer refuses it
        if not isinstance(message, dict):
            return None
        kind = message.get("type")
        if kind == "FileTransferStartUpload":
            size = message.get("size_bytes")
            if not isinstance(size, int) or not 0 <= size <= self.limit - self.used:
                return f"an upload of {size} bytes is over the {self.limit >> 10} kB allowed"
        elif kind == "FileTransferPart":
            content = message.get("content")
            self.used += len(content) if isinstance(content, (bytes, bytearray, str)) else 0
            if self.used > self.limit:
                return f"uploads over the {self.limit >> 10} kB allowed"
        return None


class MessageBudget:
    """A connection's message budget: a token bucket of ``rate`` a second holding up to
    ``burst``, and how long the connection has been over it (``clock``: seconds)."""

    def __init__(
        self,
        rate: float = MESSAGE_RATE,
        burst: int = MESSAGE_BURST,
        flood_seconds: float = FLOOD_SECONDS,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        self.rate, self.burst, self.flood_seconds, self.clock = rate, burst, flood_seconds, clock
        self.tokens = float(burst)
        self._last = clock()
        self._over_since: float | None = None
        self._over_last = -math.inf

    def _refill(self) -> float:
        now = self.clock()
        self.tokens = min(float(self.burst), self.tokens + (now - self._last) * self.rate)
        self._last = now
        return now

    def take(self) -> bool:
        """Spend one message of the budget; ``False`` (and the connection is over its budget
        now) when there is none left."""
        now = self._refill()
        if self.tokens >= 1.0:
            self.tokens -= 1.0
            return True
        if now - self._over_last > 1.0:  # a pause of a second ends a flood
            self._over_since = now
        self._over_last = now
        return False

    def delay(self) -> float:
        """Seconds until the budget has a message to spend."""
        self._refill()
        return max(0.0, (1.0 - self.tokens) / self.rate)

    def flooding(self) -> bool:
        """Over the budget for :attr:`flood_seconds`, with no pause of a second."""
        now = self.clock()
        return (
            self._over_since is not None
            and now - self._over_last <= 1.0
            and now - self._over_since >= self.flood_seconds
        )


class Inbox:
    """A connection's incoming messages through its :class:`MessageBudget` (see the module):
    :meth:`recv` returns the next message to hand to viser, or raises :class:`Flooding`."""

    def __init__(self, recv, budget: MessageBudget, sleep=asyncio.sleep, queued=lambda: 0) -> None:
        self._recv, self.budget, self._sleep, self._queued = recv, budget, sleep, queued
        self._held: dict[bytes, bytes] = {}  # the newest held-back update of each kind
        self._next: object = None  # a message read while updates were held back
        self.held = 0  # updates held back (each delivered later or replaced), in all
        self.superseded = 0  # updates dropped for a newer one already read off the socket

    async def recv(self) -> object:
        while True:
            if self._next is not None:
                raw, self._next = self._next, None
            elif self._held:
                try:
                    wait = self.budget.delay()
                    raw = await asyncio.wait_for(self._recv(), wait) if wait > 0 else None
                except TimeoutError:
                    raw = None
                if raw is None:  # the budget allows one: the oldest kind's newest update
                    if self.budget.take():
                        return self._held.pop(next(iter(self._held)))
                    continue
            else:
                raw = await self._recv()
            if self.budget.flooding():
                raise Flooding(self.budget, self.held)
            kind = _coalesced_kind(raw)
            if kind is not None:
                self._held.pop(kind, None)  # superseded by this one
                if self.budget.take():
                    raw = await self._newest(raw, kind)
                    if raw is not None:
                        return raw
                    continue
                self._held[kind] = raw  # the newest wins
                self.held += 1
                continue
            if self._held:  # held updates go first, in order, so a release sees the last pose
                self._next = raw
                kind0 = next(iter(self._held))
                self.budget.take()
                return self._held.pop(kind0)
            while not self.budget.take():  # another kind of message: read more slowly
                await self._sleep(max(self.budget.delay(), 1e-3 / self.budget.rate))
            return raw

    async def _newest(self, raw: object, kind: bytes) -> object:
        """``raw``, or a newer update of its ``kind`` that has already arrived (a server that
        fell behind finds several of a tab's moves read off its socket at once: only the
        newest is handed on). Each one read spends the budget; one over it is held back (then
        ``None``); a message of another kind ends the search and is handed on next."""
        while self._next is None and self._queued() > 0:
            nxt = await self._recv()
            if _coalesced_kind(nxt) != kind:
                self._next = nxt
                break
            self.superseded += 1
            if not self.budget.take():
                self._held[kind] = nxt
                self.held += 1
                return None
            raw = nxt
        return raw


class Flooding(Exception):
    """A connection stayed over its message budget."""

    def __init__(self, budget: MessageBudget, held: int) -> None:
        super().__init__(
            f"over its budget of {budget.rate:g} messages a second for "
            f"{budget.flood_seconds:g} s ({held} updates held back)"
        )


def _queued(connection) -> int:
    """Frames the websocket has read off the socket and not yet handed on (0 if this
    websockets version keeps them elsewhere: then nothing is looked ahead at)."""
    try:
        return len(connection.recv_messages.frames)
    except (AttributeError, TypeError):
        return 0


def _coalesced_kind(raw: object) -> bytes | None:
    if isinstance(raw, bytes):
        for kind in COALESCED:
            if kind in raw:
                return kind
    return None


def _guard_handler(handler):
    """viser's connection handler with the upload budget; a message viser cannot decode ends
    that connection quietly."""

    @functools.wraps(handler)
    async def guarded(connection):
        peer = connection.remote_address[0] if connection.remote_address else "?"
        budget = _UploadBudget(_settings["max_upload"])
        real_recv, real_send = connection.recv, connection.send
        inbox = Inbox(
            real_recv,
            MessageBudget(_settings["rate"], _settings["burst"]),
            queued=functools.partial(_queued, connection),
        )
        renders = [0]  # render requests sent to this page and not yet answered

        async def send(message, *args, **kwargs):
            # viser's get_render asks the page for a picture of its canvas: only then may a
            # message larger than max_size (the picture) come back on this connection.
            if isinstance(message, bytes | bytearray) and b"GetRenderRequestMessage" in message:
                renders[0] += 1
                connection.protocol.max_message_size = _settings["max_render"]
            return await real_send(message, *args, **kwargs)

        closing = [False]

        async def recv(*args, **kwargs):
            while closing[0]:  # what was in flight when the flood was closed: not handed on
                await real_recv(*args, **kwargs)  # raises ConnectionClosed once it is closed
            try:
                raw = await inbox.recv()
            except Flooding as exc:
                closing[0] = True
                _log.warning(f"closed the websocket from {peer}: {exc}")
                await connection.close(1008, "message budget exceeded")
                while True:
                    await real_recv(*args, **kwargs)
            reason = None
            if renders[0] and isinstance(raw, bytes) and b"GetRenderResponseMessage" in raw:
                renders[0] -= 1
                if not renders[0]:
                    connection.protocol.max_message_size = _settings["max_size"]
            elif isinstance(raw, bytes | str) and len(raw) > _settings["max_size"]:
                reason = f"a message of {len(raw)} bytes that answers no render request"
            reason = reason or budget.refusal(raw)
            if reason is not None:
                _log.warning(f"closed the websocket from {peer}: {reason}")
                await connection.close(1009, reason[:100])
                return await real_recv(*args, **kwargs)  # raises ConnectionClosed
            return raw

        connection.recv = recv  # viser's consumer reads through it
        connection.send = send  # and viser's producer writes through this
        try:
            await handler(connection)
        except Exception as exc:  # viser's consumer raised on a message it could not decode
            detail = f": {str(exc)[:120]}" if str(exc) else ""
            _log.warning(
                f"closed the websocket from {peer}: bad message ({type(exc).__name__}{detail})"
            )

    return guarded


def _serve(handler, *args, **kwargs):
    """``websockets.asyncio.server.serve`` with the guard's limits (for viser only)."""
    kwargs["max_size"] = _settings["max_size"]
    kwargs["process_request"] = _guard_request(kwargs.get("process_request"))
    return _REAL_SERVE(_guard_handler(handler), *args, **kwargs)


def _namespace(real: object, **override: object) -> SimpleNamespace:
    """A stand-in for a module: ``override`` first, everything else from ``real``."""

    class Delegate(SimpleNamespace):
        def __getattr__(self, name: str) -> object:
            return getattr(real, name)

    return Delegate(**override)


def install(max_message_bytes: int = MAX_MESSAGE_BYTES, hosts: Iterable[str] = ()) -> None:
    """Guard every viser server started from now on (idempotent; the last settings win).

    ``hosts``: extra host names this server is reached by (e.g. behind a reverse proxy).
    ``RuntimeError`` if viser no longer serves through ``websockets.asyncio.server.serve``
    (a viser upgrade that needs this module updated).
    """
    from viser.infra import _infra

    _settings["max_size"] = int(max_message_bytes)
    _settings["hosts"] = frozenset(h.lower() for h in hosts)
    if installed():
        return
    if getattr(_infra, "websockets", None) is not websockets:
        raise RuntimeError("viser.infra._infra no longer uses websockets: app/guard.py needs work")
    server = _namespace(websockets.asyncio.server, serve=_serve)
    _infra.websockets = _namespace(
        websockets, asyncio=_namespace(websockets.asyncio, server=server)
    )


def installed() -> bool:
    """Whether viser's websocket server is guarded."""
    from viser.infra import _infra

    module = getattr(_infra, "websockets", None)
    return (
        getattr(getattr(getattr(module, "asyncio", None), "server", None), "serve", None) is _serve
    )


# --------------------------------------------------------------------------------------
# panel values
# --------------------------------------------------------------------------------------


def _number_refusal(value: object, lo: object, hi: object, whole: bool) -> str | None:
    """Why ``value`` is no number for a field with the bounds ``lo``, ``hi`` (None: none)."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        return "not a number"
    if not math.isfinite(value):
        return "not a finite number"
    if abs(value) > MAX_PANEL_NUMBER:
        return f"larger than {MAX_PANEL_NUMBER:g}"
    if lo is not None and value < lo:
        return f"below the field's minimum {lo:g}"
    if hi is not None and value > hi:
        return f"above the field's maximum {hi:g}"
    if whole and value != int(value):
        return "not a whole number"
    return None


def _numbers_refusal(value: object, current: tuple, lo: object, hi: object) -> str | None:
    n = len(current)
    if not isinstance(value, list | tuple) or len(value) != n:
        return f"not {n} numbers"
    los = lo if isinstance(lo, tuple) else (lo,) * n
    his = hi if isinstance(hi, tuple) else (hi,) * n
    for v, c, a, b in zip(value, current, los, his):
        reason = _number_refusal(v, a, b, whole=isinstance(c, int))
        if reason is not None:
            return reason
    return None


def panel_refusal(handle: object, updates: object) -> str | None:
    """Why the update ``updates`` (a ``GuiUpdateMessage``'s dict) of the viser widget ``handle``
    cannot come from the page (None: it can), by what the widget declares. The page only sends
    ``{"value": v}``, for an enabled and visible widget, with ``v``: ``True`` for a button, one
    of the options for a dropdown or a button group, a bool for a checkbox, a finite number
    within the declared min and max (whole when the widget holds an int) for a number field or
    a slider, as many such numbers for a vector, text for a text field; other widgets (progress
    bars, upload buttons) take no value from the page."""
    import viser

    if not isinstance(updates, dict) or set(updates) != {"value"}:
        return "the page only ever sends a value"
    if getattr(handle, "disabled", False) or not getattr(handle, "visible", True):
        return "the field is disabled or hidden"
    value = updates["value"]
    current = handle._impl.value  # type: ignore[attr-defined]
    lo, hi = getattr(handle, "min", None), getattr(handle, "max", None)
    if isinstance(handle, viser.GuiButtonHandle):
        return None if value is True else "a button sends true"
    if isinstance(handle, viser.GuiDropdownHandle | viser.GuiButtonGroupHandle):
        ok = isinstance(value, str) and value in handle.options
        return None if ok else "not one of its options"
    if isinstance(handle, viser.GuiCheckboxHandle):
        return None if isinstance(value, bool) else "not on or off"
    if isinstance(handle, viser.GuiNumberHandle | viser.GuiSliderHandle):
        return _number_refusal(value, lo, hi, whole=isinstance(current, int))
    if isinstance(handle, viser.GuiVector2Handle | viser.GuiVector3Handle):
        return _numbers_refusal(value, current, lo, hi)
    if isinstance(handle, viser.GuiMultiSliderHandle):
        return _numbers_refusal(value, tuple(current), lo, hi)
    if isinstance(handle, viser.GuiRgbHandle | viser.GuiRgbaHandle):
        return _numbers_refusal(value, tuple(current), 0, 255)
    if isinstance(handle, viser.GuiTextHandle):
        if not isinstance(value, str):
            return "not text"
        return None if len(value) <= MAX_PANEL_TEXT else "longer than a field's text"
    return "this kind of widget takes no value from the page"


def _shown(value: object) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def check_panel(gui: object) -> None:
    """Check every value the socket brings for the widgets of ``gui`` (a ``viser.GuiApi``: the
    server's, or one client's) before viser casts it and the app's callbacks see it; see
    :func:`panel_refusal`. A refused value is dropped with one log line and the page is sent
    the value in force again. Idempotent; widgets added later are checked too.

    ``RuntimeError`` if viser no longer handles ``GuiUpdateMessage`` as this expects (a viser
    upgrade that needs this module updated).
    """
    from viser import _messages

    if getattr(gui, "_dqfabrik_checked", False):
        return
    interface = gui._websock_interface  # type: ignore[attr-defined]
    handlers = interface._incoming_handlers.get(_messages.GuiUpdateMessage, [])
    original = gui._handle_gui_updates  # type: ignore[attr-defined]
    if original not in handlers:
        raise RuntimeError("viser no longer handles GuiUpdateMessage here: app/guard.py needs work")

    async def checked(client_id: int, message: _messages.GuiUpdateMessage) -> None:
        handle = gui._gui_input_handle_from_uuid.get(message.uuid)  # type: ignore[attr-defined]
        if handle is not None and not handle._impl.removed:
            try:
                reason = panel_refusal(handle, message.updates)
            except Exception as exc:  # a check that fails refuses; it never lets a value in
                reason = f"the check failed ({type(exc).__name__})"
            if reason is not None:
                updates = message.updates
                sent = updates.get("value", updates) if isinstance(updates, dict) else updates
                _log.warning(
                    f"dropped a panel value from client {client_id}: "
                    f"{getattr(handle, 'label', '?')!r} = {_shown(sent)}: {reason}"
                )
                if not handle._impl.is_button:  # the page shows the value in force again
                    interface.queue_message(
                        _messages.GuiUpdateMessage(message.uuid, {"value": handle._impl.value})
                    )
                return
        await original(client_id, message)

    handlers[handlers.index(original)] = checked
    gui._dqfabrik_checked = True  # type: ignore[attr-defined]
