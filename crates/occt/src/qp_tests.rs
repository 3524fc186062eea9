//! Checks of the QP against an independent dense solve and the KKT conditions.

use nalgebra::{DMatrix, DVector};

use super::*;

fn problem(b_u: f64, b_v: f64) -> QpProblem {
    QpProblem {
        b_u_m_s2: b_u,
        b_v_m_s: b_v,
        ..QpProblem::from_params(&OcctParams::insertion_default())
    }
}

/// Condensed finite-horizon LQR with the terminal constraint x_T = 0, solved by a dense KKT
/// system: independent of the sparse formulation.
fn dense_lqr(p: &QpProblem, e0: f64, v0: f64) -> Vec<f64> {
    let (t, dt) = (p.steps, p.dt_s);
    let a = DMatrix::from_row_slice(2, 2, &[1.0, dt, 0.0, 1.0]);
    let bm = [0.5 * dt * dt, dt];
    let x0 = DVector::from_column_slice(&[e0, v0]);
    let mut h = DMatrix::<f64>::identity(t, t);
    let mut f = DVector::<f64>::zeros(t);
    let mut g = DMatrix::<f64>::zeros(2, t);
    let mut fx = x0;
    for k in 1..=t {
        // x_k = A x_{k-1} + B u_{k-1}: G_k = A G_{k-1} + B e_{k-1}'
        g = &a * g;
        g[(0, k - 1)] += bm[0];
        g[(1, k - 1)] += bm[1];
        fx = &a * fx;
        let w = if k == t { p.v_s } else { p.v_q };
        h += g.transpose() * &g * w;
        f += g.transpose() * &fx * w;
    }
    let mut kkt = DMatrix::<f64>::zeros(t + 2, t + 2);
    kkt.view_mut((0, 0), (t, t)).copy_from(&h);
    kkt.view_mut((t, 0), (2, t)).copy_from(&g);
    kkt.view_mut((0, t), (t, 2)).copy_from(&g.transpose());
    let mut rhs = DVector::<f64>::zeros(t + 2);
    rhs.rows_mut(0, t).copy_from(&(-f));
    rhs[t] = -fx[0];
    rhs[t + 1] = -fx[1];
    let sol = kkt.lu().solve(&rhs).expect("KKT matrix is regular");
    sol.rows(0, t).iter().copied().collect()
}

fn rollout(p: &QpProblem, e0: f64, v0: f64, u: &[f64]) -> Vec<(f64, f64)> {
    let dt = p.dt_s;
    let mut out = vec![(e0, v0)];
    let (mut e, mut v) = (e0, v0);
    for &uk in u {
        e += dt * v + 0.5 * dt * dt * uk;
        v += dt * uk;
        out.push((e, v));
    }
    out
}

#[test]
fn unbounded_solution_equals_dense_lqr_with_terminal_constraint() {
    let mut max_diff = 0.0_f64;
    for layout in [QpLayout::PerAxis, QpLayout::Block] {
        for params in [
            OcctParams::insertion_default(),
            OcctParams {
                v_q: 13.102,
                v_s: 91.605,
                horizon_s: 0.75,
                rate_hz: 9.278,
                ..OcctParams::default()
            },
        ] {
            let p = QpProblem {
                b_u_m_s2: 100.0,
                b_v_m_s: 100.0,
                ..QpProblem::from_params(&params)
            };
            let mut qp = QpSolver::new(p, layout).unwrap();
            let starts = [
                AxisStart {
                    e0_m: 0.012,
                    v0_m_s: -0.003,
                },
                AxisStart {
                    e0_m: -0.02,
                    v0_m_s: 0.0,
                },
                AxisStart {
                    e0_m: 0.001,
                    v0_m_s: 0.01,
                },
            ];
            let QpOutcome::Solved(sol) = qp.solve(&starts).unwrap() else {
                panic!("unbounded problem must be feasible");
            };
            for (s, axis) in starts.iter().zip(&sol.axes) {
                let reference = dense_lqr(&p, s.e0_m, s.v0_m_s);
                for (k, (a, b)) in axis.u_m_s2.iter().zip(&reference).enumerate() {
                    assert!((a - b).abs() < 1e-6, "{layout:?} u_{k}: {a} vs {b}");
                    max_diff = max_diff.max((a - b).abs());
                }
                let roll = rollout(&p, s.e0_m, s.v0_m_s, &reference);
                for (k, (e, v)) in roll.iter().enumerate() {
                    assert!((axis.e_m[k] - e).abs() < 1e-6);
                    assert!((axis.v_m_s[k] - v).abs() < 1e-6);
                }
            }
        }
    }
    println!("largest |u_qp - u_dense|: {max_diff:e} m/s^2");
}

#[test]
fn bounded_solution_meets_bounds_terminal_and_kkt() {
    // 4.5 mm from rest at the insertion bounds (reach b_u T^2 / 4 = 5 mm): the acceleration
    // bound is active; 38 mm moving at 0.01 m/s at the alignment bounds (0.2, 0.05): the
    // velocity bound (reach 39.5 mm).
    let cases = [
        (
            problem(0.02, 0.02),
            AxisStart {
                e0_m: 0.0045,
                v0_m_s: 0.0,
            },
            false,
        ),
        (
            problem(0.2, 0.05),
            AxisStart {
                e0_m: -0.038,
                v0_m_s: 0.01,
            },
            true,
        ),
    ];
    for (p, start, v_active) in cases {
        bounded_case(p, start, v_active);
    }
}

