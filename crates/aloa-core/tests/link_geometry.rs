//! Link shapes: the paper's segments follow the chain points, radii shrink distances by
//! exactly the radius, and URDF collision cylinders/spheres become capsules in the right
//! place, usable by the controller.

use aloa_core::distance::{Capsule, DistanceData, LinkShape};
use aloa_core::kinematics::forward_kinematics;
use aloa_core::{
    placed, update_placements, AloaError, Controller, ControllerSettings, KinematicsData,
    LinkGeometry, Robot, Scene,
};
use nalgebra::{DVector, Point3, Vector3};

/// The paper's scheme (these tests are about its eq. 13, fallbacks and braking; the
/// default is `cbf`).
fn paper_scheme() -> ControllerSettings {
    ControllerSettings {
        scheme: aloa_core::Scheme::Aloa,
        ..ControllerSettings::default()
    }
}

/// The link shapes at `q`, by the library's one placement step.
fn placed_at(robot: &Robot, links: &LinkGeometry, q: &DVector<f64>) -> Vec<LinkShape> {
    let mut data = KinematicsData::new(robot);
    let dq = DVector::zeros(robot.dof());
    forward_kinematics(robot, &mut data, q.as_view(), dq.as_view());
    placed(links, &data).unwrap()
}

fn capsules(robot: &Robot, links: &LinkGeometry, q: &DVector<f64>) -> Vec<Capsule> {
    placed_at(robot, links, q)
        .iter()
        .map(|s| *s.as_capsule().expect("capsules"))
        .collect()
}

#[test]
fn paper_segments_join_consecutive_chain_points() {
    let robot = Robot::pa10();
    let q = DVector::from_row_slice(&[0.3, -0.5, 0.7, 1.2, -0.4, 0.9, -1.1, 0.6]);
    let links = LinkGeometry::segments(&robot);
    assert_eq!(links.len(), 4);
    assert_eq!(links.names(), ["link 1", "link 2", "link 3", "link 4"]);
    let caps = capsules(&robot, &links, &q);
    // SPEC §3 test vectors at this configuration: elbow, wrist, joint 8, tip.
    let pts = [
        [0.0, 0.0, 0.0],
        [-0.206106, -0.063756, 0.394912],
        [-0.078981, 0.289822, 0.724794],
        [0.149950, 0.451013, 0.727610],
        [0.220416, 0.637860, 0.716525],
    ];
    for (k, c) in caps.iter().enumerate() {
        assert!(
            (c.a.coords - Vector3::from(pts[k])).amax() < 1e-6,
            "link {k} start"
        );
        assert!(
            (c.b.coords - Vector3::from(pts[k + 1])).amax() < 1e-6,
            "link {k} end"
        );
        assert_eq!(c.radius, 0.0);
    }
}

#[test]
fn a_radius_reduces_every_distance_by_exactly_that_radius() {
    let robot = Robot::pa10();
    let scene = Scene::paper_point();
    let q = robot.home().clone();
    let thin = placed_at(&robot, &LinkGeometry::segments(&robot), &q);
    let radii = [0.01, 0.02, 0.03, 0.04];
    let thick = placed_at(
        &robot,
        &LinkGeometry::segments(&robot).with_radii(&radii).unwrap(),
        &q,
    );
    let mut a = DistanceData::new(4, &scene);
    let mut b = DistanceData::new(4, &scene);
    a.compute(&scene, &thin, f64::INFINITY).unwrap();
    b.compute(&scene, &thick, f64::INFINITY).unwrap();
    for (pa, pb) in a.pairs().iter().zip(b.pairs()) {
        let (da, db) = (pa.proximity.distance, pb.proximity.distance);
        assert!((da - db - radii[pa.link]).abs() < 1e-12);
    }
    assert!(LinkGeometry::segments(&robot)
        .with_radii(&[0.1; 3])
        .is_err());
    assert!(LinkGeometry::segments(&robot)
        .with_radii(&[0.1, 0.1, -0.1, 0.1])
        .is_err());
    assert!(LinkGeometry::segments(&robot)
        .with_radii(&[0.1, 0.1, f64::NAN, 0.1])
        .is_err());
}

const WITH_COLLISION: &str = r#"<robot name="two_link">
  <link name="base"/>
  <link name="upper"><collision><origin xyz="0 0 0.25" rpy="0 0 0"/><geometry><cylinder radius="0.05" length="0.5"/></geometry></collision></link>
  <link name="fore"><collision><origin xyz="0.2 0 0" rpy="0 1.5707963267948966 0"/><geometry><capsule radius="0.03" length="0.4"/></geometry></collision>
    <collision><geometry><sphere radius="0.04"/></geometry></collision></link>
  <link name="tip"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="upper"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="upper"/><child link="fore"/><origin xyz="0 0 0.5"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="1"/></joint>
  <joint name="t" type="fixed"><parent link="fore"/><child link="tip"/><origin xyz="0.4 0 0"/></joint>
