"""Kinds and repetitions: alike primitives share a kind, and a repeated pattern of kinds is cut once a cycle."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from mocapseg import core
from mocapseg.core import features, kinds, repetitions
from mocapseg.dev import bvh
from testdata import DATA, with_a_turned_copy

FPS = 60.0


def minimum_jerk(frames: int) -> np.ndarray:
    """The share of the way a minimum-jerk movement has gone at each of its ``frames`` (frames x 1), from 0."""
    s = np.linspace(0, 1, frames, endpoint=False)
    return (10 * s**3 - 15 * s**4 + 6 * s**5)[:, None]


def cycles(poses, count: int, frames: int = 40, tempo=None, lead: int = 45, seed: int = 0):
    """``count`` repetitions of minimum-jerk movements through ``poses`` and back to the first, each movement
    ``frames`` long times its repetition's ``tempo``; resting ``lead`` frames at both ends (0.75 s: a pause).
    Returns the features, each repetition's first frame and the last one's end."""
    rng = np.random.default_rng(seed)
    poses = np.asarray(poses, dtype=float)
    tempo = np.ones(count) if tempo is None else np.asarray(tempo, dtype=float)
    parts, starts, t = [np.repeat(poses[:1], lead, axis=0)], [], lead
    for k in range(count):
        starts.append(t)
        for p0, p1 in itertools.pairwise([*poses, poses[0]]):
            n = round(frames * tempo[k])
            parts.append(p0 + minimum_jerk(n) * (p1 - p0))
            t += n
    parts.append(np.repeat(poses[:1], lead, axis=0))
    X = np.concatenate(parts)
    return X + rng.normal(scale=1e-4, size=X.shape), np.array(starts), t


TRIANGLE = [[0, 0, 0, 0], [1, 0, 0.2, 0], [0.3, 1, 0, 0.4]]


def test_a_repeated_cycle_is_cut_once_per_repetition_with_the_right_count():
    tempo = 1 + 0.15 * np.sin(np.arange(7))
    X, starts, end = cycles(TRIANGLE, 7, tempo=tempo)
    seg = core.segment(X, FPS, level="repetition")
    reps = [(a, b) for (a, b), n in zip(seg.segments, seg.repetitions, strict=True) if n]
    assert seg.repetitions[seg.repetitions > 0].tolist() == list(range(1, 8))
    assert len(set(seg.bouts[seg.repetitions > 0].tolist())) == 1
    found = np.array([a for a, _ in reps] + [reps[-1][1]])
    assert np.abs(found - np.array([*starts, end])).max() <= 0.1 * FPS
    # at the primitive level the same take has three primitives a repetition, each knowing its repetition
    prim = seg.at(level="primitive")
    inside = prim.repetitions > 0
    assert inside.sum() == 21
    assert np.bincount(prim.repetitions[inside]).tolist()[1:] == [3] * 7
    assert len(set(prim.kinds[inside].tolist())) == 3


def test_a_bout_whose_posture_drifts_stays_one_bout_of_one_kind():
    # twelve repetitions while the body leans away by a cycle's size: the first and the last repetition's
    # paths lie too far apart to be of one kind, so the kinds part, but the work goes on as one bout
    X, starts, end = cycles(TRIANGLE, 12)
    t = np.clip((np.arange(len(X)) - starts[0]) / (end - starts[0]), 0, 1)
    X = X + (10 * t**3 - 15 * t**4 + 6 * t**5)[:, None] * np.array([0, 0, 0, 1.0])
    seg = core.segment(X, FPS, level="repetition")
    prim = seg.at(level="primitive")
    assert len(set(prim.kinds[prim.repetitions > 0].tolist())) > 3
    assert seg.repetitions[seg.repetitions > 0].tolist() == list(range(1, 13))
    assert len(set(seg.bouts[seg.repetitions > 0].tolist())) == 1
    assert len(set(seg.kinds[seg.repetitions > 0].tolist())) == 1


def swinging(count: int, frames: int, turn: float, lead: int = 45, seed: int = 0):
    """``count`` cycles of a swing there and back whose reversals fall ``turn`` and ``turn + 1/2`` of the way
    through each cycle, not where it starts: leaving the hold at speed, a bout's first primitive is a part of a
    cycle, and its kinds repeat from the first reversal on.  Held ``lead`` frames at both ends.  Returns the
    features and where each cycle starts (the last: where the bout ends)."""
    rng = np.random.default_rng(seed)
    f = (np.arange(count * frames) % frames) / frames
    x = np.cos(2 * np.pi * (f - turn)) - np.cos(2 * np.pi * turn)
    path = np.outer(x, [1.0, 0, 0.3, 0, 0.2]) + np.outer(0.3 * np.sin(2 * np.pi * f), [0, 1.0, 0, 0.4, -0.2])
    X = np.concatenate([np.zeros((lead, 5)), path, np.tile(path[-1], (lead, 1))])
    return X + rng.normal(scale=1e-3, size=X.shape), lead + frames * np.arange(count + 1)


def test_a_bout_that_starts_from_a_hold_starts_every_repetition_where_the_body_leaves_it():
    X, truth = swinging(8, 90, turn=0.2)
    seg = core.segment(X, FPS, level="repetition")
    reps = [(a, b) for (a, b), n in zip(seg.segments, seg.repetitions, strict=True) if n]
    found = np.array([a for a, _ in reps] + [reps[-1][1]])
    assert len(found) == len(truth)
    assert np.abs(found - truth).max() <= 0.1 * FPS  # the first reversal lies 0.3 s into each cycle
    # a hold shorter than HOLD_S is a movement's own stop: the bout keeps the phase its kinds give
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(repetitions, "HOLD_S", 2 * 45 / FPS)
        seg = core.segment(X, FPS, level="repetition")
    starts = np.array([a for (a, _), n in zip(seg.segments, seg.repetitions, strict=True) if n])
    assert np.abs(starts - truth[: len(starts)]).min() >= 0.25 * FPS


def test_the_level_switch_comes_from_the_cache_and_equals_segmenting_again():
    X, _, _ = cycles(TRIANGLE, 5)
    seg = core.segment(X, FPS)
    switched = seg.at(level="repetition")
    fresh = core.segment(X, FPS, level="repetition")
    assert switched.trajectory is seg.trajectory
    np.testing.assert_array_equal(switched.boundaries, fresh.boundaries)
    np.testing.assert_array_equal(switched.kinds, fresh.kinds)
    np.testing.assert_array_equal(seg.at(level="primitive").boundaries, seg.boundaries)
    with pytest.raises(ValueError, match="level"):
        seg.at(level="phrase")


def test_kinds_do_not_depend_on_tempo_or_on_the_order_of_the_takes():
    slow, _, _ = cycles(TRIANGLE, 4, frames=40)
    fast, _, _ = cycles(TRIANGLE, 6, frames=28)
    other, _, _ = cycles([[0, 0, 0, 0], [0, 0, 1, 1], [1, 1, 0, 0]], 3, frames=35)
    takes = [(X, core.segment(X, FPS)) for X in (slow, fast, other)]
    found = core.group(takes)
    # the same three movements at two tempos: the same three kinds, in the same order
    kinds_of = [k[1:-1] for k in found]  # without the resting start and end
    assert kinds_of[0][:3].tolist() == kinds_of[1][:3].tolist()
    assert set(kinds_of[0].tolist()) == set(kinds_of[1].tolist())
    assert not set(kinds_of[2].tolist()) & set(kinds_of[0].tolist())
    shuffled = core.group([takes[2], takes[0], takes[1]])

    def same_pairs(labels: list[np.ndarray]) -> np.ndarray:
        flat = np.concatenate(labels)
        return flat[:, None] == flat[None, :]

    np.testing.assert_array_equal(same_pairs(found), same_pairs([shuffled[1], shuffled[2], shuffled[0]]))


def reaches(moves, lead: int = 45, frames: int = 40, seed: int = 0) -> np.ndarray:
    """Minimum-jerk reaches out to each pose of ``moves`` and back to the origin, resting ``lead`` frames
    between them (0.75 s: a pause)."""
    rng = np.random.default_rng(seed)
    tau = minimum_jerk(frames)
    rest = np.zeros((lead, len(moves[0])))
    parts = [rest]
    for pose in np.asarray(moves, dtype=float):
        parts += [tau * pose, pose + tau * -pose, rest]
    X = np.concatenate(parts)
    return X + rng.normal(scale=1e-4, size=X.shape)


def test_reaches_a_take_s_own_components_cannot_tell_apart_are_two_kinds_across_takes():
    # one take reaches forward, and forward and a little up, the other straight up: the first take's own
    # principal components (80 %) keep one axis, where its two reaches look alike, though the library's
    # components (fitted to both takes) hold both directions
    ahead, above = [1.0, 0.0, 0.0], [1.0, 0.0, 0.6]
    X, up = reaches([ahead, above] * 4), reaches([[0.0, 0.0, 1.0]] * 8, seed=1)
    seg = core.segment(X, FPS)
    assert seg.components == 1
    found, _ = core.group([(X, seg), (up, core.segment(up, FPS))])
    out = [j for j, (s, e) in enumerate(seg.segments) if X[e, 0] - X[s, 0] > 0.5]
    assert len(out) == 8
    kinds_out = found[out].tolist()
    assert len(set(kinds_out[0::2])) == 1 and len(set(kinds_out[1::2])) == 1 and kinds_out[0] != kinds_out[1]


def test_a_take_keyed_with_every_quaternion_of_the_other_sign_groups_as_the_same_take():
    # q and -q are one rotation: the sign a source gave its first frame (a keyed quaternion, an Euler angle
    # either side of 180 degrees) must not make the same movements other kinds in another take
    turns, _, _ = cycles([[0, 0, 0], [0.9, 0, 0.3], [0.2, 1.0, 0]], 4)
    q = Rotation.from_rotvec(turns).as_quat()[:, [3, 0, 1, 2]]
    takes = [features.stack([(sign * q, "QUATERNION")]) for sign in (1, -1)]
    keyed, other = core.group([(X, core.segment(X, FPS)) for X in takes])
    assert len(set(keyed.tolist())) >= 3
    assert keyed.tolist() == other.tolist()


def test_no_two_primitives_of_one_kind_are_further_apart_than_the_tolerance():
    # one path shifted along one direction by shares of its size: two pairs 0.08 apart, the pairs 0.34 apart
    base = np.linspace(0.0, 1.0, kinds.POINTS)[:, None] * np.array([1.0, 0.5, 0.0])
    u = np.zeros_like(base)
    u[:, 2] = 1.0
    u *= kinds.scales(base.reshape(1, -1))[0] / np.linalg.norm(u)
    P = np.array([(base + shift * u).ravel() for shift in (0.0, 0.34, -0.08, 0.42)])
    found = kinds.cluster(P, tolerance=0.35)
    # gathered into leaders, the outer two would share a kind 0.5 apart
    assert found.tolist() == [found[0], found[1], found[0], found[1]] and found[0] != found[1]


def test_leaders_gathered_a_block_at_a_time_are_those_gathered_one_path_at_a_time():
    # clusters of near-identical paths, more than one block of them, each path joining the nearest leader
    rng = np.random.default_rng(3)
    centres = rng.normal(size=(40, kinds.POINTS * 3))
    n = 3 * kinds.BLOCK + 17
    P = centres[rng.integers(0, 40, size=n)] + rng.normal(scale=0.05, size=(n, kinds.POINTS * 3))
    size, order = kinds.scales(P), kinds._visiting_order(P)
    leaders, owner = kinds._leaders(P, size, 0.1, order)
    want_leaders, want_owner = [], np.empty(len(P), dtype=np.int64)
    for i in order.tolist():
        d = [kinds._distance(P[j], P[i]) / max(size[j], size[i]) for j in want_leaders]
        if d and min(d) <= 0.1:
            want_owner[i] = int(np.argmin(d))
        else:
            want_owner[i] = len(want_leaders)
            want_leaders.append(i)
    assert 40 <= len(want_leaders) < len(P) // 2  # many paths join a leader, in every block
    assert leaders.tolist() == want_leaders and owner.tolist() == want_owner.tolist()


def test_the_same_movements_in_a_take_of_other_work_too_are_of_the_kinds_they_are_in_a_take_of_them_alone():
    # each take's mean pose lies where its work is: about its own mean, a take of two rhythms would see its
    # second rhythm displaced from where a take of that rhythm alone sees it (two of its three kinds apart)
    first, second = [[0, 0, 0], [1, 0, 0], [1, 1, 0]], [[0, 0, 0], [0, 0, 1], [0, 1, 1]]
    both = np.concatenate([cycles(first, 5)[0], cycles(second, 5, seed=1)[0]])
    alone, other = cycles(second, 6, seed=2)[0], cycles(first, 6, seed=4)[0]
    mixed, single = core.group([(X, core.segment(X, FPS)) for X in (both, alone)])
    moves = single[1:-1]  # the rhythm's three movements, without the resting start and end
    assert len(set(moves.tolist())) == 3 and set(moves.tolist()) <= set(mixed[len(mixed) // 2 :].tolist())
    assert not set(moves.tolist()) & set(mixed[1 : len(mixed) // 2].tolist())
    # and two takes of other movements share none
    a, b = core.group([(X, core.segment(X, FPS)) for X in (alone, other)])
    assert not set(a[1:-1].tolist()) & set(b[1:-1].tolist())


def test_across_takes_a_kind_parted_by_take_alone_joins_and_two_that_meet_in_one_take_stay_apart():
    # two pairs of near-identical paths, the pairs 0.4 apart on average and 0.5 at the most: complete linkage
    # at 0.45 keeps them apart; when each pair lies in takes of its own (a posture drifting between
    # recordings) they are one kind, and when both pairs come in the same takes, two
    base = np.linspace(0.0, 1.0, kinds.POINTS)[:, None] * np.array([1.0, 0.5, 0.0])
    u = np.zeros_like(base)
    u[:, 2] = 1.0
    u *= kinds.scales(base.reshape(1, -1))[0] / np.linalg.norm(u)
    P = np.array([(base + shift * u).ravel() for shift in (0.0, 0.1, 0.4, 0.5)])
    assert len(set(kinds.cluster(P, tolerance=0.45).tolist())) == 2
    assert len(set(kinds.cluster(P, tolerance=0.45, takes=np.array([0, 1, 2, 3])).tolist())) == 1
    met = kinds.cluster(P, tolerance=0.45, takes=np.array([0, 1, 0, 1]))
    assert met[0] == met[1] != met[2] == met[3]
    # on average they lie 0.4 apart: below that tolerance, parted by take or not, two kinds
    assert len(set(kinds.cluster(P, tolerance=0.39, takes=np.array([0, 1, 2, 3])).tolist())) == 2


def test_primitives_that_end_far_apart_are_not_of_a_kind_however_close_their_ways():
    # one path, and the same path bending away over its last moments (moving the box on the table and moving
    # the hand down to rest: one start, most of the way alike, two ends): 0.2 of the size apart on average
    # over the moments, 0.6 at the end
    base = np.linspace(0.0, 1.0, kinds.POINTS)[:, None] * np.array([1.0, 0.5, 0.0])
    size = kinds.sizes(base.reshape(1, -1))[0]
    bend = np.zeros_like(base)
    bend[-3:, 2] = np.array([0.15, 0.3, 0.6]) * size
    P = np.array([base.ravel(), (base + bend).ravel(), (base + 0.05 * bend).ravel()])
    gap = np.linalg.norm(bend) / np.sqrt(kinds.POINTS) / size
    assert gap < kinds.TOLERANCE < 0.6
    found = kinds.cluster(P)
    assert found[0] == found[2] != found[1]


def test_group_refuses_takes_of_different_skeletons_with_a_clear_message():
    a, _, _ = cycles(TRIANGLE, 3)
    b = np.hstack([a, a[:, :1]])
    with pytest.raises(ValueError, match="same feature columns"):
        core.group([(a, core.segment(a, FPS)), (b, core.segment(b, FPS))])
    with pytest.raises(ValueError, match="features it was made from"):
        core.group([(b, core.segment(a, FPS))])
    assert core.group([]) == []


def test_a_pattern_of_kinds_is_one_kind_of_repetition_in_every_take_grouped():
    # two takes doing the same two rhythms in the other order: numbered as they come, each take would call
    # its first rhythm's repetitions kind 1; grouped, one rhythm is one kind in both, at either level switched to
    first, second = [[0, 0, 0], [1, 0, 0], [1, 1, 0]], [[0, 0, 0], [0, 0, 1], [0, 1, 1]]
    a = [cycles(first, 5)[0], cycles(second, 5, seed=1)[0]]
    b = [cycles(second, 4, seed=3)[0], cycles(first, 6, seed=2)[0]]
    takes = [np.concatenate(a), np.concatenate(b)]
    segs = [core.segment(X, FPS) for X in takes]
    found = core.group(list(zip(takes, segs, strict=True)))
    own = [s.with_kinds(k).at(level="repetition") for s, k in zip(segs, found, strict=True)]
    assert own[0].kinds[1] == own[1].kinds[1] and own[0].patterns[1] != own[1].patterns[1]  # the trap

    def rhythms(r: core.Segmentation) -> list[int]:  # the kind of each bout's repetitions, in take order
        return [int(r.kinds[np.flatnonzero(r.bouts == b)[0]]) for b in sorted(set(r.bouts.tolist()) - {-1})]

    library = core.grouping.grouped(segs, found, "repetition")
    assert [r.repetitions.max() for r in library] == [5, 6]
    assert rhythms(library[0]) == rhythms(library[1])[::-1] and len(set(rhythms(library[0]))) == 2
    switched = [r.at(level="repetition") for r in core.grouping.grouped(segs, found, "primitive")]
    assert [r.kinds.tolist() for r in switched] == [r.kinds.tolist() for r in library]


def test_takes_of_other_bones_get_kinds_of_their_own_and_bones_in_another_order_are_one_skeleton():
    # a batch over a folder: three takes of one skeleton, one of them with its columns in another order, and
    # a take of another skeleton with as many columns (another naming of the joints)
    slow, _, _ = cycles(TRIANGLE, 4, frames=40)
    fast, _, _ = cycles(TRIANGLE, 6, frames=28)
    other, _, _ = cycles([[0, 0, 0, 0], [0, 0, 1, 1], [1, 1, 0, 0]], 3, frames=35)
    names = [("hip", "w"), ("hip", "x"), ("knee", "w"), ("knee", "x")]
    order = [2, 3, 0, 1]  # the knee's columns first
    takes = [slow, fast[:, order], other, slow]
    columns = [names, [names[j] for j in order], names, [("Hips", c) for c in "wxyz"]]
    segs = [core.segment(X, FPS) for X in takes]
    parts = [core.grouping.part(s) for s in segs]
    found, shared, skeleton = core.grouping.by_skeleton(parts, columns, segs[0].settings.variance)
    # the reordered take is grouped as if its columns were in the others' order (its skeleton's kinds are
    # numbered on from the other skeleton's)
    want = core.group([(X, s) for X, s in zip([slow, fast, other], [segs[0], core.segment(fast, FPS), segs[2]])])
    offset = min(int(k.min()) for k in found[:3])
    assert [(k - offset).tolist() for k in found[:3]] == [k.tolist() for k in want]
    # the same movements under other bones' names share no kind with them, and come as a skeleton of their own
    assert skeleton[:3] == [skeleton[0]] * 3 and skeleton[3] != skeleton[0]
    assert not set(found[3].tolist()) & set(np.concatenate(found[:3]).tolist())
    assert [len(p) for p in shared] == [len(s.segments) for s in segs]
    # and nothing depends on the order of the takes
    back = [3, 2, 1, 0]
    again, _, numbers = core.grouping.by_skeleton([parts[i] for i in back], [columns[i] for i in back],
                                                  segs[0].settings.variance)  # fmt: skip
    assert [k.tolist() for k in again[::-1]] == [k.tolist() for k in found] and numbers[::-1] == skeleton


def test_a_cycle_that_comes_back_is_a_loop_and_one_that_drifts_is_not():
    t = np.linspace(0, 2 * np.pi, 121)
    circle = np.column_stack([np.cos(t), np.sin(t), 0 * t])
    assert repetitions.is_loop(circle)
    drift = circle + np.column_stack([0 * t, 0 * t, t / 2])
    assert not repetitions.is_loop(drift)
    X, _, _ = cycles(TRIANGLE, 5)
    seg = core.segment(X, FPS, level="repetition")
    assert seg.loops[seg.repetitions > 0].all()


def test_a_period_whose_halves_are_alike_is_read_at_its_full_length():
    # four primitives a cycle, the first and third alike (kinds A B A B), told apart by their paths
    rng = np.random.default_rng(0)
    base = rng.normal(size=(4, kinds.POINTS * 2))
    base[2] = base[0] + 0.3 * rng.normal(size=base.shape[1])
    base[3] = base[1] + 0.3 * rng.normal(size=base.shape[1])
    P = np.tile(base, (4, 1))
    assert repetitions._period(P, kinds.scales(P), 0, 2, 8, 8) == 4
    alike = np.tile(base[:2], (8, 1))
    assert repetitions._period(alike, kinds.scales(alike), 0, 2, 8, 8) == 2


def test_paths_sample_each_segment_at_the_same_moments_whatever_its_length():
    Y = np.arange(101, dtype=float)[:, None] * [1.0, 2.0]
    P = kinds.paths(Y, [(0, 100), (10, 17)])
    assert P.shape == (2, kinds.POINTS * 2)
    np.testing.assert_allclose(P[0].reshape(-1, 2)[:, 0], np.linspace(0, 100, kinds.POINTS))
    np.testing.assert_allclose(P[1].reshape(-1, 2)[[0, -1], 0], [10, 17])


def test_a_fast_rhythm_is_not_filtered_away():
    # a reach, then beating at four beats a second for six seconds, then back: at 3 Hz the beats would shrink
    # to a twentieth and read as the body at rest (6 cuts in all); HCC+ filters above the take's own tempo
    rng = np.random.default_rng(0)
    s = np.linspace(0, 1, 60)
    tau = 10 * s**3 - 15 * s**4 + 6 * s**5
    reach = np.column_stack([tau, 0.5 * tau, 0 * tau])
    t = np.arange(int(6 * FPS)) / FPS
    beats = reach[-1] + np.column_stack([0.15 * np.sin(8 * np.pi * t), 0.1 * (1 - np.cos(8 * np.pi * t)), 0 * t])
    X = np.vstack([np.repeat(reach[:1], 45, axis=0), reach, beats, reach[::-1], np.repeat(reach[:1], 45, axis=0)])
    X += rng.normal(scale=2e-3, size=X.shape)
    seg = core.segment(X, FPS)
    assert seg.cutoff_hz == pytest.approx(1.5 * 4.0, abs=0.3)
    assert seg.boundaries.size >= 2 * 24 * 0.9  # about two cuts a beat
    paper = core.segment(X, FPS, method="hcc")
    assert paper.cutoff_hz == 3.0  # the paper's method keeps the paper's filter
    assert core.segment(cycles(TRIANGLE, 5)[0], FPS).cutoff_hz == 3.0  # an everyday tempo keeps 3 Hz


def reaches_with_beats(seed: int, dims: int, seconds: float, beat) -> tuple[np.ndarray, tuple[int, int]]:
    """Twelve one-second reaches in the first three columns of ``dims``, between pauses, and after the sixth
    ``seconds`` of ``beat(t)`` (rows x ``dims``) added to the pose; with noise.  The take and the beats' rows."""
    rng = np.random.default_rng(seed)
    s = np.linspace(0, 1, 60)
    tau = 10 * s**3 - 15 * s**4 + 6 * s**5
    pose, parts, beat_rows = np.zeros(dims), [np.zeros((45, dims))], (0, 0)
    for k, target in enumerate(rng.normal(size=(12, 3))):
        target = np.r_[target, np.zeros(dims - 3)]
        parts += [pose + (target - pose) * tau[:, None], np.repeat(target[None], 30, axis=0)]
        pose = target
        if k == 5:
            t = np.arange(int(seconds * FPS)) / FPS
            start = sum(map(len, parts))
            beat_rows = (start, start + len(t))
            parts += [pose + beat(t), np.repeat(pose[None], 30, axis=0)]
    X = np.vstack(parts)
    return X + rng.normal(scale=2e-3, size=X.shape), beat_rows


