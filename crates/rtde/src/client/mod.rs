//! The UR backend: `UrRtdeArm`, its options, handshake, stream halves, stall watch and
//! decoded state.

pub mod arm;
pub mod handshake;
pub mod options;
pub mod state;
mod stream;
mod watch;
