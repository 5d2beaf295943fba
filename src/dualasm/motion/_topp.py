"""Time-optimal timing along fixed paths: the fastest times at which the robot passes a path's
waypoints, starting and ending at rest, with every joint within its velocity and acceleration
limits (the phase-plane reachability of TOPP-RA, Pham & Pham 2018, in closed form for box
limits, one pass over the waypoints for every path at once).

The path is parametrised by its chord length s; at each waypoint the joints' derivatives q'(s)
and q''(s) are finite differences. The state is x = (ds/dt)^2 and on each interval the control
u = d^2s/dt^2 is constant: x_{k+1} = x_k + 2 h_k u_k. A joint's acceleration q' u + q'' x lies
within +-a, so u within -A - B x .. A - B x (A = a / |q'|, B = q'' / q'). A backward pass finds
the largest x at each waypoint from which the path can still stop at its end, a forward pass
goes as fast as that allows. The waypoints stay where they are: only their times change."""

from __future__ import annotations

import numpy as np

from ..geometry import Array
from ._timing import densify, time_path

#: A joint whose derivative along the path is smaller than this is still there [rad/rad].
_STILL = 1e-9
#: Stands for "no bound" in the passes (finite, so that 0 * it is 0).
_FREE = 1e30


def time_optimal(
    paths: list[Array], velocity: Array, acceleration: float, max_step: float
) -> list[tuple[Array, Array]]:
    """Per path of straight stretches ``(k, d)``: times ``(m,)`` [s] from 0 and waypoints
    ``(m, d)`` at most ``max_step`` apart, the fastest at which each joint stays within
    ``velocity (d,)`` [rad/s] and ``acceleration`` [rad/s^2] (at rest at both ends), as the
    waypoints' finite differences measure them."""
    dense = [densify(p, max_step) for p in paths]
    if not dense:
        return []
    velocity = np.broadcast_to(np.asarray(velocity, dtype=float), dense[0].shape[1:])
    moving = [_distinct(q) for q in dense]
    distinct = [q[keep] for q, keep in zip(dense, moving, strict=True)]
    found = _phase_plane(distinct, velocity, acceleration)
    out = []
    for path, q, keep, t in zip(paths, dense, moving, found, strict=True):
        times = np.zeros(len(q))
        times[keep] = t
        times = np.maximum.accumulate(times)  # a repeated waypoint: the time of the one before
        times = rescaled(times, q, velocity, acceleration)
        if times[-1] > _rest_duration(path, velocity, acceleration):  # never slower than stopping
            times = time_path(path, velocity, acceleration, max_step)[0]
        out.append((times, q))
    return out


def _rest_duration(path: Array, velocity: Array, acceleration: float) -> float:
    """How long :func:`time_path` takes along ``path`` (a trapezoid on each stretch) [s]."""
    step = np.abs(np.diff(np.asarray(path, dtype=float), axis=0))
    step = step[np.any(step > 0, axis=1)]
    if not len(step):
        return 0.0
    v = np.min(velocity / np.maximum(step, 1e-12), axis=1)  # stretch fractions per second
    a = np.min(acceleration / np.maximum(step, 1e-12), axis=1)
    ramp = v * v / a
    triangle = 2.0 * np.sqrt(1.0 / a)
    trapezoid = 2.0 * v / a + (1.0 - ramp) / v
    return float(np.sum(np.where(ramp >= 1.0, triangle, trapezoid)))


def rescaled(times: Array, q: Array, velocity: Array, acceleration: float) -> Array:
    """``times`` stretched just enough that the waypoints' finite-difference speeds and
    accelerations (at rest before and after) stay within the limits."""
    speed, accel = _excess(times, q, velocity, acceleration)
    stretch = max(1.0, float(np.max(speed, initial=0.0)), float(np.sqrt(np.max(accel, initial=0.0))))
    return times[0] + (times - times[0]) * stretch


#: Rounds that slow the waypoints where the finite differences still exceed the acceleration
#: limit (sharp corners); what remains is taken out by stretching the whole path's times.
_ROUNDS = 6
#: ... where they exceed it by more than this share (less is stretched away at once).
_SLACK = 0.02


