"""Planar geometry for obstacles: polygon validation and convex decomposition, the exact
ray-casting tests, and the differentiable signed distance between segments and convex
polygons."""

from .convex import ConvexPieces, convex_decomposition
from .distance import (
    SegmentDistance,
    nearest_piece,
    segment_distance,
    segment_distance_gradient,
)
from .raycast import points_in_polygon, segments_intersect_polygon

__all__ = [
    "ConvexPieces",
    "SegmentDistance",
    "convex_decomposition",
    "nearest_piece",
    "points_in_polygon",
    "segment_distance",
    "segment_distance_gradient",
    "segments_intersect_polygon",
]
