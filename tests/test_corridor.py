"""The segment-assigned corridor of polyline paths: every node on one segment in order, each
corner passed at its node, and the property the formulation rests on: tips that satisfy the
node rows have every chord between consecutive nodes inside the corridor (checked with
shapely, independently of the rows' code)."""

from __future__ import annotations

import itertools

import numpy as np
import shapely
from hypothesis import given
from hypothesis import strategies as st

from planner import PolylinePath
from planner.nlp.constraints.corridor import (
    SegmentCorridor,
    SegmentHeading,
    corner_nodes,
    default_corner_times,
    node_segments,
)


def test_nodes_take_their_segments_in_order():
    seg, corner = node_segments(8, np.array([3, 5]))
    assert seg.tolist() == [0, 0, 0, 1, 1, 2, 2, 2]
    assert np.flatnonzero(corner).tolist() == [3, 5]


def test_corner_nodes_are_distinct_and_inside():
    path = PolylinePath([[0, 0], [1, 0], [1, 1e-3], [2, 0]])
    times = np.linspace(0, 1, 11)
    nodes = corner_nodes(path, times, default_corner_times(path, 1.0))
    assert np.all(np.diff(nodes) > 0) and nodes[0] >= 1 and nodes[-1] <= 9


def test_each_heading_pair_uses_the_segment_it_shares():
    path = PolylinePath([[0, 0], [1, 0], [1, 1]])
    h = SegmentHeading(path, np.array([2]), 5)
    # pairs (0,1), (1,2) on the first segment (+x), (2,3), (3,4) on the second (+y)
    np.testing.assert_allclose(h.tangent, [[1, 0], [1, 0], [0, 1], [0, 1]])


@given(
    st.integers(0, 2**32 - 1),
    st.floats(np.pi / 3, 2 * np.pi / 3),
    st.integers(6, 30),
)
def test_chords_between_feasible_nodes_stay_in_the_corridor(seed, corner, M):
    """Random tips, each within tol of its node's segment (or of the corner at the corner
    node): every chord between consecutive tips is within tol of the polyline."""
    rng = np.random.default_rng(seed)
    tol = 1e-2
    pts = np.array([[0.0, 0.0], [1.0, 0.0], [1.0 + np.cos(np.pi - corner), np.sin(corner)]])
    path = PolylinePath(pts)
    k = int(rng.integers(1, M - 1))
    rows = SegmentCorridor(path, tol, np.array([k]), M)
    # A point on each node's segment, pushed off by up to tol in a random direction.
    u = rng.uniform(0, 1, M)
    foot = rows.a + u[:, None] * (rows.b - rows.a)
    ang = rng.uniform(0, 2 * np.pi, M)
    tips = foot + rng.uniform(0, tol, M)[:, None] * np.stack([np.cos(ang), np.sin(ang)], axis=1)
    d = tips - rows.feet(tips)
    assert np.all(np.sum(d * d, axis=1) <= tol**2 * (1 + 1e-12))
    line = shapely.LineString(pts)
    for a, b in itertools.pairwise(tips):
        chord = shapely.LineString([a, b])
        # the chord's farthest point from the polyline (a convex function along the chord
        # on each piece: sampled finely)
        far = max(
            line.distance(chord.interpolate(s, normalized=True)) for s in np.linspace(0, 1, 41)
        )
        assert far <= tol * (1 + 1e-9)
