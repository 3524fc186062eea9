//! Benches of the twin (target: 50x real time).
fn main() {}
