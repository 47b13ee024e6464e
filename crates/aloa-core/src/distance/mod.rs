//! # Link–obstacle distances
//!
//! The geometric half of the obstacle inequality (eq. 4/5): for every link and obstacle,
//! the signed distance, the critical point `C` on the link, the closest obstacle point `O`
//! and the unit normal from `O` towards `C`.
//!
//! ## Entry points
//!
//! | item | what it does |
//! |---|---|
//! | [`closest_points_segment_point`], [`closest_points_segment_segment`], [`distance_segment_point`], [`distance_segment_segment`] | the underlying closed forms |

mod segment_point;
mod segment_segment;

pub use segment_point::{closest_points_segment_point, distance_segment_point};
pub use segment_segment::{
    closest_points_segment_segment, distance_segment_segment, SegmentSegmentClosest,
};
