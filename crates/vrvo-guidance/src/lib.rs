#![doc = include_str!("../README.md")]

mod error;
mod guide;
mod inflate;
mod roadmap;

pub use error::GuidanceError;
pub use guide::{Guide, GuideParams};
pub use roadmap::{Roadmap, DEFAULT_MARGIN};

/// `glam`'s double-precision vector, re-exported.
pub use glam::DVec2;
