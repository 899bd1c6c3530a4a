"""Repeated work built another way: periodic curves through real poses, never used to choose a constant.

    .venvs/dev/bin/python bench/periodic.py        # prints the table (part of make bench)

bench/repetitions.py chains minimum-jerk movements, and the repetition
level's constants were chosen on its tuning seeds.  This generator shares
none of that: each cycle is one periodic curve in the plane of two
directions from a real pose (``tests/data``, every skeleton), so a cycle
has no movements of its own for HCC+ to find, only the slowings and turns
its shape gives it:

- *swing*: there and back along one direction (two reversals a cycle);
- *circle*: round a circle at an even speed (stirring);
- *eight*: a figure of eight (four turns a cycle, leaving its start at speed);
- *harmonic*: a random sum of two or three harmonics;
- *dwell*: a stroke out and back that rests at its start for a quarter of each cycle (hammering).

A bout repeats one curve 3-30 times, its period drifting by up to +-20 %
and its size by +-10 % a cycle (two variants vary them more: people's
repetitions may; in one the pose the bout works from drifts, as a body
leans in or shifts its weight); bouts are separated by holds of 0.3-1.5 s,
and three times in ten by a move to a new pose (0.5-1.2 s) and a hold.
The truth: where each cycle starts (the pose the bout starts from) and
where the last one ends, and both ends of every move.  Scored as
bench/repetitions.py scores: one-to-one F1 at a quarter of the take's
median cycle (0.1-1/3 s) and at 1/3 s, strictly and phase-free (each
bout's cuts may move by one offset of up to half a cycle).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import repetitions
import synthetic

SEEDS = tuple(range(1000, 1006))
SHAPES = ("swing", "circle", "eight", "harmonic", "dwell")
HOLD = (0.3, 1.5)  #: seconds


@dataclass(frozen=True)
class Variant:
    name: str
    description: str
    period: tuple[float, float] = (0.5, 2.0)  #: seconds per cycle
    size: float = 0.6  #: the curve's reach, as a share of the skeleton's typical distance between two poses
    fps: float = 60.0
    noise: float = 0.002
    drift: float = 0.2  #: the period drifts by up to this share over a bout
    spread: float = 0.1  #: each cycle's size is the curve's times 1 +- up to this
    sway: float = 0.0  #: over a bout the pose it works from drifts by up to this many times the curve's reach


VARIANTS = (
    Variant("every shape", "cycles of 0.5-2 s"),
    Variant("fast", "cycles of 0.25-0.5 s (2-4 a second)", period=(0.25, 0.5)),
    Variant("slow", "cycles of 2-4 s", period=(2.0, 4.0)),
    Variant("small", "a quarter of the size, beside full-size moves", size=0.15),
    Variant("noisy", "noise x5", noise=0.01),
    Variant("30 fps", "at 30 fps", fps=30.0),
    Variant("120 fps", "at 120 fps", fps=120.0),
    Variant("uneven size", "each cycle's size +-30 %", spread=0.3),
    Variant("uneven tempo", "the period drifting +-40 %", drift=0.4),
    Variant("swaying", "the pose drifting by up to the curve's reach over a bout", sway=1.0),
)

Curve = Callable[[np.ndarray], np.ndarray]  # phase in [0, 1) -> offsets from the start pose (rows)


def curve(rng: np.random.Generator, shape: str, u: np.ndarray, w: np.ndarray) -> Curve:
    """One cycle's shape in the plane of ``u`` and ``w``: offsets from its start pose, zero at phase 0."""

    def plane(x: np.ndarray, y: np.ndarray) -> np.ndarray:
        return np.outer(x, u) + np.outer(y, w)

    def turn(f: np.ndarray, times: int = 1) -> np.ndarray:
        return 2 * np.pi * times * f

    if shape == "swing":
        return lambda f: plane((1 - np.cos(turn(f))) / 2, 0 * f)
    if shape == "circle":
        return lambda f: plane((1 - np.cos(turn(f))) / 2, 0.5 * np.sin(turn(f)))
    if shape == "eight":
        return lambda f: plane((1 - np.cos(turn(f))) / 2, 0.4 * np.sin(turn(f, 2)))
    if shape == "dwell":
        def dwell(f: np.ndarray) -> np.ndarray:
            h = np.clip((f - 0.25) / 0.75, 0.0, 1.0)
            return plane((1 - np.cos(turn(h))) / 2, 0.3 * np.sin(turn(h)))

        return dwell
    count = int(rng.integers(2, 4))
    a, b = (rng.normal(size=count) / np.arange(1, count + 1) for _ in range(2))

    def harmonic(f: np.ndarray) -> np.ndarray:
        x = sum(a[h] * (1 - np.cos(turn(f, h + 1))) for h in range(count)) / 2
        y = sum(b[h] * np.sin(turn(f, h + 1)) for h in range(count)) / 2
        return plane(x, y)

    return harmonic


