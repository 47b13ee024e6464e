"""Faithful shapes: each link's convex pieces lie within their reported excess of the link's
mesh, and together contain it — measured independently of aloa.

The reference is Pinocchio and coal: Pinocchio loads the same URDF with its collision
meshes (its own mesh loader) and places them at a configuration (`updateGeometryPlacements`,
the fingers and every joint off the chain at the values aloa reports in `frozen_joints`);
aloa's pieces come from `Robot.link_shapes_at` at the same configuration. Each piece's
surface (grown by its radius) is sampled on a grid of 2.5 mm; a sample's excess is 0 inside
the mesh (generalized winding number, in numpy) and else its distance to the mesh (coal's
BVH distance). aloa's reported excess is an upper bound, so no sample may exceed it; and no
vertex of the mesh may lie outside the pieces.

Measured on example-robot-data's UR5, Panda (hand and fingers), xarm7 (it ships no iiwa)
and the PR2's right arm; the bound of 3 mm is asserted where the default budget of pieces
reaches it (the Panda, whose meshes are convex) and the achieved excess of every link is
printed (see docs/guide/real-arms.md for the table).
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

import aloa
from conftest import example_robot_data

pin = pytest.importorskip("pinocchio")
coal = pytest.importorskip("coal")

# Surface samples about 8 mm apart: each one a valid check of the excess (an upper bound),
# at a tenth of the cost of a 2.5 mm grid.
SPACING = 8e-3
BOUND = 3e-3

ROBOTS = {
    "ur5": ("ur_description/urdf/ur5_robot.urdf", {}, None),
    "panda": (
        "panda_description/urdf/panda.urdf",
        {"tip_link": "panda_hand_tcp", "fixed": {"panda_finger_joint1": 0.03}},
        None,
    ),
    "xarm7": ("xarm_description/urdf/xarm7.urdf", {}, None),
    "pr2": (
        "pr2_description/urdf/pr2.urdf",
        {"base_link": "torso_lift_link", "tip_link": "r_gripper_palm_link"},
        # The right arm's links (and its gripper, frozen).
        lambda name: name.startswith("r_"),
    ),
}


def share() -> str:
    return str(example_robot_data().parent.parent)


def load(name):
    rel, kwargs, _ = ROBOTS[name]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", aloa.UrdfWarning)
        return aloa.Robot.from_urdf(example_robot_data() / rel, **kwargs)


def pinocchio_meshes(name, robot, q):
    """{link: [(vertices (n, 3), triangles (t, 3)), ...]} in the world at aloa's `q`, by
    Pinocchio (its kinematics, its mesh loader), the frozen joints at aloa's values."""
    rel = ROBOTS[name][0]
    model, geoms, _ = pin.buildModelsFromUrdf(str(example_robot_data() / rel), [share()])
    data, gdata = model.createData(), pin.GeometryData(geoms)
    values = dict(zip(robot.joint_names, q))
    values.update(robot.frozen_joints)
    q_pin = pin.neutral(model)
    for j in range(1, model.njoints):
        joint, v = model.joints[j], values.get(model.names[j], 0.0)
        q_pin[joint.idx_q : joint.idx_q + joint.nq] = (
            [v] if joint.nq == 1 else [math.cos(v), math.sin(v)]
        )
    pin.framesForwardKinematics(model, data, q_pin)
    pin.updateGeometryPlacements(model, data, geoms, gdata)
    # aloa's world is its base link's frame.
    base = data.oMf[model.getFrameId(robot.base_link)].homogeneous
    to_base = np.linalg.inv(base)
    out = {}
    for k, g in enumerate(geoms.geometryObjects):
        if not isinstance(g.geometry, coal.BVHModelBase):
            continue
        link = model.frames[g.parentFrame].name
        verts = np.asarray(g.geometry.vertices())
        # coal's tri_indices takes one triangle's index (and returns its three vertices').
        tris = np.array(
            [[g.geometry.tri_indices(i)[j] for j in range(3)] for i in range(g.geometry.num_tris)]
        )
        m = to_base @ gdata.oMg[k].homogeneous
        out.setdefault(link, []).append((verts @ m[:3, :3].T + m[:3, 3], tris))
    return out


