"""Check ``--host`` and ``--port`` before viser binds them (standard library only: fast).

viser 1.1.1 binds in a background thread and, on any ``OSError``, silently tries the next port
(up to 1000 times): an unknown host name or an address of another machine then runs for a long
time with no output, a busy port moves elsewhere, and a port outside 0-65535 leaves the main
thread waiting forever. :func:`check_listen` finds these first, each in well under a second.
"""

from __future__ import annotations

import errno
import socket
import threading

__all__ = ["RESOLVE_SECONDS", "ListenError", "check_listen", "port_number"]

RESOLVE_SECONDS = 0.8
"""How long a host name may take to resolve (no network here: a miss is usually instant)."""


class ListenError(ValueError):
    """The server cannot listen where it was asked to; the message says why."""


def port_number(text: str) -> int:
    """``--port`` as an int in 0-65535 (0: any free port); ``ValueError`` otherwise."""
    try:
        port = int(text)
    except ValueError:
        raise ValueError(f"--port {text!r} is not a whole number") from None
    if not 0 <= port <= 65535:
        raise ValueError(f"--port {port} is outside 0-65535 (0 picks a free port)")
    return port


def _resolve(host: str, port: int) -> list[tuple]:
    """``getaddrinfo`` for a listening socket, given up after :data:`RESOLVE_SECONDS`."""
    out: dict = {}

    def run() -> None:
        try:
            out["infos"] = socket.getaddrinfo(
                host, port, type=socket.SOCK_STREAM, flags=socket.AI_PASSIVE
            )
        except (OSError, UnicodeError) as exc:
            out["error"] = exc

    worker = threading.Thread(target=run, daemon=True)
    worker.start()
    worker.join(RESOLVE_SECONDS)
    if worker.is_alive():
        raise ListenError(f"--host {host!r}: no answer from the name lookup within a second")
    if "error" in out:
        reason = getattr(out["error"], "strerror", None) or str(out["error"])
        raise ListenError(f"--host {host!r} is not a known host name or address ({reason})")
    return out["infos"]


def check_listen(host: str, port: int) -> None:
    """``ListenError`` unless a server can listen on ``host``:``port`` right now.

    Binds (and closes) a socket on every address ``host`` resolves to, as asyncio will.
    ``port`` 0 only checks the host.
    """
    infos = _resolve(host, port)
    if not infos:
        raise ListenError(f"--host {host!r} resolves to no address")
    for family, kind, proto, _, address in infos:
        with socket.socket(family, kind, proto) as sock:
            sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)  # as asyncio does
            if family == socket.AF_INET6:
                sock.setsockopt(socket.IPPROTO_IPV6, socket.IPV6_V6ONLY, 1)
            try:
                sock.bind(address)
            except OSError as exc:
                shown = address[0]
                if exc.errno == errno.EADDRINUSE:
                    raise ListenError(
                        f"port {port} on {shown} is busy (another server?): choose another "
                        "--port, or --port 0 for a free one"
                    ) from None
                if exc.errno == errno.EADDRNOTAVAIL:
                    raise ListenError(
                        f"--host {host!r} ({shown}) is not an address of this machine"
                    ) from None
                if exc.errno == errno.EACCES:
                    raise ListenError(
                        f"port {port} on {shown} needs more privileges: use a port above 1023"
                    ) from None
                raise ListenError(f"cannot listen on {shown} port {port}: {exc}") from None