def _excess(times: Array, q: Array, velocity: Array, acceleration: float) -> tuple[Array, Array]:
    """Per interval the largest joint speed over its limit ``(m - 1,)``, and per waypoint the
    largest joint acceleration over the limit ``(m,)`` (ratios), by finite differences with the
    path at rest before its start and after its end (zero-length intervals are skipped)."""
    dt, step = np.diff(times), np.diff(q, axis=0)
    ok = dt > 0
    v = np.zeros_like(step)
    v[ok] = step[ok] / dt[ok, None]
    speed = np.max(np.abs(v) / velocity, axis=1, initial=0.0)
    still = np.zeros((1, q.shape[1]))
    vs = np.vstack([still, v[ok], still])
    spans = np.r_[0.0, dt[ok], 0.0]
    mid = 0.5 * (spans[:-1] + spans[1:])
    a = np.max(np.abs(np.diff(vs, axis=0)), axis=1, initial=0.0) / np.maximum(mid, 1e-300) / acceleration
    accel = np.zeros(len(q))
    accel[np.flatnonzero(np.r_[True, ok])] = a[: int(ok.sum()) + 1]
    return speed, accel


def _distinct(q: Array) -> np.ndarray:
    """``(m,) bool``: the waypoints that differ from the one before (the first always)."""
    return np.r_[True, np.any(np.diff(q, axis=0) != 0.0, axis=1)]


def _phase_plane(paths: list[Array], velocity: Array, acceleration: float) -> list[Array]:
    """Times ``(m,)`` for paths of distinct waypoints ``(m, d)``, all passed at once; then the
    paths whose finite differences exceed the limit at some waypoint again, with that
    waypoint's state lowered, for :data:`_ROUNDS` rounds."""
    n = max((len(p) for p in paths), default=0)
    if n < 2:
        return [np.zeros(len(p)) for p in paths]
    # each path's bounds over the joints it moves only, padded with free columns to the most
    moves = [np.flatnonzero(np.ptp(p, axis=0) > 0) if len(p) else np.zeros(0, dtype=int) for p in paths]
    width = max(1, *(len(c) for c in moves))
    padded = [
        _padded(p[:, c], n, velocity[c], acceleration, width) for p, c in zip(paths, moves, strict=True)
    ]
    h, A, B, mvc = (np.stack(x) for x in zip(*padded, strict=True))
    rows = np.arange(len(paths))
    times = np.zeros((len(paths), n))
    for _ in range(_ROUNDS):
        span = slice(n - max(len(paths[r]) for r in rows), n)  # the longest of these paths
        x = np.zeros((len(rows), n))
        x[:, span] = _passes(h[rows, span.start : n - 1], A[rows, span], B[rows, span], mvc[rows, span])
        times[rows] = _times(h[rows], x)
        again = []
        for r, x_r in zip(rows, x, strict=True):
            if _slowed(mvc[r], x_r, times[r], paths[r], velocity, acceleration):
                again.append(r)
        if not again:
            break
        rows = np.array(again)
    return [t[n - len(p) :] - t[n - len(p)] for t, p in zip(times, paths, strict=True)]


def _slowed(mvc: Array, x: Array, times: Array, path: Array, velocity: Array, acceleration: float) -> bool:
    """Lower the bound ``mvc`` (padded, in place) around the waypoints where the path's finite
    differences exceed the acceleration limit, by how much they do; whether there were any."""
    n, m = len(mvc), len(path)
    _, accel = _excess(times[n - m :], path, velocity, acceleration)
    over = np.flatnonzero(accel > 1.0 + _SLACK)
    if not len(over):
        return False
    ratio = np.ones(m)  # the waypoint and its neighbours: their intervals' speeds
    for shift in (-1, 0, 1):
        np.maximum.at(ratio, np.clip(over + shift, 0, m - 1), accel[over])
    lower = np.flatnonzero(ratio > 1.0)
    mvc[n - m + lower] = np.minimum(mvc[n - m + lower], x[n - m + lower] / ratio[lower])
    return True