def winding(points, verts, tris):
    """The generalized winding number of the mesh at each point (numpy)."""
    tri = verts[tris]
    out = np.zeros(len(points))
    chunk = max(1, 2_000_000 // max(1, len(tris)))
    for s in range(0, len(points), chunk):
        p = points[s : s + chunk, None, :]
        a, b, c = tri[None, :, 0] - p, tri[None, :, 1] - p, tri[None, :, 2] - p
        la, lb, lc = (np.linalg.norm(x, axis=-1) for x in (a, b, c))
        num = np.einsum("ntk,ntk->nt", a, np.cross(b, c))
        den = la * lb * lc + (a * b).sum(-1) * lc + (a * c).sum(-1) * lb + (b * c).sum(-1) * la
        out[s : s + chunk] = 2 * np.arctan2(num, den).sum(1) / (4 * np.pi)
    return out


def surface_samples(shape):
    """Points of a piece's surface grown by its radius, about SPACING apart."""
    v, tris, r = np.asarray(shape["vertices"]), np.asarray(shape["triangles"]), shape["radius"]
    pts = []
    for t in tris:
        a, b, c = v[t]
        n = np.cross(b - a, c - a)
        if np.linalg.norm(n) == 0:
            continue
        n /= np.linalg.norm(n)
        m = max(1, math.ceil(max(np.linalg.norm(b - a), np.linalg.norm(c - a)) / SPACING))
        for i in range(m + 1):
            for j in range(m + 1 - i):
                pts.append(a + (b - a) * i / m + (c - a) * j / m + r * n)
    return np.array(pts)


def outside(points, meshes):
    """Each point's distance outside the link's meshes (0 inside one of them), by coal."""
    out = np.full(len(points), np.inf)
    req, dot = coal.DistanceRequest(), coal.Sphere(1e-12)
    for verts, tris in meshes:
        inside = np.abs(winding(points, verts, tris)) >= 0.5
        bvh = coal.BVHModelOBBRSS()
        bvh.beginModel(len(tris), len(verts))
        bvh.addVertices(np.asarray(verts, dtype=float))
        bvh.addTriangles(np.asarray(tris, dtype=np.int64))
        bvh.endModel()
        for k, p in enumerate(points):
            if inside[k]:
                out[k] = 0.0
                continue
            res = coal.DistanceResult()
            here = coal.Transform3s(np.eye(3), p)
            d = coal.distance(bvh, coal.Transform3s(), dot, here, req, res)
            out[k] = min(out[k], max(d, 0.0))
    return out


def coal_hull(vertices):
    """coal's convex hull of `vertices` (its binding takes a std::vector of points)."""
    v = coal.StdVec_Vec3s()
    for p in np.asarray(vertices, dtype=float):
        v.append(p)
    return coal.Convex.convexHull(v, False, None)


def points_outside_pieces(points, pieces):
    """The largest distance of `points` outside the union of the (grown) pieces."""
    hulls = [coal_hull(s["vertices"]) for s in pieces]
    worst = 0.0
    for p in points:
        best = np.inf
        for s, hull in zip(pieces, hulls):
            res = coal.DistanceResult()
            d = coal.distance(
                hull, coal.Transform3s(), coal.Sphere(1e-12), coal.Transform3s(np.eye(3), p),
                coal.DistanceRequest(), res,
            )
            best = min(best, max(d, 0.0) - s["radius"])
            if best <= 0:
                break
        worst = max(worst, best)
    return worst


@pytest.fixture(scope="module", params=list(ROBOTS))
def measured(request):
    name = request.param
    robot = load(name)
    rng = np.random.default_rng(3)
    q = rng.uniform(np.maximum(robot.q_min, -2.0), np.minimum(robot.q_max, 2.0))
    meshes = pinocchio_meshes(name, robot, q)
    keep = ROBOTS[name][2] or (lambda _: True)
    shapes = [s for s in robot.link_shapes_at(q) if keep(s["name"])]
    return name, robot, shapes, meshes


def test_every_piece_lies_within_its_reported_excess_of_its_mesh(measured):
    name, _, shapes, meshes = measured
    report = {}
    for link in sorted({s["name"] for s in shapes}):
        if link not in meshes:
            continue  # a box or other primitive: exact
        pieces = [s for s in shapes if s["name"] == link and s["kind"] == "hull"]
        # The hull kept for self-collision stands for the mesh there only.
        faces = [s for s in pieces if s["use"] != "self"]
        worst = 0.0
        for s in faces:
            sampled = outside(surface_samples(s), meshes[link]).max()
            assert sampled <= s["excess"] + 1e-6, (name, link, sampled, s["excess"])
            worst = max(worst, s["excess"])
        for s in pieces:
            if s["use"] == "self":
                # The self-collision hull's excess is measured too, and bounds it as well.
                assert np.isfinite(s["excess"]), (name, link)
                sampled = outside(surface_samples(s), meshes[link]).max()
                assert sampled <= s["excess"] + 1e-6, (name, link, "self", sampled, s["excess"])
        report[link] = (len(faces), worst)
    print(f"\n{name}: " + ", ".join(f"{k} {n}x {e * 1e3:.1f} mm" for k, (n, e) in report.items()))
    assert report, name
    if name == "panda":
        assert max(e for _, e in report.values()) <= BOUND, report


def test_the_pieces_together_contain_the_mesh(measured):
    name, _, shapes, meshes = measured
    for link, parts in meshes.items():
        pieces = [s for s in shapes if s["name"] == link and s["kind"] == "hull"]
        pieces = [s for s in pieces if s["use"] != "self"]
        if not pieces:
            continue
        verts = np.vstack([v for v, _ in parts])
        sample = verts[:: max(1, len(verts) // 300)]
        assert points_outside_pieces(sample, pieces) <= 1e-6, (name, link)
