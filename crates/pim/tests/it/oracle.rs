//! The exact geometric feasibility indicator against hand-computed cases.

use nalgebra::Vector2;
use pintwin_core::{
    BoardSpec, ComponentSpec, PinDefects, Pose, Task, WorldTruth, pose_from_xyz_rotvec,
};
use pintwin_pim::{GeometricOracle, PinGeometry, goal_pose};

const C: f64 = 0.0002; // (1.0 mm - 0.6 mm) / 2

fn geometry() -> PinGeometry {
    PinGeometry::new(&ComponentSpec::paper_dip8(), &BoardSpec::paper_board()).unwrap()
}

fn bent(pin: usize, tip: Vector2<f64>) -> PinDefects {
    let mut d = PinDefects::none(8);
    d.tip_offsets_m[pin] = tip;
    d
}

#[test]
fn straight_pins_insert_within_the_radial_clearance() {
    let g = geometry();
    assert!((g.clearance_m() - C).abs() < 1e-15);
    let e = Vector2::new(0.0001, -0.00005);
    let o = GeometricOracle::new(&g, &PinDefects::none(8), e).unwrap();
    assert!(o.inserts(e));
    // Radial, not per-axis: 0.99 c along a diagonal inserts, 1.01 c does not.
    let diag = Vector2::new(1.0, 1.0).normalize();
    assert!(o.inserts(e + diag * 0.99 * C));
    assert!(!o.inserts(e + diag * 1.01 * C));
    assert!((o.margin_m(e) - C).abs() < 1e-15);
    let (fit, margin) = o.best_fit();
    assert!((fit - e).norm() < 1e-15 && (margin - C).abs() < 1e-15);
}

#[test]
fn a_bent_pin_shrinks_the_feasible_set_to_a_lens() {
    let g = geometry();
    // Pin 5's tip bent 0.3 mm along +X: the socket must move left by up to c, and the
    // straight pins allow at most c to the left: the lens spans x in [-(c), c - 0.3 mm].
    let o =
        GeometricOracle::new(&g, &bent(5, Vector2::new(0.0003, 0.0)), Vector2::zeros()).unwrap();
    assert!(!o.inserts(Vector2::zeros()));
    assert!(o.inserts(Vector2::new(-0.00015, 0.0)));
    // Across the lens: y^2 <= c^2 - 0.15^2 mm^2, so 0.13 mm inserts and 0.14 mm does not.
    assert!(o.inserts(Vector2::new(-0.00015, 0.00013)));
    assert!(!o.inserts(Vector2::new(-0.00015, 0.00014)));
    let (fit, margin) = o.best_fit();
    assert!((fit - Vector2::new(-0.00015, 0.0)).norm() < 1e-12);
    assert!((margin - (C - 0.00015)).abs() < 1e-12);
    for k in -40..=40 {
        let u = Vector2::new(f64::from(k) * 1e-5, f64::from(k % 5) * 2e-5);
        assert_eq!(o.inserts(u), o.margin_m(u) >= 0.0, "{u:?}");
    }
}

#[test]
fn a_pin_bent_beyond_twice_the_clearance_is_uninsertable() {
    let g = geometry();
    let ok =
        GeometricOracle::new(&g, &bent(2, Vector2::new(0.0, 1.9 * C)), Vector2::zeros()).unwrap();
    assert!(ok.insertable());
    let bad =
        GeometricOracle::new(&g, &bent(2, Vector2::new(0.0, 2.1 * C)), Vector2::zeros()).unwrap();
    assert!(!bad.insertable());
    for k in -50..=50 {
        for j in -50..=50 {
            let u = Vector2::new(f64::from(k), f64::from(j)) * 1e-5;
            assert!(!bad.inserts(u));
        }
    }
}

#[test]
fn wrong_defect_count_is_an_error() {
    assert!(GeometricOracle::new(&geometry(), &PinDefects::none(7), Vector2::zeros()).is_err());
}

#[test]
fn from_truth_reads_the_board_offset_in_the_perceived_frame() {
    // The perceived pose is yawed by 90 degrees: a world +X error is a perceived-frame -Y one.
    let perceived = pose_from_xyz_rotvec([0.5, 0.1, 0.06], [0.0, 0.0, std::f64::consts::FRAC_PI_2]);
    let nominal: Pose = Pose::translation(0.00015, 0.0, 0.0) * perceived;
    let truth = WorldTruth {
        task: Task {
            component: ComponentSpec::paper_dip8(),
            board: BoardSpec::paper_board(),
            nominal_pose: nominal,
            perceived_pose: perceived,
            insertion_depth_m: 0.0025,
        },
        defects: PinDefects::none(8),
    };
    let o = GeometricOracle::from_truth(&truth).unwrap();
    let (fit, _) = o.best_fit();
    assert!(
        (fit - Vector2::new(0.0, -0.00015)).norm() < 1e-12,
        "{fit:?}"
    );
    // goal_pose of that offset reproduces the true nominal pose.
    let goal = goal_pose(&perceived, fit);
    assert!((goal.translation.vector - nominal.translation.vector).norm() < 1e-12);
}