def _passes(h: Array, A: Array, B: Array, mvc: Array) -> Array:
    """The states ``x (r, n)`` for ``r`` padded paths: the backward pass finds the largest x at
    each waypoint from which the end can still be reached at rest, the forward pass goes as
    fast as the limits and that bound allow. (Waypoint-major copies, so that each step reads
    one contiguous block.)"""
    r, n = mvc.shape
    slope = 1.0 - 2.0 * h[:, :, None] * B[:, :-1]  # x (1 - 2 h B) <= K_next + 2 h A
    inv = np.where(slope > 0, 1.0 / np.where(slope > 0, slope, 1.0), 0.0)
    gain = np.ascontiguousarray(inv.transpose(1, 0, 2))
    offset = np.ascontiguousarray(
        np.where(slope > 0, 2.0 * h[:, :, None] * A[:, :-1] * inv, _FREE).transpose(1, 0, 2)
    )
    bound = np.ascontiguousarray(mvc.T)
    K = np.zeros((n, r))
    for k in range(n - 2, -1, -1):
        K[k] = np.minimum(bound[k], (K[k + 1, :, None] * gain[k] + offset[k]).min(axis=1))
    At, Bt, step = (
        np.ascontiguousarray(A.transpose(1, 0, 2)),
        np.ascontiguousarray(B.transpose(1, 0, 2)),
        2.0 * h.T,
    )
    x = np.zeros((n, r))
    for k in range(n - 1):
        u = (At[k] - Bt[k] * x[k, :, None]).min(axis=1)
        x[k + 1] = np.minimum(np.maximum(x[k] + step[k] * u, 0.0), K[k + 1])
    return x.T


def _times(h: Array, x: Array) -> Array:
    """Times ``(r, n)`` from 0 of the waypoints of padded paths with states ``x``: constant
    d^2s/dt^2 on each interval, so it takes 2 h / (sqrt(x_k) + sqrt(x_k+1))."""
    root = np.sqrt(x)
    pace = root[:, :-1] + root[:, 1:]
    dt = np.where(h > 0, 2.0 * h / np.where(pace > 0, pace, 1.0), 0.0)
    return np.concatenate([np.zeros((len(x), 1)), np.cumsum(dt, axis=1)], axis=1)


def _padded(
    q: Array, n: int, velocity: Array, acceleration: float, width: int
) -> tuple[Array, Array, Array, Array]:
    """For one path of ``m`` distinct waypoints ``(m, d)``, padded in front to ``n``: interval
    lengths ``h (n - 1,)``, the bounds' terms ``A, B (n, width)`` (columns past ``d`` free) and
    the largest state each waypoint allows by itself, ``mvc (n,)`` (0 in the padding and at
    both ends)."""
    m, d = q.shape
    h = np.zeros(n - 1)
    A, B, mvc = np.full((n, width), _FREE), np.zeros((n, width)), np.zeros(n)
    if m < 2 or d == 0:
        return h, A, B, mvc
    step = np.diff(q, axis=0)
    hm = np.linalg.norm(step, axis=1)
    dq, ddq = _derivatives(q, hm)
    moving = np.abs(dq) > _STILL
    a_, b_ = np.full((m, d), _FREE), np.zeros((m, d))
    a_[moving] = acceleration / np.abs(dq[moving])
    b_[moving] = ddq[moving] / dq[moving]
    with np.errstate(divide="ignore"):
        speed = np.where(moving, (velocity / np.maximum(np.abs(dq), _STILL)) ** 2, np.inf)
        still = np.where(~moving & (np.abs(ddq) > 0), acceleration / np.abs(ddq), np.inf)
    # some u is allowed by every joint: -A_i - B_i x <= A_j - B_j x for every pair
    gap = b_[:, None, :] - b_[:, :, None]  # B_j - B_i
    room = a_[:, :, None] + a_[:, None, :]
    pairs = np.where(gap > 0, room / np.where(gap > 0, gap, 1.0), np.inf)
    own = np.minimum(np.minimum(speed.min(axis=1), still.min(axis=1)), pairs.min(axis=(1, 2)))
    own[[0, -1]] = 0.0
    h[n - m :] = hm
    A[n - m :, :d], B[n - m :, :d], mvc[n - m :] = a_, b_, np.minimum(own, _FREE)
    return h, A, B, mvc


def _derivatives(q: Array, h: Array) -> tuple[Array, Array]:
    """q'(s) and q''(s) ``(m, d)`` at waypoints ``q (m, d)`` with chord lengths ``h (m - 1,)``
    between them: three-point differences inside, the end stretches' directions at the ends."""
    chord = np.diff(q, axis=0) / h[:, None]
    dq = np.empty_like(q)
    ddq = np.zeros_like(q)
    dq[0], dq[-1] = chord[0], chord[-1]
    if len(q) > 2:
        h0, h1 = h[:-1, None], h[1:, None]
        dq[1:-1] = (h1 * chord[:-1] + h0 * chord[1:]) / (h0 + h1)
        ddq[1:-1] = 2.0 * (chord[1:] - chord[:-1]) / (h0 + h1)
    return dq, ddq
