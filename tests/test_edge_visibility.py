"""The vector export's two visibility tests, each alone (server/render/vector/visibility.py):
an edge sample against the depth at its pixel's centre, raised by its own face's slope, and an
outline sample against the farthest depth within a pixel."""

from __future__ import annotations

import numpy as np

from server.render.vector.visibility import DEPTH_EPSILON, centre_visible, outline_visible

NO_FACE = (np.zeros((1, 2)), np.zeros((1, 2)), np.zeros((1, 2)))  # side, reach, rise


def centre(scene: float, *, depth: float = 0.5, faces=NO_FACE, at=(5.5, 5.5)) -> bool:
    """One sample of the edge (0, 5) -> (10, 5) at window depth ``depth``."""
    side, reach, rise = faces
    return bool(
        centre_visible(
            np.array([at]), np.array([[0.0, 5.0]]), np.array([[10.0, 5.0]]),
            np.array([depth]), np.array([depth]), side, reach, rise, np.array([scene]),
        )[0]
    )  # fmt: skip


def test_the_centre_test_compares_the_edge_with_the_scene_at_the_pixel_centre():
    assert centre(0.5)  # on the surface it lies on
    assert centre(0.5 - DEPTH_EPSILON / 2)  # within the tolerance
    assert not centre(0.45)  # something nearer covers it
    assert centre(0.9)


def test_the_centre_test_follows_the_edges_own_face_toward_the_centre():
    # The centre 0.5 px above the edge (+y: the side with cross > 0); the face there falls
    # toward the eye by 0.02 a pixel for up to 2 px: at the centre the face lies 0.01 nearer.
    toward = (np.array([[1.0, 0.0]]), np.array([[2.0, 0.0]]), np.array([[0.02, 0.0]]))
    assert not centre(0.49, at=(5.0, 5.5))
    assert centre(0.49, at=(5.0, 5.5), faces=toward)
    # The same face on the other side of the edge does not lift a centre above it.
    away = (np.array([[-1.0, 0.0]]), *toward[1:])
    assert not centre(0.49, at=(5.0, 5.5), faces=away)


def test_the_outline_test_takes_the_farthest_depth_within_a_pixel():
    depth = np.full((5, 5), 0.3)
    depth[2, 3] = 0.8  # behind the surface's end, one pixel to the right
    ix, iy = np.array([2, 0]), np.array([2, 0])
    d = np.array([0.6, 0.6])
    seen = outline_visible(d, 0.0, depth, ix, iy)
    assert seen.tolist() == [True, False]  # beside the far pixel; nowhere near it
    assert outline_visible(np.array([0.9]), 0.0, depth, ix[:1], iy[:1]).tolist() == [False]
    assert outline_visible(np.array([0.9]), 0.2, depth, ix[:1], iy[:1]).tolist() == [True]
