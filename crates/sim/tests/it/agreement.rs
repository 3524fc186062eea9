//! Agreement of the physics with the exact geometric feasibility check (every pin tip inside
//! its hole's clearance) on 200 random offsets and bends (the test; the `agreement` example
//! prints every disagreement's margin).

use nalgebra::Vector2;
use pintwin_core::{PinDefects, WorldTruth};
use rand::Rng;
use rand_chacha::ChaCha8Rng;

use crate::common::{guarded_insertion, paper_task, shifted};

/// One random case: the pins' tip offsets and the commanded tool offset from the true pose.
#[derive(Debug, Clone)]
pub(crate) struct Case {
    /// Per-pin tip offsets (tool frame, m).
    pub(crate) defects: Vec<Vector2<f64>>,
    /// Commanded tool offset from the true insertion pose (m).
    pub(crate) offset: Vector2<f64>,
}

/// Draws a case: offset uniform in a 0.7 mm square, each pin bent with probability 0.3 by up
/// to 0.3 mm in a uniform direction.
pub(crate) fn draw_case(rng: &mut ChaCha8Rng, pins: usize) -> Case {
    let offset = Vector2::new(
        rng.random_range(-0.00035..0.00035),
        rng.random_range(-0.00035..0.00035),
    );
    let defects = (0..pins)
        .map(|_| {
            if rng.random_bool(0.3) {
                let a = rng.random_range(0.0..std::f64::consts::TAU);
                let r = rng.random_range(0.0..0.0003);
                Vector2::new(r * a.cos(), r * a.sin())
            } else {
                Vector2::zeros()
            }
        })
        .collect();
    Case { defects, offset }
}

/// Geometric margin: clearance minus the worst tip's distance from its hole centre (m);
/// feasible when >= 0.
pub(crate) fn geometric_margin(case: &Case, clearance_m: f64) -> f64 {
    let worst = case
        .defects
        .iter()
        .map(|d| (case.offset + d).norm())
        .fold(0.0, f64::max);
    clearance_m - worst
}

/// The physics outcome: a guarded descent from 3.2 mm above (tips 0.7 mm over the board) at 10 mm/s with a 2 N guard
/// inserts every pin.
pub(crate) fn physics_inserts(case: &Case, seed: u64) -> bool {
    let task = paper_task();
    let truth = WorldTruth {
        defects: PinDefects {
            tip_offsets_m: case.defects.clone(),
        },
        task,
    };
    let target = shifted(&truth.task.nominal_pose, case.offset.x, case.offset.y, 0.0);
    let run = guarded_insertion(&truth, &target, 0.0032, 0.01, 2.0, seed);
    !run.collided && run.through == truth.task.component.pin_count()
}

#[test]
fn physics_agrees_with_geometry_on_a_random_sample() {
    let task = paper_task();
    let clearance = task.component.clearance_m(&task.board);
    use rand::SeedableRng;
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let n = 200;
    let mut agree = 0;
    let mut report = Vec::new();
    for i in 0..n {
        let case = draw_case(&mut rng, task.component.pin_count());
        let margin = geometric_margin(&case, clearance);
        let physics = physics_inserts(&case, i);
        if physics == (margin >= 0.0) {
            agree += 1;
        } else {
            report.push((margin, physics));
        }
    }
    // Disagreements may only sit within the band that pin compliance opens: a tip over the
    // rim by d can be pushed in by a lateral contact force k d, and the 2 N guard bounds that
    // force, so |margin| < 2 N / k (0.1 mm for the paper's pins).
    let band = 2.0 / task.component.pin_bending_stiffness_n_per_m;
    for (margin, _) in &report {
        assert!(
            margin.abs() < band,
            "disagreement far from the boundary: {report:?}"
        );
    }
    assert!(
        agree * 100 >= n as usize * 97,
        "{agree}/{n} agree: {report:?}"
    );
}
