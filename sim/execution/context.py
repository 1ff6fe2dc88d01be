"""The execution context of a timed plan: the executor asked for, injected delays, seed, robot radius;
and switching off work nobody needs at scale (sensors nobody reads, the dynamics of robots that are done)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from epso.errors import ParameterError


@dataclass(frozen=True)
class Delays:
    """Injected stalls: at each action, with probability ``p``, the robot stalls ``seconds``."""

    p: float = 0.0
    seconds: float = 0.0

    @property
    def active(self) -> bool:
        return self.p > 0 and self.seconds > 0

    def draw(self, counts: list[int], seed: int) -> list[np.ndarray]:
        """Per robot, the stall (s) before each of its ``counts[i]`` actions (0: none); seeded."""
        rng = np.random.default_rng([int(seed), 25])
        out = []
        for n in counts:
            hit = rng.random(n) < self.p if self.active else np.zeros(n, bool)
            hit[:1] = False  # point 0 is the start, not an action
            out.append(np.where(hit, float(self.seconds), 0.0))
        return out


def parse_delays(text: str | None) -> Delays:
    """``P,S`` (probability 0..1, seconds >= 0) as Delays; ParameterError naming --delays otherwise."""
    if text is None or text == "":
        return Delays()
    try:
        p, s = (float(v) for v in str(text).split(","))
    except ValueError:
        raise ParameterError(f"--delays: expected P,S (a probability and seconds, e.g. 0.05,3) (got {text!r})"
                             ) from None
    if not (0.0 <= p <= 1.0) or not (0.0 <= s <= 600.0):
        raise ParameterError(f"--delays: P must be 0..1 and S 0..600 s (got {text!r})")
    return Delays(p, s)


@dataclass(frozen=True)
class ExecutionContext:
    """What an executor needs beyond the tracks: the mode, delays, seed and robot radius."""

    mode: str = "adg"
    delays: Delays = Delays()
    seed: int = 0
    robot_radius: float = 0.35


def skip_rangefinders(model: object) -> None:
    """Stop MuJoCo computing sensors (the rangefinders) for a run nobody reads them in: ADG execution
    without avoidance or observer. At 500 robots (7500 rays) a 4 ms step costs 163 ms with them and
    2.8 ms without; the dynamics do not change (sensors only read the state)."""
    import mujoco

    model.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_SENSOR)  # type: ignore[attr-defined]


class FinishedSleep:
    """Lets robots that have finished their ADG plan sleep in MuJoCo (mjENBL_SLEEP): once a robot is home
    and still, MuJoCo stops integrating it, colliding it with the floor and solving its contacts, so a
    step costs what the robots still moving cost (500 robots all asleep: 0.13 ms a step, 2.8 ms awake).
    An awake robot touching a sleeper wakes it (MuJoCo's islands); a robot whose flag drops is woken.
    Call it each tick with the tracker's arrived flags (R,). Actuated trees never sleep by MuJoCo's own
    rule, so the others are untouched."""

    def __init__(self, model: object, robot_bodies: np.ndarray) -> None:
        import mujoco

        self.model = model
        self.tree = np.asarray(model.body_treeid[np.asarray(robot_bodies)], dtype=np.int64)  # type: ignore[attr-defined]
        self.awake_policy = model.tree_sleep_policy[self.tree].copy()  # type: ignore[attr-defined]
        self.allowed = int(mujoco.mjtSleepPolicy.mjSLEEP_ALLOWED)
        self.done = np.zeros(len(self.tree), dtype=bool)
        model.opt.enableflags |= int(mujoco.mjtEnableBit.mjENBL_SLEEP)  # type: ignore[attr-defined]

    def __call__(self, arrived: np.ndarray) -> None:
        if np.array_equal(arrived, self.done):
            return
        changed = np.flatnonzero(arrived != self.done)
        pol = self.model.tree_sleep_policy  # type: ignore[attr-defined]
        pol[self.tree[changed]] = np.where(arrived[changed], self.allowed, self.awake_policy[changed])
        self.done = arrived.copy()


__all__ = ["Delays", "ExecutionContext", "FinishedSleep", "parse_delays", "skip_rangefinders"]
