//! The pose and joint-vector types, shared with the rest of pintwin through pintwin-core.

pub use pintwin_core::{Joints, Pose};
