//! The campaign spec the tests share: the PA10 along the paper's three paths, default
//! settings and scene ranges.

use aloa_core::campaign::{CampaignPath, CampaignSpec, SceneSpec};
use aloa_core::{ControllerSettings, LinkGeometry, PlanarCurve, Robot, Scheme};
use std::sync::Arc;

/// `scenes` scenes from `seed` for `schemes` at control period `dt` (scene `i` runs along
/// circle, tricuspid, rhodonea in turn).
pub fn pa10_paper_paths(schemes: Vec<Scheme>, dt: f64, seed: u64, scenes: usize) -> CampaignSpec {
    let robot = Robot::pa10();
    let curve = |name: &str, c: PlanarCurve| CampaignPath {
        name: name.into(),
        path: Arc::new(c),
    };
    CampaignSpec {
        links: LinkGeometry::segments(&robot),
        robot,
        paths: vec![
            curve("circle", PlanarCurve::circle()),
            curve("tricuspid", PlanarCurve::tricuspid()),
            curve("rhodonea", PlanarCurve::rhodonea()),
        ],
        schemes,
        settings: ControllerSettings::default(),
        dt,
        duration: None,
        scenes,
        seed,
        scene_spec: SceneSpec::default(),
    }
}
