"""What VPick watches of its named block between looks: lifted in the fingers, how high, and a
drop, by VPick's rules (the checker's "picked up and carried", projects/vpick/README.md).

The block is lifted when both fingers touch it with its bottom more than
LIFTED cm above the table; it is dropped when, after a hold, it is DROP_PERIODS
looks in a row with no finger on it and its bottom still more than LIFTED cm
up: free in the air. (Pick's drop test is another,
rhino_gym.envs.pick.watch.ReleaseWatch: a carried block let go that falls
more than 0.5 cm before it comes to rest.)
"""
from __future__ import annotations

from dataclasses import dataclass

LIFTED = 1.0  # cm of the block's bottom above the table, held: it was picked up
DROP_PERIODS = 2  # observations running with the block free and in the air: a drop


@dataclass
class InAirDropWatch:
    """The named block's pick so far: whether and how high it was lifted, and its first drop."""

    lifted: bool = False
    max_lift: float = 0.0  # cm of the block's bottom above the table while held
    dropped_at: tuple[float, float] | None = None  # (sim s, cm up) of the first drop
    held: bool = False
    free_in_air: int = 0  # looks in a row with no finger on it, up in the air, after a hold

    def look(self, now: float, bottom: float, left: bool, right: bool) -> None:
        """Take one look: the sim time, the block's bottom above the table (cm) and whether
        each finger touches it."""
        if left and right:
            self.held, self.free_in_air = True, 0
            if bottom > LIFTED:
                self.lifted = True
                self.max_lift = max(self.max_lift, bottom)
        elif self.held and not (left or right) and bottom > LIFTED:
            self.free_in_air += 1
            if self.free_in_air >= DROP_PERIODS and self.dropped_at is None:
                self.dropped_at = (now, bottom)
        else:
            self.free_in_air = 0
            if not (left or right):
                self.held = False
