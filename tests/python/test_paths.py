"""aloa.paths: SPEC §5 closed forms and exact derivatives."""

from __future__ import annotations

import math

import numpy as np
import pytest

import aloa

START = np.array([0.1, -0.2, 1.0])


def test_circle_matches_spec_closed_form():
    path = aloa.paths.circle(radius=0.2, tilt=math.pi / 6, duration=10.0)
    assert path.kind == "circle" and path.duration == 10.0
    for t in (0.0, 1.3, 5.0, 8.8, 10.0, 12.0):
        phi = 2 * math.pi * math.sin(math.pi * min(t, 10.0) / 20.0) ** 2
        u, v = 0.2 * math.cos(phi) - 0.2, 0.2 * math.sin(phi)
        r, _, _ = path.evaluate(t, START)
        tau = math.pi / 6
        np.testing.assert_allclose(
            r, START + np.array([u, v * math.cos(tau), v * math.sin(tau)]), atol=1e-14
        )


@pytest.mark.parametrize(
    "path",
    [
        aloa.paths.circle(),
        aloa.paths.tricuspid(a=0.05),
        aloa.paths.rhodonea(a=0.06, k=2),
        aloa.paths.waypoints([[0.1, 0, 0], [0.1, 0.1, 0.05], [0, 0.1, 0]], duration=4.0),
    ],
    ids=lambda p: p.kind,
)
def test_derivatives_match_central_differences(path):
    h = 1e-5
    for t in np.linspace(0.3, path.duration - 0.3, 7):
        _, dr, ddr = path.evaluate(t, START)
        rp, drp, _ = path.evaluate(t + h, START)
        rm, drm, _ = path.evaluate(t - h, START)
        np.testing.assert_allclose(dr, (rp - rm) / (2 * h), atol=1e-8)
        np.testing.assert_allclose(ddr, (drp - drm) / (2 * h), atol=1e-7)


@pytest.mark.parametrize("name", aloa.paths.NAMES)
def test_paper_paths_start_and_end_at_rest_at_the_start_point(name):
    path = aloa.paths.named(name)
    for t in (0.0, path.duration):
        r, dr, ddr = path.evaluate(t, START)
        np.testing.assert_allclose(r, START, atol=1e-12)
        np.testing.assert_allclose(dr, 0.0, atol=1e-12)
    r, dr, ddr = path.sample(np.linspace(0, 10, 11), START)
    assert r.shape == dr.shape == ddr.shape == (11, 3)


def test_waypoints_pass_through_their_points():
    pts = np.array([[0.1, 0.0, 0.0], [0.1, 0.1, 0.0]])
    path = aloa.paths.waypoints(pts, duration=2.0)
    r, _, _ = path.evaluate(2.0, START)
    np.testing.assert_allclose(r, START + pts[-1], atol=1e-12)
    assert "waypoints" in repr(path)
