"""What one drag move sends to the page (issue 18: less work per move): the arm's joint
transforms, the joint bars, the gizmo; never the hidden compare arms, the teach sliders, the
ghosts, the plot or the step text. Counted at viser's outgoing message queue, no timing."""

from __future__ import annotations

import collections

import viser._messages as messages
import viser.infra._infra as infra

from app.latency import _path, drag, grab, release
from tests.helpers import live_session


class _Sent:
    """Every message the server queues, while installed."""

    def __init__(self, monkeypatch) -> None:
        self.log: list = []
        for cls in [c for c in vars(infra).values() if isinstance(c, type)]:
            if "queue_message" in vars(cls):
                monkeypatch.setattr(cls, "queue_message", self._wrap(cls.queue_message))

    def _wrap(self, fn):
        def queue(owner, message):
            self.log.append(message)
            return fn(owner, message)

        return queue


def test_a_drag_move_sends_only_what_changed(monkeypatch):
    sent = _Sent(monkeypatch)
    with live_session("ur5") as s:
        server = s.target
        sliders = {h._impl.uuid for h in s.ui_joints.sliders}
        step_text, plot = s.ui_steps.text._impl.uuid, s.ui_result.plot._impl.uuid
        moves = _path(s.lesson.target, 10, 0.1)
        grab(server)
        s.drain()
        sent.log.clear()
        for wxyz, position in moves:
            drag(server, wxyz, position)
            s.drain()
        per_move = collections.Counter(type(m).__name__ for m in sent.log)
        names = [getattr(m, "name", "") for m in sent.log]
        uuids = {getattr(m, "uuid", None) for m in sent.log}
        assert not any(n.startswith("/compare") for n in names)  # the hidden arms wait
        assert not uuids & sliders and step_text not in uuids and plot not in uuids
        assert not any(isinstance(m, messages.SceneNodeUpdateMessage) for m in sent.log)
        dof = s.robot.chain.dof
        assert len(sent.log) <= len(moves) * (dof + 6), per_move  # joints, bars, gizmo, ...
        sent.log.clear()
        release(server)
        s.drain()
        released = {getattr(m, "uuid", None) for m in sent.log}
        assert sliders <= released  # the sliders catch up with the arm on release


def test_the_panel_follows_a_drag_five_times_a_second(monkeypatch):
    """On the session's clock, moves 50 ms apart: the joint bars and the typed pose fields are
    sent with the first move and then every 0.2 s (moves 1, 5, 9 of 10), not with every move;
    the release sends both with the released pose."""
    import viser

    from app.robot import shipped_specs
    from app.session import PANEL_PERIOD, Session

    now = [0.0]
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    specs = shipped_specs()
    s = Session(server, specs, next(x for x in specs if x.label == "ur5"), threaded=False,
                clock=lambda: now[0])  # fmt: skip
    try:
        assert s.wait_ready()
        sent = _Sent(monkeypatch)
        bars, fields = s.ui_joints.bars._impl.uuid, s.ui_target.position._impl.uuid
        moves = _path(s.lesson.target, 10, 0.1)
        grab(server)
        s.drain()
        shown = []
        for i, (wxyz, position) in enumerate(moves):
            now[0] = 100.0 + i * PANEL_PERIOD / 4
            sent.log.clear()
            drag(server, wxyz, position)
            s.drain()
            uuids = {getattr(m, "uuid", None) for m in sent.log}
            shown.append((bars in uuids, fields in uuids))
        assert shown == [(i % 4 == 0, i % 4 == 0) for i in range(10)]
        sent.log.clear()
        release(server)
        s.drain()
        uuids = {getattr(m, "uuid", None) for m in sent.log}
        assert bars in uuids and fields in uuids
    finally:
        s.close()
        server.stop()
