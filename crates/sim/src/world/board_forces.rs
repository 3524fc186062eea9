//! What the board's rapier contacts do to the tool side after a step: the contact wrench on
//! gripper, socket and pins, and each pin's loads from them. The top face loads a pin axially
//! (buckling); the chamfer's cone loads it axially and laterally: its lateral part bends the
//! pin like the hole wall's spring does (by lever: a force at `a` from the root counts as
//! `a / L` of it at the tip) and can yield it.

use ::nalgebra::{Vector2, Vector3};
use rapier3d_f64::prelude::*;

use super::{TAG_TOOL, TwinWorld, WorldWrench, place_pin_collider};
use crate::convert::vec_from_rapier;

/// The force (N, world frame) the contact point `pt` of manifold `m` puts on the collider
/// that is not the board, over a step of `dt` (`board_is_first`: the board is the pair's
/// collider 1): normal impulse and friction.
fn point_force(
    m: &ContactManifold,
    pt: &TrackedContact<ContactData>,
    dt: f64,
    board_is_first: bool,
) -> Vector3<f64> {
    let n = vec_from_rapier(m.data.normal);
    let d = &pt.data;
    let ws = d.warmstart_tangent_impulse.norm();
    let tangent = if ws > 0.0 {
        vec_from_rapier(d.warmstart_tangent_world) * (d.tangent_impulse.norm() / ws)
    } else {
        Vector3::zeros()
    };
    // Impulse on collider 1 from collider 2: against the normal (which points from 1 to 2),
    // plus friction.
    let on_first = -n * d.impulse + tangent;
    (if board_is_first { -on_first } else { on_first }) / dt
}

impl TwinWorld {
    /// Sum of the contact forces the board applies to gripper, socket and pins (world frame),
    /// and their torque about the tool origin.
    pub(super) fn contact_wrench(&self) -> WorldWrench {
        let dt = self.world.integration_parameters.dt;
        let origin = self.world_from_tool().translation.vector;
        let mut w = WorldWrench::default();
        let pairs = self.board_colliders.iter().flat_map(|&board| {
            self.world
                .narrow_phase
                .contact_pairs_with(board)
                .map(move |pair| (board, pair))
        });
        for (board, pair) in pairs {
            let (other, board_is_first) = if pair.collider1 == board {
                (pair.collider2, true)
            } else {
                (pair.collider1, false)
            };
            let Some(other_c) = self.world.colliders.get(other) else {
                continue;
            };
            if other_c.user_data != TAG_TOOL {
                continue;
            }
            let Some(c1) = self.world.colliders.get(pair.collider1) else {
                continue;
            };
            let pose1 = *c1.position();
            for m in pair.solver_manifolds() {
                for pt in &m.points {
                    let d = &pt.data;
                    if d.impulse == 0.0 && d.tangent_impulse.norm() == 0.0 {
                        continue;
                    }
                    let on_tool = point_force(m, pt, dt, board_is_first);
                    let p = vec_from_rapier(pose1.transform_point(pt.local_p1));
                    w.force_n += on_tool;
                    w.torque_nm += (p - origin).cross(&on_tool);
                }
            }
        }
        w
    }

    /// After a step: each pin takes its lateral tip force (the wall springs' of the step and,
    /// by lever, the chamfer contacts' lateral part; elastic deflection, yielding: a yielded
    /// pin's collider moves to its new rest shape; on the chamfer the collider gives way by the
    /// deflection), notes whether it rests on the board's top face, and checks its axial load
    /// (top face and chamfer) against buckling.
    pub(super) fn update_pins(&mut self) {
        let plate = self.board_colliders[0];
        let dt = self.world.integration_parameters.dt;
        let tool_from_world = self.world_from_socket().rotation.inverse();
        for i in 0..self.pins.len() {
            let (collider, length_m) = (self.pins[i].collider, self.pins[i].length_m);
            let mut on_top = false;
            let mut axial_n = 0.0;
            let mut chamfer_n = Vector2::zeros();
            if let Some(pair) = self.world.narrow_phase.contact_pair(plate, collider) {
                let plate_first = pair.collider1 == plate;
                // The dispatcher's manifolds, one per feature: the first is the top face's,
                // the others are chamfer contacts (see `dispatch`).
                for (slot, m) in pair.manifolds().iter().enumerate() {
                    if m.points.is_empty() {
                        continue;
                    }
                    if slot == 0 {
                        on_top = true;
                        axial_n += m.points.iter().map(|p| p.data.impulse).sum::<f64>() / dt;
                        continue;
                    }
                    for pt in &m.points {
                        let f = tool_from_world * point_force(m, pt, dt, plate_first);
                        let on_pin = if plate_first {
                            pt.local_p2
                        } else {
                            pt.local_p1
                        };
                        // The pin's collider frame has the root at its origin.
                        let lever = (on_pin.length() / length_m).min(1.0);
                        chamfer_n += Vector2::new(f.x, f.y) * lever;
                        // The tip points to -Z in the tool frame: a push toward +Z compresses.
                        axial_n += f.z.max(0.0);
                    }
                }
            }
            let pin = &mut self.pins[i];
            pin.pending_force_n += chamfer_n;
            let force = pin.pending_force_n;
            pin.on_top = on_top;
            pin.peak_axial_force_n = pin.peak_axial_force_n.max(axial_n);
            if axial_n > pin.buckling_force_n {
                pin.damaged = true;
            }
            let gave = pin.relax_give(chamfer_n, dt);
            if pin.load(force) || gave {
                place_pin_collider(&mut self.world, &self.pins[i]);
            }
        }
    }
}
