//! Conversions between the public nalgebra types and parry's glam types, used only where a
//! parry query is called.

use nalgebra::{Isometry3, Point3, Vector3};
use parry3d_f64::math::{Pose, Rotation, Vector};

#[inline]
pub(crate) fn point_to_glam(p: &Point3<f64>) -> Vector {
    Vector::new(p.x, p.y, p.z)
}

#[inline]
pub(crate) fn vector_to_glam(v: &Vector3<f64>) -> Vector {
    Vector::new(v.x, v.y, v.z)
}

#[inline]
pub(crate) fn point_from_glam(v: Vector) -> Point3<f64> {
    Point3::new(v.x, v.y, v.z)
}

#[inline]
pub(crate) fn vector_from_glam(v: Vector) -> Vector3<f64> {
    Vector3::new(v.x, v.y, v.z)
}

#[inline]
pub(crate) fn pose_to_glam(iso: &Isometry3<f64>) -> Pose {
    let q = iso.rotation.quaternion();
    Pose::from_parts(
        vector_to_glam(&iso.translation.vector),
        Rotation::from_xyzw(q.i, q.j, q.k, q.w),
    )
}
