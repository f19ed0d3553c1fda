"""A guard in front of viser's websocket: a message size limit and an Origin/Host check.

viser 1.1.1 serves its page and its websocket from one ``websockets.asyncio.server.serve(...)``
call inside ``viser.infra._infra`` (with ``max_size=50 MB`` and no Origin check). :func:`install`
gives that module a ``websockets`` of its own whose ``serve`` is wrapped, so every viser server
started afterwards

* refuses incoming messages over :data:`MAX_MESSAGE_BYTES` (websockets reads the frame header,
  closes the connection with code 1009 and never buffers the payload), and closes a connection
  that uploads more than :data:`MAX_UPLOAD_BYTES` through upload buttons (viser keeps every
  part of an upload in memory until it is complete);
* accepts a websocket only when its ``Host`` header names this machine (an IP address,
  ``localhost``, the machine's own host name, or a name given to :func:`install`) and its
  ``Origin``, when there is one, is that same host and port: a page served from anywhere else
  (or a DNS-rebinding name) gets HTTP 403; scripts that send no Origin are accepted;
* logs one line, instead of a traceback, when a client's message cannot be decoded, and closes
  only that connection.

Nothing else in viser changes, and the websockets package itself is not patched: other users of
websockets in the same process are not affected.
"""

from __future__ import annotations

import functools
import ipaddress
import logging
import socket
from collections.abc import Iterable
from http import HTTPStatus
from types import SimpleNamespace
from urllib.parse import urlsplit

import msgspec
import websockets
import websockets.asyncio.server

__all__ = ["MAX_MESSAGE_BYTES", "MAX_UPLOAD_BYTES", "install", "installed", "refusal"]

MAX_MESSAGE_BYTES = 256 * 1024
"""Largest message accepted from a browser (the page's were at most 231 bytes, measured)."""

MAX_UPLOAD_BYTES = 1024 * 1024
"""Most one connection may upload through upload buttons (a saved lesson is a few kB)."""

_log = logging.getLogger(__name__)
_REAL_SERVE = websockets.asyncio.server.serve
_settings = {"max_size": MAX_MESSAGE_BYTES, "max_upload": MAX_UPLOAD_BYTES, "hosts": frozenset()}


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


def _guard_handler(handler):
    """viser's connection handler with the upload budget; a message viser cannot decode ends
    that connection quietly."""

    @functools.wraps(handler)
    async def guarded(connection):
        peer = connection.remote_address[0] if connection.remote_address else "?"
        budget = _UploadBudget(_settings["max_upload"])
        real_recv = connection.recv

        async def recv(*args, **kwargs):
            raw = await real_recv(*args, **kwargs)
            reason = budget.refusal(raw)
            if reason is not None:
                _log.warning(f"closed the websocket from {peer}: {reason}")
                await connection.close(1009, reason[:100])
                return await real_recv(*args, **kwargs)  # raises ConnectionClosed
            return raw

        connection.recv = recv  # viser's consumer reads through it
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