def test_a_fast_bout_in_a_slow_take_keeps_its_beats():
    # twelve one-second reaches between pauses, and after the sixth, three seconds of beating at four beats a
    # second: the whole take's tempo is the reaches' (below 1 Hz), but the beats' windows are filtered above it
    X, beat_rows = reaches_with_beats(0, 3, 3.0, lambda t: np.column_stack(
        [0.15 * np.sin(8 * np.pi * t), 0.1 * (1 - np.cos(8 * np.pi * t)), 0 * t]))  # fmt: skip
    assert core.tempo.tempo(X, FPS) < 1.0
    seg = core.segment(X, FPS)
    assert seg.cutoff_hz == pytest.approx(1.5 * 4.0, abs=0.5)
    a, b = beat_rows
    assert ((seg.boundaries > a) & (seg.boundaries < b)).sum() >= 12  # one 3 Hz cutoff for the take leaves 2
    # the reaches away from the beats are filtered at 3 Hz as before
    assert {c for lo, hi, c in core.tempo.cutoffs(X, FPS, seg.settings) if hi < a or lo > b} == {3.0}


def test_each_of_several_fast_small_rhythms_keeps_its_own_components():
    # twelve large reaches, and between them five bouts of small beats at four beats a second, each in joints
    # of its own: pooled, each bout carries a fifth of the beats' velocity and none would earn a component
    rng = np.random.default_rng(2)
    s = np.linspace(0, 1, 60)
    tau = (10 * s**3 - 15 * s**4 + 6 * s**5)[:, None]
    t = np.arange(int(4 * FPS)) / FPS
    pose, parts, bouts = np.zeros(8), [np.zeros((45, 8))], []
    for k, target in enumerate(rng.normal(size=(12, 3))):
        target = np.r_[target, np.zeros(5)]
        parts += [pose + (target - pose) * tau, np.repeat(target[None], 30, axis=0)]
        pose = target
        if k % 2 and k < 10:
            beat = np.zeros((len(t), 8))
            beat[:, 3 + k // 2] = 0.2 * np.sin(8 * np.pi * t)
            start = sum(map(len, parts))
            bouts.append((start, start + len(t)))
            parts += [pose + beat, np.repeat(pose[None], 30, axis=0)]
    X = np.vstack(parts) + rng.normal(scale=2e-3, size=(sum(map(len, parts)), 8))
    seg = core.segment(X, FPS)
    for a, b in bouts:
        assert ((seg.boundaries > a) & (seg.boundaries < b)).sum() >= 12


def sawing(strokes: list[int], frames: list[int], seed: int):
    """Repetitions of a reach, ``strokes[k]`` strokes there and back, and the return, each movement of the k-th
    ``frames[k]`` long; resting 45 frames at both ends.  Returns the features, each repetition's first frame
    and the last one's end."""
    reach, stroke = np.array([0.0, 0, 0, 0]), np.array([1.0, 0, 0.3, 0])
    far = np.array([1.2, 0.8, 0.3, 0.3])
    parts, starts, t = [np.repeat(reach[None], 45, axis=0)], [], 45
    for r, n in zip(strokes, frames, strict=True):
        starts.append(t)
        tau = minimum_jerk(n)
        for a, b in [(reach, stroke), *[(stroke, far), (far, stroke)] * r, (stroke, reach)]:
            parts.append(a + tau * (b - a))
            t += n
    parts.append(np.repeat(reach[None], 45, axis=0))
    X = np.concatenate(parts) + np.random.default_rng(seed).normal(scale=1e-4, size=(t + 45, 4))
    return X, starts, t


def repetitions_of(X: np.ndarray) -> tuple[core.Segmentation, list[tuple[int, int]]]:
    seg = core.segment(X, FPS, level="repetition")
    return seg, [(a, b) for (a, b), n in zip(seg.segments, seg.repetitions, strict=True) if n]


def test_repetitions_holding_a_varying_number_of_strokes_are_counted():
    # a reach, one to three strokes there and back, and the return, seven times: no pattern of kinds repeats
    # exactly, but every repetition starts with the reach and lasts about as long as the one before
    strokes = [2, 3, 2, 1, 2, 2, 3]
    X, starts, t = sawing(strokes, [36] * len(strokes), seed=0)
    seg, reps = repetitions_of(X)
    assert len(reps) == len(strokes)
    assert len(set(seg.bouts[seg.repetitions > 0].tolist())) == 1
    assert np.abs(np.array([a for a, _ in reps] + [reps[-1][1]]) - [*starts, t]).max() <= 0.1 * FPS
    # the repetitions hold three patterns of kinds, but they are one bout's: one kind of repetition
    prim = seg.at(level="primitive")
    held = {tuple(prim.kinds[prim.boundaries.searchsorted(a, "right") : prim.boundaries.searchsorted(b, "right")])
            for a, b in reps}  # fmt: skip
    assert len(held) >= 3
    assert len(set(seg.kinds[seg.repetitions > 0].tolist())) == 1


def test_repetitions_of_one_stroke_and_of_three_in_turn_stay_one_bout():
    # one stroke, then three a little slower, in turn: each repetition lasts 2.2 times the one before or less
    # than half of it, as slices of bread sawn longer and shorter; the bout must not break there, and the last
    # repetition ends where the hold after it begins, though with the hold it would last nearer the typical one
    strokes = [1, 3, 1, 3, 1, 3, 1]
    X, starts, t = sawing(strokes, [40 if r == 1 else 44 for r in strokes], seed=1)
    _, reps = repetitions_of(X)
    assert len(reps) == len(strokes)
    assert np.abs(np.array([a for a, _ in reps] + [reps[-1][1]]) - [*starts, t]).max() <= 0.1 * FPS


def test_one_short_repetition_does_not_break_a_bout_of_varying_ones():
    # slices of two strokes, one of a single stroke, then one of three a little slower: 2.6 times as long as
    # the single one before it, 1.7 times the typical one; measured against the one before, the bout broke there
    strokes = [2, 2, 2, 1, 3, 2, 2]
    X, starts, t = sawing(strokes, [46 if r == 3 else 36 for r in strokes], seed=2)
    seg, reps = repetitions_of(X)
    assert len(reps) == len(strokes)
    assert len(set(seg.bouts[seg.repetitions > 0].tolist())) == 1
    assert np.abs(np.array([a for a, _ in reps] + [reps[-1][1]]) - [*starts, t]).max() <= 0.1 * FPS


@pytest.mark.parametrize("strokes", [[8, 6, 7, 8], [10, 12, 9]])
def test_nested_strokes_give_both_scales(strokes):
    # slices of many strokes: by default one repetition a slice, the unit people cut, starting at its reach;
    # a granularity finer than HCC+'s own gives a repetition at every stroke (and the reaches and returns)
    X, starts, t = sawing(strokes, [30] * len(strokes), seed=0)
    seg, reps = repetitions_of(X)
    assert len(reps) == len(strokes)
    assert np.abs(np.array([a for a, _ in reps] + [reps[-1][1]]) - [*starts, t]).max() <= 0.1 * FPS
    fine = seg.at(merge_angle=25.0)
    assert int((fine.repetitions > 0).sum()) == sum(strokes)
    # and back: the coarse reading is the default's, not a state the finer one left behind
    assert np.array_equal(fine.at(merge_angle=seg.settings.merge_angle).boundaries, seg.boundaries)


def test_a_bout_of_reaches_whose_strokes_change_kind_is_read_once_a_reach():
    # 23 repetitions of a reach, the strokes (one primitive whose kind changes with how many strokes it
    # holds) and the return: kind 5 comes back every few repetitions, and a run anchored on it, four long
    # repetitions that each hold most kinds, shares more kinds between repetitions than the reaches' run
    middles = [5, 8, 7, 5, 10, 10, 8, 7, 5, 9, 7, 10, 9, 5, 7, 9, 8, 5, 5, 10, 7, 9, 8]
    held = np.array([k for m in middles for k in (1, m, 0)])
    rng = np.random.default_rng(0)
    rows = np.concatenate([[0], np.cumsum(rng.integers(60, 90, size=len(held)))])
    edges = np.zeros(len(held) + 1)
    edges[[0, -1]] = np.inf
    P = rng.normal(size=(len(held), kinds.POINTS * 2))
    found = repetitions.bouts(held, rows, P, edges, np.zeros(len(held)))
    assert found == [[(3 * r, 3 * r + 3) for r in range(len(middles))]]


def test_stirring_at_an_even_speed_is_cut_once_a_turn_and_each_turn_is_a_loop():
    # twelve turns of a circle, each 0.8-1.2 s, never slowing: no rest or dip to cut at, yet twelve repetitions
    t = np.concatenate([np.linspace(k, k + 1, round(60 * d), endpoint=False)
                        for k, d in enumerate(1 + 0.2 * np.sin(np.arange(12)))])  # fmt: skip
    circle = np.column_stack([np.cos(2 * np.pi * t), np.sin(2 * np.pi * t), 0.3 * np.sin(4 * np.pi * t), 0 * t])
    X = np.vstack([np.repeat(circle[:1], 45, axis=0), circle, np.repeat(circle[:1], 45, axis=0)])
    X += np.random.default_rng(0).normal(scale=1e-3, size=X.shape)
    starts = 45 + np.flatnonzero(np.diff(np.floor(t)) > 0) + 1
    prim = core.segment(X, FPS)
    assert all(np.abs(prim.boundaries - s).min() <= 0.1 * FPS for s in starts)
    seg = prim.at(level="repetition")
    assert seg.repetition_count >= 11
    assert seg.loops[seg.repetitions > 0].all()
    # a hold's noise goes nowhere and comes back all the time: it is not cut into turns
    hold = np.random.default_rng(1).normal(scale=1e-3, size=(600, 4))
    assert core.segment(np.vstack([X, X[-1] + hold, X[::-1]]), FPS).boundaries.size <= 2 * prim.boundaries.size + 3


def test_a_fast_small_rhythm_keeps_its_own_components():
    # twelve large reaches, and among them four seconds of small beats at four beats a second in joints the
    # reaches never move: the beats hold a sliver of the take's variance, so the fewest components reaching
    # 80 % of it are the reaches' and the beats would be a hold; a rhythm that raises the cutoff keeps 80 % of
    # its own velocity in the components as well
    X, beat_rows = reaches_with_beats(1, 5, 4.0, lambda t: np.column_stack(
        [0 * t, 0 * t, 0 * t, 0.2 * np.sin(8 * np.pi * t), 0.1 * np.sin(8 * np.pi * t)]))  # fmt: skip
    seg = core.segment(X, FPS)
    a, b = beat_rows
    assert ((seg.boundaries > a) & (seg.boundaries < b)).sum() >= 12
    assert core.pca.reduce(core.lowpass.lowpass(X, FPS, 3.0, 5), 0.8).components < seg.components
    paper = core.segment(X, FPS, method="hcc")
    assert paper.components == core.pca.reduce(core.lowpass.lowpass(X, FPS, 3.0, 5), 0.8).components


@pytest.mark.parametrize("name", ["12_01", "131_02"])
def test_a_take_has_the_same_loops_at_120_and_at_60_fps(name: str) -> None:
    """Whether a repetition closes is read in seconds of its own motion, not frames: the same walk at half the
    frame rate has the same repetitions and the same loops (12_01 had 2 loops at 120 fps and 3 at 60)."""
    take = bvh.read(DATA / f"{name}.bvh")
    X = core.features.stack(take.bones())
    full = core.segment(X, take.fps, level="repetition")
    half = core.segment(X[::2], take.fps / 2, level="repetition")
    assert full.repetition_count == half.repetition_count >= 3
    assert full.loop_count == half.loop_count >= 1
    assert full.loops.tolist() == half.loops.tolist()


def test_kinds_do_not_change_with_the_body_s_heading_within_a_take(tmp_path):
    # 12_01, then the same walk facing 90 degrees to the left, as one take: read without the root's rotation
    # (the one column block that turns with the heading), both halves have the same kinds
    path = tmp_path / "12_01_turned.bvh"
    path.write_text(with_a_turned_copy((DATA / "12_01.bvh").read_text()))
    take = bvh.read(path)
    X = features.stack(take.bones())
    half = len(X) // 2

    def halves(seg: core.Segmentation) -> tuple[list[int], list[int]]:
        starts = np.array([a for a, _ in seg.segments])
        return seg.kinds[starts < half - 10].tolist(), seg.kinds[starts >= half + 10].tolist()

    first, second = halves(core.segment(X, take.fps, heading=range(4)))
    assert set(second) <= set(first) and len(set(second)) >= 3
    first, second = halves(core.segment(X, take.fps))  # with the root's rotation, the turned half is other kinds
    assert not set(second) & set(first)
    # and the gait cycles of both halves are one kind of repetition
    reps = core.segment(X, take.fps, heading=range(4), level="repetition")
    assert reps.repetition_count >= 4 and len(set(reps.kinds[reps.repetitions > 0].tolist())) == 1


def test_the_ten_forward_jumps_of_01_01_are_ten_repetitions_each_starting_with_a_foot_on_the_ground():
    # counted by foot height: runs of 4, 3 and 3 jumps, with turns between; read as the add-on reads it (the
    # kinds without the root's rotation, the mirror from the bones' names), every repetition starts where a
    # foot is down (within a fifth of its range above its lowest), none in the air
    from mocapseg.dev import kinematics

    path = DATA / "01_01.bvh"
    take = bvh.read(path)
    X = features.stack(take.bones())[1:]  # the first frame is the reference pose
    seg = core.segment(X, take.fps, level="repetition", heading=range(4),
                       mirror=core.mirror.of_columns(take.columns()))  # fmt: skip
    starts = np.array([a for (a, _), n in zip(seg.segments, seg.repetitions, strict=True) if n])
    assert len(starts) == 10
    feet, _ = kinematics.positions(path, ("LeftFoot", "RightFoot"))
    left, right = (kinematics.down(feet[f][1:, 1]) for f in feet)
    assert (left | right)[starts].all()
    assert (left & right)[starts].sum() >= 9  # at the tenth, coming out of a turn, the right foot lifts
