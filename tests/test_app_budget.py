"""A connection's message budget (issue 18: no tab can starve the others): a flood of gizmo
updates is coalesced to the newest pose, other messages are slowed, a connection that stays
over budget is closed with one log line, and a page's own rate never comes near it. Driven
with a clock the test moves, so nothing here depends on the machine's speed."""

from __future__ import annotations

import asyncio
import logging

import pytest
import websockets

from app import guard


class Clock:
    def __init__(self) -> None:
        self.now = 0.0

    def __call__(self) -> float:
        return self.now


def _update(i: int) -> bytes:
    return b"TransformControlsUpdateMessage pose %d" % i


def _feed(messages: list[bytes], clock: Clock, dt: float):
    """A connection's recv that hands out ``messages`` ``dt`` seconds apart."""
    it = iter(messages)

    async def recv():
        clock.now += dt
        try:
            return next(it)
        except StopIteration:
            raise websockets.ConnectionClosedOK(None, None) from None

    return recv


def _sleeper(clock: Clock):
    async def sleep(seconds: float) -> None:
        clock.now += seconds

    return sleep


def _drain(inbox: guard.Inbox) -> list[bytes]:
    out = []

    async def run():
        while True:
            try:
                out.append(await inbox.recv())
            except websockets.ConnectionClosed:
                return

    asyncio.run(run())
    return out


def test_a_page_s_own_rate_passes_untouched():
    """30 messages a second for a minute: every one delivered, in order, none held."""
    clock = Clock()
    sent = [_update(i) for i in range(1800)]
    inbox = guard.Inbox(
        _feed(sent, clock, 1 / 30), guard.MessageBudget(clock=clock), _sleeper(clock)
    )
    assert _drain(inbox) == sent and inbox.held == 0


def test_moves_already_read_off_the_socket_give_way_to_the_newest():
    """A server that fell behind finds several of a tab's moves read at once (here: the feed
    says how many wait): only the newest of a run is handed on, a message of another kind
    (the release) is not passed over, and nothing waits when nothing is queued."""
    clock = Clock()
    sent = [_update(i) for i in range(5)] + [b"TransformControlsDragEndMessage"]
    sent += [_update(9)]
    recv = _feed(sent, clock, 0.0)
    waiting = {0: 5, 1: 4, 2: 3, 3: 2, 4: 1}  # after the n-th read, how many more wait
    reads = [0]

    async def counted():
        raw = await recv()
        reads[0] += 1
        return raw

    def queued() -> int:
        return waiting.get(reads[0] - 1, 0)

    inbox = guard.Inbox(counted, guard.MessageBudget(clock=clock), _sleeper(clock), queued)
    assert _drain(inbox) == [_update(4), b"TransformControlsDragEndMessage", _update(9)]
    assert inbox.superseded == 4 and inbox.held == 0


def test_a_flood_of_updates_is_coalesced_to_the_newest_before_the_release():
    """5,000 updates at once (no time passes) and a drag end: the burst goes through, the rest
    collapse into the newest, which is delivered before the drag end."""
    clock = Clock()
    sent = [_update(i) for i in range(5000)] + [b"TransformControlsDragEndMessage"]
    budget = guard.MessageBudget(rate=200, burst=400, clock=clock)
    inbox = guard.Inbox(_feed(sent, clock, 0.0), budget, _sleeper(clock))
    got = _drain(inbox)
    assert got[:400] == sent[:400]
    assert got[400:] == [sent[4999], sent[5000]]  # the last pose, then the release
    assert inbox.held == 4600


def test_other_messages_are_slowed_not_dropped():
    """A flood of drag starts: none is dropped, and past the burst each waits for the budget."""
    clock = Clock()
    waits: list[float] = []

    async def sleep(seconds: float) -> None:
        waits.append(seconds)
        clock.now += seconds

    sent = [b"TransformControlsDragStartMessage %d" % i for i in range(1000)]
    inbox = guard.Inbox(_feed(sent, clock, 0.0), guard.MessageBudget(clock=clock), sleep)
    assert _drain(inbox) == sent
    assert waits and all(w > 0 for w in waits)
    # The burst at once, then the budget's rate: 600 more messages take 600 / rate seconds.
    assert clock.now == pytest.approx(600 / guard.MESSAGE_RATE, rel=0.01)


def test_a_connection_that_stays_over_budget_is_closed():
    """1,000 messages a second: still over the budget after FLOOD_SECONDS, the inbox gives up
    (the guard closes the connection with one log line); a pause of a second forgives it."""
    clock = Clock()
    sent = [_update(i) for i in range(20_000)]
    inbox = guard.Inbox(
        _feed(sent, clock, 0.001), guard.MessageBudget(clock=clock), _sleeper(clock)
    )

    async def run():
        n = 0
        while True:
            await inbox.recv()
            n += 1

    with pytest.raises(guard.Flooding, match="200 messages a second for 10 s"):
        asyncio.run(run())
    assert clock.now == pytest.approx(guard.FLOOD_SECONDS + 400 / 800, abs=0.1)
    budget = guard.MessageBudget(clock=clock)
    budget.tokens = 0.0
    assert not budget.take()
    clock.now += 1.5
    budget.tokens = 0.0
    budget._last = clock.now
    assert not budget.take() and not budget.flooding()


def test_a_flooding_socket_is_closed_while_another_tab_is_answered(caplog):
    """Through a real server: one socket sends gizmo updates without pause until it is closed,
    with one log line; a tab that connects meanwhile gets the server's first messages before
    the flooder is closed (events in order, no timing)."""
    import msgspec
    import viser
    from viser import _messages

    guard.install()
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    url = f"ws://127.0.0.1:{server.get_port()}"
    protocol = [f"viser-v{viser.__version__}"]
    message = _messages.TransformControlsUpdateMessage("/none", (1.0, 0, 0, 0), (0.0, 0, 0))
    payload = msgspec.msgpack.encode(message.as_serializable_dict())
    events: list[str] = []

    async def both() -> str:
        flooding = asyncio.Event()  # the flood has begun: the other tab connects then

        async def flood() -> str:
            async with websockets.connect(url, subprotocols=protocol) as ws:
                try:
                    while True:
                        await ws.send(payload)
                        flooding.set()
                        await asyncio.sleep(0)  # let the other tab's task run
                except websockets.ConnectionClosed as exc:
                    events.append("flooder closed")
                    return exc.rcvd.reason if exc.rcvd else str(exc)

        async def other_tab() -> None:
            await flooding.wait()
            async with websockets.connect(url, subprotocols=protocol) as ws:
                await ws.recv()
                events.append("other tab answered")

        reason, _ = await asyncio.gather(flood(), other_tab())
        return reason

    try:
        with caplog.at_level(logging.WARNING, logger="app.guard"):
            reason = asyncio.run(asyncio.wait_for(both(), 300))
        assert reason == "message budget exceeded"
        assert events.index("other tab answered") < events.index("flooder closed")
        lines = [r.getMessage() for r in caplog.records if "budget" in r.getMessage()]
        assert len(lines) == 1 and "updates held back" in lines[0], lines
    finally:
        server.stop()
