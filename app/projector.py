"""Projector mode's keys: step with the keys a presenter's clicker sends.

Projector mode has a window of its own (:func:`app.gui.projector_panel`): the step's caption and
a step bar, at the bottom left of the 3D view, beside the control panel. It stays when the
control panel is collapsed (viser unmounts a collapsed panel's content, so nothing in the
control panel can be pressed then). :data:`SCRIPT`, sent once to each page, presses the step
bar's buttons on Page Down / N (next), Page Up / B (back) and P (play or pause) while the
caption is on the page. The arrow keys are viser's camera keys: they are left alone, and so is
every key typed into a field.
"""

from __future__ import annotations

import json

from .gui import CAPTION_ID, STEP_BAR

__all__ = ["KEYS", "SCRIPT", "install"]

KEYS = {"PageDown": 2, "n": 2, "PageUp": 0, "b": 0, "p": 1}
"""Key (``KeyboardEvent.key``, lower case for letters) -> the step bar's button it presses
(an index into :data:`app.gui.STEP_BAR`)."""

SCRIPT = f"""
(() => {{
  if (window.__dqfabrikProjector) return;
  window.__dqfabrikProjector = true;
  const KEYS = {json.dumps(KEYS)}, BAR = {json.dumps(STEP_BAR)};
  document.addEventListener("keydown", (e) => {{
    if (!document.getElementById({json.dumps(CAPTION_ID)})) return;  // projector mode is off
    if (e.ctrlKey || e.metaKey || e.altKey) return;
    const t = e.target;
    if (t && t.closest &&
        t.closest("input, textarea, select, [contenteditable], [role=slider], [role=combobox]"))
      return;  // typing, or a control that takes these keys itself
    const which = KEYS[e.key.length === 1 ? e.key.toLowerCase() : e.key];
    if (which === undefined) return;
    const button = [...document.querySelectorAll("button")].find(
      (b) => b.textContent.trim() === BAR[which]);
    if (button) {{ button.click(); e.preventDefault(); }}
  }}, true);
}})();
"""


def install(gui) -> None:
    """Send :data:`SCRIPT` to the page(s) of ``gui`` (a ``viser.GuiApi``)."""
    from .fields import send_script

    send_script(gui, SCRIPT)
