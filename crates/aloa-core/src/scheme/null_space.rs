//! The `cbf` scheme's null-space reference `x_ref`: the acceleration its QP's cost
//! `½|ddq − x_ref|²` pulls towards (`Q = I`, `p = −x_ref`; the paper's scheme has
//! `x_ref = 0`).
//!
//! ```text
//! x_ref = −k_d q̇ − k_p (q − q_home),   clamped to stop `margin` short of the limits
//! ```
//!
//! With tracking exact (`J ddq = d`), `ddq − x_ref` is minimised only in the task's null
//! space, so the reference never costs tracking: it damps self-motion (`k_d`), which the
//! paper's `Q = I, p = 0` leaves undamped so that repeated paths drift into the joint
//! limits, and holds a posture (`k_p`). The clamp makes the redundant joints start braking
//! early and gently before a limit, where the hard viable bounds would stop them late.

use super::braking::{
    admits_above_with_room, admits_with_room, max_accel_to_stop_below, min_accel_to_stop_above,
};
use crate::robot::JointLimits;
use nalgebra::DVectorView;

/// `x_ref = −k_d q̇ − k_p (q − q_home)` into `out`, then clamped into soft limit bounds:
/// the accelerations that would stop each joint `margin` short of its position limits while
/// braking at half the share `brake_fraction` of its acceleration limit that the hard
/// bounds plan with. The bounds of the QP stay the hard viable ones;
/// this only makes the null-space motion start braking early and gently, so that a joint
/// nearing a limit is slowed by the redundant joints before the hard bound takes over and
/// tracking pays for it.
#[allow(clippy::too_many_arguments)]
pub fn null_space_reference(
    damping: f64,
    posture: f64,
    limits: &JointLimits,
    margin: f64,
    brake_fraction: f64,
    q: DVectorView<f64>,
    dq: DVectorView<f64>,
    home: DVectorView<f64>,
    dt: f64,
    out: &mut nalgebra::DVector<f64>,
) {
    for i in 0..out.len() {
        let pd = -damping * dq[i] - posture * (q[i] - home[i]);
        let (lo, hi) = (limits.q_min[i] + margin, limits.q_max[i] - margin);
        let gentle = 0.5 * brake_fraction;
        let (brake_up, brake_down) = (-gentle * limits.ddq_min[i], gentle * limits.ddq_max[i]);
        let soft = if admits_with_room(q[i], dq[i], hi, brake_up, dt, pd)
            && admits_above_with_room(q[i], dq[i], lo, brake_down, dt, pd)
        {
            // Far from both soft limits: the clamp below is sure to keep `pd` (same bits).
            pd
        } else {
            let up = max_accel_to_stop_below(q[i], dq[i], hi, brake_up, dt);
            let down = min_accel_to_stop_above(q[i], dq[i], lo, brake_down, dt);
            if lo < hi && down <= up {
                pd.clamp(down, up)
            } else {
                pd
            }
        };
        // Never beyond the acceleration limits: a reference the bounds cut off would only
        // pull the relaxed levels away from tracking.
        out[i] = soft.clamp(limits.ddq_min[i], limits.ddq_max[i]);
    }
}
