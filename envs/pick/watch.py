"""What Pick watches between looks: blocks let go and how far they fell, and new collisions.

The rules are Pick's (a grader's, docs/pick.md): a block is carried once it
is held between both fingers and lifted LIFTED cm from where the hold began;
it is let go after RELEASE_OBSERVATIONS looks in a row with no finger on it;
it is dropped if, from its height at the last look a finger touched it, it
fell more than DROP_FALL cm before it came to rest. (VPick's drop test is
another: its named block free in the air above the table.)
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

LIFTED = 1.0  # cm a held block must rise before letting go of it can be a drop
DROP_FALL = 0.5  # cm a released block may fall before it comes to rest
RELEASE_OBSERVATIONS = 2  # looks in a row with no finger on a carried block: let go
REST_SPEED = 0.5  # cm/s: slower than this, a block is at rest
REST_OBSERVATIONS = 3  # looks in a row at rest: a falling block has come to rest
APART = 0.25  # s a contact pair must be apart before touching again is another collision


@dataclass
class ReleaseWatch:
    """One block between looks: held, carried, let go, falling, and the fall once at rest."""

    held: bool = False
    carried: bool = False  # held and lifted LIFTED cm since the hold began
    hold_z: float = 0.0  # cm, the block's centre when the hold began
    untouched: int = 0  # looks in a row with no finger on it since it was carried
    falling: bool = False
    release_time: float = 0.0
    release_z: float = 0.0  # cm, its centre at the last look a finger was on it
    touched_z: float = 0.0  # cm, its centre at the latest look with a finger on it
    still: int = 0  # looks in a row at rest while falling

    def look(self, z: float, fingers: int, speed: float, now: float) -> float | None:
        """Take one look (the centre's height in cm, how many fingers touch, its speed in
        cm/s, the sim time): the fall in cm when a carried block let go has come to rest
        having fallen more than DROP_FALL, else None."""
        if fingers:
            self.touched_z = z  # a drop is measured from here, not from a later look
        if fingers == 2:
            if not self.held:
                self.held, self.hold_z = True, z
            self.carried = self.carried or z - self.hold_z >= LIFTED
            self.untouched, self.falling = 0, False
            return None
        if fingers:
            self.untouched = 0
            return None
        self.held = False
        if self.carried:
            self.untouched += 1
            if self.untouched >= RELEASE_OBSERVATIONS:
                self.carried, self.falling = False, True
                self.release_time, self.release_z, self.still = now, self.touched_z, 0
        elif self.falling:
            self.still = self.still + 1 if speed < REST_SPEED else 0
            if self.still >= REST_OBSERVATIONS:
                self.falling = False
                fall = self.release_z - z
                if fall > DROP_FALL:
                    return fall
        return None


@dataclass
class Watch:
    """Drops and collisions so far, as (sim time, description)."""

    drops: list[tuple[float, str]] = field(default_factory=list)
    collisions: list[tuple[float, str]] = field(default_factory=list)
    last_touch: dict[tuple[str, str], float] = field(default_factory=dict)  # pair -> last seen

    def touching(self, now: float, pairs: set[tuple[str, str]]) -> None:
        """The (thing, arm part) pairs touching now: each one apart for APART s or more
        before is a new collision, not a flicker of the same one."""
        for thing, part in sorted(pairs):
            if now - self.last_touch.get((thing, part), -math.inf) > APART:
                self.collisions.append((now, f"the arm's {part} hit {thing} at t = {now:.2f} s"))
            self.last_touch[(thing, part)] = now
