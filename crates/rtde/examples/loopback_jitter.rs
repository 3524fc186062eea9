//! Control-loop jitter over loopback (placeholder until the backend lands).

fn main() {}
