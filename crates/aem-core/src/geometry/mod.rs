//! Room geometry for queries: shapes, and a culling grid listing per cell the shapes in reach.

mod culling;
mod shape;
mod slide;

pub use culling::{Geometry, MAX_CELLS};
pub use shape::{Aabb, CONTACT_TOLERANCE, CULL_MARGIN, Shape, dir_to_parry, to_parry};
pub use slide::{SLIDE_HEAD_ON, SlideMove};
