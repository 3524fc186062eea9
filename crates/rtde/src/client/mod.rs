//! The UR backend: `UrRtdeArm`, its options, handshake, stream halves, stall watch (with the
//! host's freeze watch) and decoded state.

pub mod arm;
mod freeze;
pub mod handshake;
pub mod options;
pub mod state;
mod stream;
mod watch;