</robot>"#;

#[test]
fn urdf_collision_primitives_become_capsules_in_place() {
    let robot = Robot::from_urdf_str(WITH_COLLISION, None, None).unwrap();
    let links = LinkGeometry::from_collision(&robot).unwrap();
    assert_eq!(links.len(), 3);
    assert_eq!(links.names(), ["upper", "fore", "fore"]);
    // At q = (π/2, 0) the arm lies along +x: upper arm z ∈ [0, 0.5] maps to x ∈ [0, 0.5].
    let q = DVector::from_row_slice(&[std::f64::consts::FRAC_PI_2, 0.0]);
    let caps = capsules(&robot, &links, &q);
    let near = |p: &Point3<f64>, want: [f64; 3]| (p.coords - Vector3::from(want)).amax() < 1e-9;
    let (lo, hi) = if caps[0].a.x < caps[0].b.x {
        (&caps[0].a, &caps[0].b)
    } else {
        (&caps[0].b, &caps[0].a)
    };
    assert!(
        near(lo, [0.0, 0.0, 0.0]) && near(hi, [0.5, 0.0, 0.0]),
        "{caps:?}"
    );
    assert_eq!(caps[0].radius, 0.05);
    // The forearm capsule, rotated onto its link's x axis: x ∈ [0.5, 0.9], pointing down
    // once the arm is rotated (link x ↦ world −z).
    let (a, b) = (&caps[1].a, &caps[1].b);
    assert!(
        (a.x - 0.5).abs() < 1e-9 && (b.x - 0.5).abs() < 1e-9,
        "{caps:?}"
    );
    assert!(
        ((a.z - b.z).abs() - 0.4).abs() < 1e-9 && (a.z + b.z + 0.4).abs() < 1e-9,
        "{caps:?}"
    );
    assert_eq!(caps[1].radius, 0.03);
    // The sphere: a point at the elbow with radius 0.04.
    assert!(near(&caps[2].a, [0.5, 0.0, 0.0]) && caps[2].a == caps[2].b && caps[2].radius == 0.04);
    // A controller runs with these shapes.
    let scene = Scene::new(vec![aloa_core::Obstacle::sphere(
        Point3::new(0.5, 0.0, 0.15),
        0.02,
    )
    .unwrap()]);
    let mut ctrl = Controller::with_links(&robot, &scene, links, paper_scheme()).unwrap();
    let z = Vector3::zeros();
    let tip = ctrl.kinematics_at(q.as_slice()).tip_position().coords;
    let out = ctrl.step(q.as_slice(), &[0.0, 0.0], &tip, &z, &z).unwrap();
    assert!(out.min_distance.is_finite());
    // Nearest: the upper arm's cylinder (axis 0.15 below the obstacle's centre, radius 0.05).
    assert!(
        (out.min_distance - (0.15 - 0.05 - 0.02)).abs() < 1e-9,
        "{out:?}"
    );
}

#[test]
fn from_collision_needs_collision_elements() {
    assert!(LinkGeometry::from_collision(&Robot::pa10()).is_err());
}

#[test]
fn geometry_of_another_robot_is_refused_not_a_panic() {
    let pa10 = Robot::pa10();
    let two_link = Robot::from_urdf_str(WITH_COLLISION, None, None).unwrap();
    // The PA10's segments sit on bodies 3, 5, 7, 8; the two-link arm has bodies 0..=2.
    let links = LinkGeometry::segments(&pa10);
    let refused = Controller::with_links(
        &two_link,
        &Scene::paper_point(),
        links.clone(),
        paper_scheme(),
    );
    assert!(
        matches!(
            refused,
            Err(AloaError::IndexOutOfRange {
                what: "link body",
                index: 3,
                len: 3
            })
        ),
        "{refused:?}"
    );
    let mut out = links.shapes().to_vec();
    let before = out.clone();
    assert!(update_placements(&links, &KinematicsData::new(&two_link), &mut out).is_err());
    assert_eq!(out, before, "unchanged on error");
    let short = &mut out[..2];
    assert!(matches!(
        update_placements(&links, &KinematicsData::new(&pa10), short),
        Err(AloaError::SizeMismatch {
            expected: 4,
            got: 2,
            ..
        })
    ));
    // A shape built by hand with a negative radius is refused when the controller is made.
    let mut bad = LinkGeometry::new();
    bad.push(
        "bad",
        1,
        LinkShape::capsule(Point3::origin(), Point3::new(0.1, 0.0, 0.0), -0.1),
    );
    assert!(Controller::with_links(&two_link, &Scene::paper_point(), bad, paper_scheme()).is_err());
}
