//! Hot paths of the kinematics: OCCT runs IK on every waypoint at the driver rate (125 Hz,
//! about 100 waypoints a plan), the twin and the safety layers run FK every tick.
//!
//! Targets (one core of the project machine): `fk_tool` under 1 us, `jacobian` under 2 us,
//! `ik` (all 8 branches) and `ik_nearest` under 10 us, so IK of a 100-waypoint plan costs
//! about 1 ms of the OCCT's 100 ms cycle.

// criterion_group! generates an undocumented pub fn.
#![allow(missing_docs)]

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use pintwin_kinematics::{READY_Q_RAD, UrKinematics};

fn kinematics(c: &mut Criterion) {
    let k = UrKinematics::ur10();
    let q = [0.3, -1.2, 1.4, -1.6, -1.5, 0.4];
    let pose = k.fk_tool(&q);
    c.bench_function("fk_tool", |b| b.iter(|| k.fk_tool(black_box(&q))));
    c.bench_function("jacobian", |b| b.iter(|| k.jacobian(black_box(&q))));
    c.bench_function("ik", |b| b.iter(|| k.ik(black_box(&pose))));
    c.bench_function("ik_nearest", |b| {
        b.iter(|| k.ik_nearest(black_box(&pose), black_box(&READY_Q_RAD)))
    });
}

criterion_group!(benches, kinematics);
criterion_main!(benches);
