"""The PyBullet GUI window's keyboard, for the command mode (`rhino-gym teach`).

The GUI is a World opened with gui=True (the status line is drawn in its scene by
World.show_text); this module reads the keys pressed in it, so that nothing above the sim
layer talks to PyBullet.
"""
from __future__ import annotations

import pybullet as p


def keys_pressed(client: int) -> list[str] | None:
    """The keys pressed in the GUI since the last call (characters, in PyBullet's order), or
    None once the window is closed."""
    if not p.isConnected(client):
        return None
    return [chr(code) for code, state in p.getKeyboardEvents(physicsClientId=client).items()
            if state & p.KEY_WAS_TRIGGERED and code < 256]


__all__ = ["keys_pressed"]
