"""The nine motor programs of docs/SPEC.md section 3, one module each, registered by name.

`PROGRAMS[name](trial) -> Outcome` runs the motion on a settled scene and measures the
outcome from the physics. A tenth action adds one module, one line here, one schema in
`meansend.config.action` and one `conf/action/<name>.yaml`.
"""

from __future__ import annotations

from collections.abc import Callable

from meansend.actions import lift, pour, pull, push, put, rake_pull, rake_push, take, unobstruct
from meansend.actions.program import Outcome, Trial

PROGRAMS: dict[str, Callable[[Trial], Outcome]] = {
    "pull": pull.run,
    "push": push.run,
    "lift": lift.run,
    "pour": pour.run,
    "take": take.run,
    "put": put.run,
    "unobstruct": unobstruct.run,
    "rake-pull": rake_pull.run,
    "rake-push": rake_push.run,
}

__all__ = ["PROGRAMS", "Outcome", "Trial"]
