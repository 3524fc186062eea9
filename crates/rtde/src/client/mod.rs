//! The UR backend: `UrRtdeArm`, its options, handshake, stream halves and decoded state.

pub mod arm;
pub mod handshake;
pub mod options;
pub mod state;
mod stream;
