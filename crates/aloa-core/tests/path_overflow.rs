//! Path constructors refuse parameters whose evaluation would overflow, and every path
//! they accept evaluates to finite values everywhere: sizes, Rhodonea `k`, durations and
//! waypoint spacings from ordinary to 1e300, checked against a dense sampling of each
//! accepted path.

use aloa_core::path::Path;
use aloa_core::{AloaError, CurveShape, PlanarCurve, WaypointPath};
use nalgebra::{Point3, Vector3};

fn finite_everywhere(path: &dyn Path) -> bool {
    let start = Point3::new(0.1, -0.2, 1.0);
    (0..=400).all(|i| {
        let t = path.duration() * i as f64 / 400.0;
        let p = path.evaluate(t, &start);
        [p.r, p.dr, p.ddr]
            .iter()
            .all(|v| v.iter().all(|x| x.is_finite()))
    })
}

#[test]
fn curves_whose_evaluation_overflows_are_refused() {
    let shapes = |size: f64, k: f64| {
        [
            CurveShape::Circle { radius: size },
            CurveShape::Tricuspid { a: size },
            CurveShape::Rhodonea { a: size, k },
        ]
    };
    let mut accepted = 0;
    let mut refused = 0;
    for size in [0.06, 1.0, 1e6, 1e150, 1e300, f64::MAX] {
        for k in [2.0, -3.0, 1e6, 1e150, 1e300] {
            for duration in [10.0, 1e-3, 1e-100, 1e-300, 1e300] {
                for shape in shapes(size, k) {
                    let curve = PlanarCurve {
                        duration,
                        ..PlanarCurve::new(shape)
                    };
                    match curve.validate() {
                        Ok(()) => {
                            accepted += 1;
                            assert!(finite_everywhere(&curve), "{curve:?} evaluates to inf/NaN");
                        }
                        Err(AloaError::InvalidSetting { name, reason }) => {
                            refused += 1;
                            assert!(!reason.is_empty(), "{name}");
                        }
                        Err(e) => panic!("{curve:?}: {e}"),
                    }
                }
            }
        }
    }
    assert!(
        accepted > 50 && refused > 50,
        "{accepted} accepted, {refused} refused"
    );
    // The case and its neighbours.
    for k in [1e155, 1e200, 1e300] {
        let c = PlanarCurve::new(CurveShape::Rhodonea { a: 0.06, k });
        assert!(c.validate().is_err(), "k = {k:e}");
    }
    assert!(PlanarCurve::rhodonea().validate().is_ok());
    let c = PlanarCurve::new(CurveShape::Rhodonea { a: 0.06, k: 1e100 });
    assert!(c.validate().is_ok() && finite_everywhere(&c));
}

#[test]
fn waypoint_paths_whose_evaluation_overflows_are_refused() {
    let mut accepted = 0;
    for scale in [0.1, 1e100, 1e150, 1e153] {
        for duration in [10.0, 1e-3, 1e-100, 1e-200, 1e-300] {
            let w = [
                Vector3::new(1.0, 0.0, 0.0) * scale,
                Vector3::new(1.0, 1.0, 0.0) * scale,
                Vector3::new(0.0, 1.0, 1.0) * scale,
            ];
            match WaypointPath::new(&w, duration) {
                Ok(path) => {
                    accepted += 1;
                    assert!(finite_everywhere(&path), "scale {scale:e}, T {duration:e}");
                }
                Err(AloaError::InvalidSetting { .. }) => {}
                Err(e) => panic!("scale {scale:e}, T {duration:e}: {e}"),
            }
        }
    }
    assert!(accepted >= 6, "{accepted}");
    // Waypoints 1e-9 m apart in 1e-300 s: slow, but too fast.
    let tight = [Vector3::new(1e-9, 0.0, 0.0), Vector3::new(2e-9, 1e-9, 0.0)];
    assert!(WaypointPath::new(&tight, 1e-300).is_err());
    assert!(WaypointPath::new(&tight, 1.0).is_ok());
}