def generate(variant: Variant, seed: int, seconds: float = 90.0) -> repetitions.RepeatedTake:
    """One take of about ``seconds`` (see the module's docstring)."""
    rng = np.random.default_rng(seed)
    skeleton = list(synthetic.SKELETONS)[seed % len(synthetic.SKELETONS)]
    pool = synthetic.pose_pool(skeleton)
    typical = synthetic._typical_step(pool)
    fps = variant.fps
    pose = pool[rng.integers(len(pool))]
    pieces = [np.tile(pose, (int(rng.uniform(*HOLD) * fps), 1))]
    t = len(pieces[0])
    truth: list[int] = []
    bouts: list[repetitions.Bout] = []

    def hold() -> None:
        nonlocal t
        n = int(rng.uniform(*HOLD) * fps)
        pieces.append(np.tile(pose, (n, 1)))
        t += n

    while t < seconds * fps:
        if rng.uniform() < 0.3:  # a move to a new pose, between holds
            target = pool[rng.integers(len(pool))]
            n = int(rng.uniform(0.5, 1.2) * fps)
            m = synthetic.min_jerk(np.arange(1, n + 1) / n)[:, None]
            pieces.append(pose + m * (target - pose))
            truth += [t, t + n]
            t += n
            pose = target
            hold()
            continue
        u = pool[rng.integers(len(pool))] - pose
        u *= variant.size * typical / np.linalg.norm(u)
        w = rng.normal(size=u.shape)
        w -= (w @ u) / (u @ u) * u
        w *= variant.size * typical / np.linalg.norm(w)
        shape = curve(rng, SHAPES[int(rng.integers(len(SHAPES)))], u, w)
        count = int(rng.integers(3, 31))
        period = rng.uniform(*variant.period) * fps
        phase, rate = rng.uniform(0, 2 * np.pi), rng.uniform(0.5, 2.0)
        start = t
        lengths = [round(period * (1 + variant.drift * np.sin(phase + rate * 2 * np.pi * k / count)))
                   for k in range(count)]  # fmt: skip
        away = np.zeros_like(pose)
        if variant.sway:  # the pose the bout works from moves smoothly from its first cycle to its last
            away = pool[rng.integers(len(pool))] - pose
            away *= rng.uniform(0.0, variant.sway) * variant.size * typical / max(float(np.linalg.norm(away)), 1e-12)
        done = np.cumsum([0, *lengths])
        for k, n in enumerate(lengths):
            base = pose + synthetic.min_jerk((done[k] + np.arange(n)) / done[-1])[:, None] * away
            pieces.append(base + (1 + rng.uniform(-variant.spread, variant.spread)) * shape(np.arange(n) / n))
            truth.append(t)
            t += n
        truth.append(t)
        bouts.append(repetitions.Bout(start, t, count, (t - start) / count))
        pose = pose + away
        hold()
    X = np.concatenate(pieces)
    X = X + rng.normal(scale=variant.noise, size=X.shape)
    rows = np.unique(np.asarray(truth, dtype=np.int64))
    return repetitions.RepeatedTake(X, fps, rows[(rows > 0) & (rows < len(X) - 1)], tuple(bouts), skeleton)


def table(seeds: tuple[int, ...] = SEEDS) -> str:
    """Per variant, scored as :func:`repetitions.score` scores: the repetition level strict and phase-free at a
    quarter of the take's median cycle, phase-free and strict at 1/3 s, chance, counts exact, and the best
    other method (phase-free, its cuts read as repetition cuts)."""
    head = ["variant", "what varies", "strict", "phase-free", "at 1/3 s", "at 1/3 s strict", "chance",
            "count exact", "one bout", "best other (phase-free)"]  # fmt: skip
    rows = ["| " + " | ".join(head) + " |", "|---|---|" + "---:|" * 7 + "---|"]
    for variant in VARIANTS:
        takes = [generate(variant, s) for s in seeds]
        ours = repetitions.score(repetitions.METHODS[0], takes)
        others = {m: repetitions.score(m, takes)["free"] for m in repetitions.METHODS[1:]}
        best = max(others, key=others.get)
        cells = [ours["strict"], ours["free"], ours["third"], ours["third strict"], ours["chance"]]
        rows.append(f"| {variant.name} | {variant.description} | " + " | ".join(f"{x:.3f}" for x in cells)
                    + f" | {ours['exact']:.2f} | {ours['one bout']:.2f} | {best} {others[best]:.3f} |")  # fmt: skip
    return "\n".join(rows)


if __name__ == "__main__":
    print(table())
