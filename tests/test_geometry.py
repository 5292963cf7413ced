"""Planar geometry against shapely and independent computations.

* Ray casting and the segment test agree with shapely exactly on random convex and non-convex
  polygons (hypothesis), away from boundary ties; boundary cases follow the documented rules.
* Signed distance: apart, shapely's distance; overlapping, the penetration depth computed
  independently as the distance from the origin to the boundary of the Minkowski difference
  (shapely); both to 1e-12 m. Its gradient against central differences.
* Convex decomposition: convex pieces whose union is the polygon (shapely, to 1e-12 area).
"""

from __future__ import annotations

import numpy as np
import pytest
import shapely
from hypothesis import assume, given
from hypothesis import strategies as st
from support import directional_difference

from planner.world.geometry import (
    ConvexPieces,
    convex_decomposition,
    points_in_polygon,
    segment_distance,
    segments_intersect_polygon,
)
from planner.world.geometry.polygon import is_convex


@st.composite
def polygons(draw, convex: bool | None = None):
    """A random simple polygon: star-shaped (random radii at sorted angles) or, when
    convex, the hull of random points; either orientation."""
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    kind = (
        draw(st.sampled_from(["convex", "star"]))
        if convex is None
        else ("convex" if convex else "star")
    )
    k = draw(st.integers(3, 12))
    if kind == "convex":
        pts = rng.uniform(-1, 1, (k + 3, 2))
        hull = shapely.MultiPoint(pts).convex_hull
        assume(hull.geom_type == "Polygon" and hull.area > 1e-3)
        v = np.asarray(hull.exterior.coords)[:-1]
    else:
        ang = np.sort(rng.uniform(0, 2 * np.pi, k))
        assume(np.min(np.diff(np.r_[ang, ang[0] + 2 * np.pi])) > 0.05)
        r = rng.uniform(0.3, 1.0, k)
        v = np.c_[r * np.cos(ang), r * np.sin(ang)] + rng.uniform(-0.2, 0.2, 2)
    if draw(st.booleans()):
        v = v[::-1]
    poly = shapely.Polygon(v)
    assume(poly.is_valid and poly.area > 1e-3)
    return v, rng


@given(polygons())
def test_point_in_polygon_matches_shapely(case):
    v, rng = case
    poly = shapely.Polygon(v)
    pts = rng.uniform(-1.5, 1.5, (400, 2))
    far = shapely.distance(shapely.points(pts), poly.exterior) > 1e-9
    ours = points_in_polygon(pts, v)
    ref = shapely.contains_xy(poly, pts[:, 0], pts[:, 1])
    np.testing.assert_array_equal(ours[far], ref[far])


@given(polygons())
def test_segment_intersection_matches_shapely(case):
    v, rng = case
    poly = shapely.Polygon(v)
    a = rng.uniform(-1.5, 1.5, (300, 2))
    b = a + rng.normal(scale=0.5, size=(300, 2))
    segs = shapely.linestrings(np.stack([a, b], axis=1))
    clear = shapely.distance(segs, poly.exterior) > 1e-9
    inside = shapely.contains(poly, segs)
    decided = clear | inside | (shapely.distance(segs, poly.exterior) == 0)
    ours = segments_intersect_polygon(a, b, v)
    ref = shapely.intersects(segs, poly)
    np.testing.assert_array_equal(ours[clear], ref[clear])
    assert np.all(ours[decided] == ref[decided])


def test_boundary_cases_follow_the_documented_rules():
    square = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    # Half-open crossing rule: left and bottom edges inside, right and top outside.
    on = np.array([[0.0, 0.5], [0.5, 0.0], [1.0, 0.5], [0.5, 1.0]])
    np.testing.assert_array_equal(points_in_polygon(on, square), [True, True, False, False])
    np.testing.assert_array_equal(points_in_polygon(on, square[::-1]), [True, True, False, False])
    # The segment test is closed: touching a vertex, running along an edge, ending on one.
    a = np.array([[1.0, 1.0], [-1.0, 0.0], [0.5, 2.0], [2.0, 2.0], [1.0, -1.0]])
    b = np.array([[2.0, 2.0], [2.0, 0.0], [0.5, 1.0], [3.0, 3.0], [1.0, 0.0]])
    np.testing.assert_array_equal(
        segments_intersect_polygon(a, b, square), [True, True, True, False, True]
    )