fn bounded_case(p: QpProblem, start: AxisStart, v_active: bool) {
    let mut qp = QpSolver::new(p, QpLayout::PerAxis).unwrap();
    let QpOutcome::Solved(sol) = qp
        .solve(&[start, AxisStart::default(), AxisStart::default()])
        .unwrap()
    else {
        panic!("{start:?} is within reach");
    };
    let axis = &sol.axes[0];
    let active = axis
        .u_m_s2
        .iter()
        .filter(|u| (u.abs() - p.b_u_m_s2).abs() < 1e-6)
        .count();
    assert!(
        active > 0,
        "the acceleration bound must be active: {:?}",
        axis.u_m_s2
    );
    let v_at_bound = axis
        .v_m_s
        .iter()
        .filter(|v| (v.abs() - p.b_v_m_s).abs() < 1e-6)
        .count();
    assert_eq!(
        v_at_bound > 0,
        v_active,
        "velocity bound activity: {:?}",
        axis.v_m_s
    );
    let roll = rollout(&p, start.e0_m, start.v0_m_s, &axis.u_m_s2);
    for u in &axis.u_m_s2 {
        assert!(u.abs() <= p.b_u_m_s2 + 1e-7, "u = {u}");
    }
    for (k, &(_, v)) in roll.iter().enumerate() {
        assert!(v.abs() <= p.b_v_m_s + 1e-7, "v_{k} = {v}");
    }
    let (e_t, v_t) = roll[p.steps];
    assert!(e_t.abs() < 1e-7 && v_t.abs() < 1e-7, "terminal {e_t} {v_t}");
    let u_excess = axis
        .u_m_s2
        .iter()
        .map(|u| u.abs() - p.b_u_m_s2)
        .fold(f64::MIN, f64::max);
    let v_excess = roll
        .iter()
        .map(|(_, v)| v.abs() - p.b_v_m_s)
        .fold(f64::MIN, f64::max);
    println!(
        "bounded: {active} active steps, max |u| - b_u {u_excess:e}, max |v| - b_v {v_excess:e}, \
         terminal e {e_t:e} m, v {v_t:e} m/s"
    );

    // KKT from clarabel's duals, in solver units: P x + A' z = 0, A x + s = b, s, z >= 0 on the
    // inequalities, s_i z_i = 0.
    let mats = p.matrices(1);
    let (x, z, s, b) = qp.raw();
    let n = x.len();
    let mut px = vec![0.0; n];
    let mut atz = vec![0.0; n];
    let mut ax = vec![0.0; z.len()];
    for col in 0..n {
        for idx in mats.p.colptr[col]..mats.p.colptr[col + 1] {
            px[mats.p.rowval[idx]] += mats.p.nzval[idx] * x[col];
        }
        for idx in mats.a.colptr[col]..mats.a.colptr[col + 1] {
            let r = mats.a.rowval[idx];
            atz[col] += mats.a.nzval[idx] * z[r];
            ax[r] += mats.a.nzval[idx] * x[col];
        }
    }
    let scale = z.iter().fold(1.0_f64, |m, v| m.max(v.abs()));
    // clarabel's duality-gap tolerance is relative to the objective (1e-8 by default)
    let objective: f64 = 0.5 * x.iter().zip(&px).map(|(a, b)| a * b).sum::<f64>();
    let gap_tol = 1e-8 * (1.0 + objective);
    let mut gap = 0.0;
    for r in mats.n_eq..z.len() {
        gap += s[r] * z[r];
    }
    assert!(gap.abs() < gap_tol, "gap {gap} vs objective {objective}");
    for i in 0..n {
        assert!(
            (px[i] + atz[i]).abs() < 1e-6 * scale,
            "stationarity {i}: {}",
            px[i] + atz[i]
        );
    }
    for r in 0..z.len() {
        assert!(
            (ax[r] + s[r] - b[r]).abs() < 1e-6,
            "primal residual row {r}"
        );
        if r >= mats.n_eq {
            assert!(z[r] >= -1e-9 && s[r] >= -1e-9, "cone row {r}");
            assert!(
                (s[r] * z[r]).abs() < gap_tol,
                "complementarity row {r}: {}",
                s[r] * z[r]
            );
        }
    }
}

#[test]
fn goal_beyond_reach_is_infeasible() {
    let p = problem(0.02, 0.02);
    for layout in [QpLayout::PerAxis, QpLayout::Block] {
        let mut qp = QpSolver::new(p, layout).unwrap();
        let far = AxisStart {
            e0_m: 0.006,
            v0_m_s: 0.0,
        };
        let out = qp
            .solve(&[AxisStart::default(), AxisStart::default(), far])
            .unwrap();
        assert_eq!(out, QpOutcome::Infeasible, "{layout:?}");
        // and the solver recovers for a reachable start afterwards
        let near = AxisStart {
            e0_m: 0.003,
            v0_m_s: 0.0,
        };
        let out = qp
            .solve(&[AxisStart::default(), AxisStart::default(), near])
            .unwrap();
        assert!(matches!(out, QpOutcome::Solved(_)), "{layout:?}");
    }
}

#[test]
fn axis_at_rest_at_its_goal_stays_exactly_there() {
    let mut qp = QpSolver::new(problem(0.02, 0.02), QpLayout::PerAxis).unwrap();
    let z = AxisStart {
        e0_m: 0.0,
        v0_m_s: 0.0,
    };
    let QpOutcome::Solved(sol) = qp
        .solve(&[
            z,
            z,
            AxisStart {
                e0_m: 0.004,
                v0_m_s: 0.0,
            },
        ])
        .unwrap()
    else {
        panic!("feasible");
    };
    assert!(sol.axes[0].u_m_s2.iter().all(|&u| u == 0.0));
    assert!(sol.axes[1].e_m.iter().all(|&e| e == 0.0));
}
