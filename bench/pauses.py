"""How the two labelled people mark a pause, and whether anything in the motion says which way they will.

    .venvs/dev/bin/python bench/pauses.py        # prints the tables (part of make bench)

HCC+ cuts a rest between two movements at both ends when the movements end
and start ``core.hccplus.PAUSE_S`` or more apart, and once in its middle
when they are closer.  For every rest of 0.3 s or more between two
movements of the pick-and-place recordings (bench/labels.py, rotation-like
features, the rest as HCC+ reads it), this counts how the person's labels
mark it: at both ends, or once (rests the labels do not mark at all are
left out).  Then, for each thing a rule could read off the motion, the
threshold that best tells the two apart on one person's rests, scored on
the other person's, beside the share a rule that always says the other
person's more common answer gets.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import labels
import numpy as np

from mocapseg import core
from mocapseg.core import hccplus
from mocapseg.core.baselines import speed

SHORTEST_S = 0.3
BINS = (0.3, 0.45, 0.6, 0.8, np.inf)  #: seconds between the movements' end and start
PAUSES = (0.3, 0.35, 0.4, 0.45, 0.5, 0.55, 0.65, 0.75, 1.0)  #: ``pause`` values to score
#: the person the default pause is chosen on (the one whose convention the default follows), and the lowest F1
#: any synthetic tuning regime may score at it
CHOSEN_ON, FLOOR = "subject1", 0.90
#: what a rule could read off each rest: name -> description
MEASURES = {
    "length": "seconds from the movement's end to the next one's start",
    "relative length": "that over the median of the take's rests of 0.3 s or more",
    "slowest": "its slowest speed, over the take's typical moving speed",
    "median speed": "its median speed, over the take's typical moving speed",
    "still": "seconds of it under 3 % of the typical moving speed",
    "neighbours' peak": "the slower neighbouring movement's peak speed, over the typical moving speed",
}


@dataclass(frozen=True)
class Pause:
    person: str
    both: bool  #: the labels mark both ends (else once)
    measures: dict[str, float]


def pauses(recordings: list[labels.Recording], trajectories: list[np.ndarray]) -> list[Pause]:
    """Every rest of :data:`SHORTEST_S` or more between two movements that the labels mark (``trajectories``:
    each recording's reduced trajectory, as HCC+ reads it)."""
    tol = labels.TOLERANCES[0]
    out = []
    for rec, Z in zip(recordings, trajectories, strict=True):
        s = speed(Z)
        moving = float(np.percentile(s, hccplus.MOVING_PERCENTILE))
        _, spans = hccplus.rests(s, labels.FPS)
        ref = rec.reference(tol)
        found = []
        lengths = []
        for i, (a, b, end, start) in enumerate(spans):
            if a == 0 or b == len(s) - 1 or (start - end) < SHORTEST_S * labels.FPS:
                continue
            lengths.append((start - end) / labels.FPS)
            marked = int(((ref >= end - tol) & (ref <= start + tol)).sum())
            if marked:
                before = spans[i - 1][1] + 1 if i else 0
                after = spans[i + 1][0] if i + 1 < len(spans) else len(s)
                rest = s[a : b + 1]
                found.append((marked >= 2, {
                    "length": (start - end) / labels.FPS,
                    "slowest": float(rest.min()) / moving,
                    "median speed": float(np.median(rest)) / moving,
                    "still": float((rest < 0.03 * moving).sum()) / labels.FPS,
                    "neighbours' peak": min(float(s[before:a].max()), float(s[b + 1 : after].max())) / moving,
                }))  # fmt: skip
        median = float(np.median(lengths)) if lengths else 1.0
        for both, m in found:
            m["relative length"] = m["length"] / median
            out.append(Pause(labels.person(rec.name), both, m))
    return out


def _rule(values: np.ndarray, both: np.ndarray) -> tuple[float, float]:
    """The threshold and sign (``sign * value >= sign * threshold`` says both ends) most often right."""
    best = (-1.0, 0.0, 1.0)
    for t in np.unique(values):
        for sign in (1.0, -1.0):
            right = float(np.mean((sign * values >= sign * t) == both))
            if right > best[0]:
                best = (right, float(t), sign)
    return best[1], best[2]


def marking_table(found: list[Pause]) -> str:
    people = sorted({p.person for p in found})
    head = ["rest (s)", *[f"{p}: rests, marked at both ends" for p in people]]
    rows = ["| " + " | ".join(head) + " |", "|---|" + "---:|" * len(people)]
    for lo, hi in itertools.pairwise(BINS):
        cells = []
        for person in people:
            got = [p.both for p in found if p.person == person and lo <= p.measures["length"] < hi]
            cells.append(f"{len(got)}, {np.mean(got):.0%}" if got else "0")
        rows.append(f"| {lo:g}-{hi:g} | " + " | ".join(cells) + " |")
    return "\n".join(rows).replace("-inf |", " or more |")


def transfer_table(found: list[Pause]) -> str:
    pairs = list(itertools.permutations(sorted({p.person for p in found}), 2))  # (learnt on, scored on)
    head = ["what the rule reads", *[f"learnt on {a}, right on {b}" for a, b in pairs]]
    rows = ["| " + " | ".join(head) + " |", "|---|" + "---:|" * len(pairs)]

    def of(person: str, name: str) -> tuple[np.ndarray, np.ndarray]:
        mine = [p for p in found if p.person == person]
        return np.array([p.measures[name] for p in mine]), np.array([p.both for p in mine])

    for name, text in MEASURES.items():
        cells = []
        for a, b in pairs:
            t, sign = _rule(*of(a, name))
            x, y = of(b, name)
            cells.append(f"{np.mean((sign * x >= sign * t) == y):.2f}")
        rows.append(f"| {name}: {text} | " + " | ".join(cells) + " |")
    base = [of(b, "length")[1].mean() for _, b in pairs]
    rows.append("| always the other person's more common answer | "
                + " | ".join(f"{max(y, 1 - y):.2f}" for y in base) + " |")  # fmt: skip
    return "\n".join(rows)


def worst_regime(takes, value: float) -> tuple[float, str]:
    """HCC+'s lowest mean F1 over the synthetic regimes of ``takes`` at pause ``value``, and that regime."""
    import run

    from mocapseg.dev import evaluate

    per: dict[str, list[float]] = {}
    for Z, take in takes:
        found = hccplus.boundaries(Z, take.fps, pause=value)
        per.setdefault(take.regime, []).append(evaluate.match(found, take.truth, run.tolerance(take)).f1)
    return min((float(np.mean(v)), r) for r, v in per.items())


def pause_table(recordings: list[labels.Recording], trajectories: list[np.ndarray]) -> str:
    """HCC+'s F1 at 1/6 s per person for each pause length (the ``pause`` setting), at the default
    granularity, beside its worst synthetic tuning regime; the default is the length best for
    :data:`CHOSEN_ON` among those keeping every regime at :data:`FLOOR` or more, and the other person is
    scored out of sample."""
    import run
    import synthetic

    takes = run.synthetic_takes(synthetic.TUNE_SEEDS)
    people = labels.people(recordings)
    rows = ["| pause (s) | " + " | ".join(people) + " | worst synthetic tuning regime |",
            "|---:|" + "---:|" * len(people) + "---|"]  # fmt: skip
    scored = []
    for value in PAUSES:
        cuts = [hccplus.boundaries(Z, labels.FPS, pause=value) for Z in trajectories]
        f1 = {person: labels.pooled([cuts[i] for i in idx], [recordings[i] for i in idx], labels.TOLERANCES[0])[2]
              for person, idx in people.items()}  # fmt: skip
        scored.append((value, f1, worst_regime(takes, value)))
    allowed = [(f1[CHOSEN_ON], value) for value, f1, (worst, _) in scored if worst >= FLOOR]
    choice = max(allowed)[1] if allowed else None
    for value, f1, (worst, regime) in scored:
        mark = " (chosen on " + CHOSEN_ON + ", shipped)" if value == choice else ""
        mark += "" if value == choice or value != hccplus.PAUSE_S else " (shipped)"
        scores = " | ".join(f"{f1[p]:.3f}" for p in people)
        rows.append(f"| {value:g}{mark} | {scores} | {worst:.3f} ({regime}) |")
    if choice != hccplus.PAUSE_S:
        rows.append(f"\nThe rule chooses {choice} s; the shipped default is {hccplus.PAUSE_S} s.")
    return "\n".join(rows)


def tables() -> str:
    recordings = labels.load()
    trajectories = [core.segment(labels.rotation_features(r.markers), labels.FPS).trajectory for r in recordings]
    found = pauses(recordings, trajectories)
    return "\n\n".join([marking_table(found), transfer_table(found), pause_table(recordings, trajectories)])


if __name__ == "__main__":
    print(tables())