@given(polygons(convex=False))
def test_convex_decomposition_covers_the_polygon(case):
    v, _ = case
    pieces = convex_decomposition(v)
    poly = shapely.Polygon(v)
    assert 1 <= len(pieces) <= len(v) - 2
    union = shapely.union_all([shapely.Polygon(p) for p in pieces])
    assert abs(union.area - poly.area) <= 1e-12 * max(1.0, poly.area)
    assert union.symmetric_difference(poly).area <= 1e-12
    assert sum(shapely.Polygon(p).area for p in pieces) == pytest.approx(poly.area, rel=1e-12)
    for p in pieces:
        assert is_convex(p)
    if is_convex(v[::1] if shapely.Polygon(v).exterior.is_ccw else v[::-1]):
        assert len(pieces) == 1


def penetration_by_minkowski(a: np.ndarray, b: np.ndarray, piece: np.ndarray) -> float:
    """Penetration depth of segment ab into a convex piece, independently: the distance
    from the origin to the boundary of the Minkowski difference P - S, the convex hull of
    the piece's vertices less a and less b (shapely)."""
    diff = shapely.MultiPoint(np.vstack([piece - a, piece - b])).convex_hull
    return float(diff.exterior.distance(shapely.Point(0.0, 0.0)))


@given(polygons(convex=True))
def test_signed_distance_apart_and_overlapping(case):
    v, rng = case
    pieces = ConvexPieces.build([[v[::-1] if not shapely.Polygon(v).exterior.is_ccw else v]])
    poly = shapely.Polygon(v)
    a = rng.uniform(-1.5, 1.5, (60, 2))
    b = a + rng.normal(scale=0.6, size=(60, 2))
    sd = segment_distance(a, b, pieces, gradient=False).value[:, 0]
    segs = shapely.linestrings(np.stack([a, b], axis=1))
    ref = shapely.distance(segs, poly)
    apart = ref > 0
    np.testing.assert_allclose(sd[apart], ref[apart], rtol=0, atol=1e-12)
    for i in np.flatnonzero(~apart):
        assert -sd[i] == pytest.approx(penetration_by_minkowski(a[i], b[i], v), abs=1e-12)


@given(polygons(convex=False))
def test_signed_distance_gradient_matches_central_differences(case):
    v, rng = case
    pieces = ConvexPieces.build([convex_decomposition(v)])
    a = rng.uniform(-1.5, 1.5, (80, 2))
    b = a + rng.normal(scale=0.6, size=(80, 2))
    sd = segment_distance(a, b, pieces)
    h = 1e-7
    for grad, moving in ((sd.grad_a, "a"), (sd.grad_b, "b")):
        for c in range(2):
            d = np.zeros(2)
            d[c] = 1.0

            def value(s, moving=moving, d=d):
                shift = s * d
                ends = (a + shift, b) if moving == "a" else (a, b + shift)
                return segment_distance(*ends, pieces, gradient=False).value

            fd = directional_difference(value, 0.0, 1.0, h)
            fwd = (value(h) - value(0.0)) / h
            bwd = (value(0.0) - value(-h)) / h
            # Piecewise smooth: a pair whose nearest feature (or axis) switches within h
            # shows one-sided differences that disagree by O(1); every other pair must
            # agree with the gradient to 1e-6 (truncation ~ h^2, round-off ~ 1e-16 / h).
            kink = np.abs(fwd - bwd) > 1e-4
            bad = (np.abs(fd - grad[..., c]) > 1e-6) & ~kink
            assert not bad.any(), f"d/d{moving}[{c}]: {int(bad.sum())} pairs disagree"
            assert kink.mean() < 0.01
