//! The compliant pins as quasi-static cantilevers on the socket: each pin is its axis (a
//! collider fixed to the socket body along the pin's rest shape, which carries the
//! manufacturing bend and any permanent set), axially rigid against the board's top face and
//! chamfer (rapier contacts), laterally a spring against the hole wall (a penalty force of the
//! pin's bending stiffness on the rest shape's overlap with the wall). On the chamfer the pin
//! gives way: the cone's lateral push (by lever, as at the tip) bends it, and its collider
//! follows that deflection (relaxed over [`CHAMFER_GIVE_TIME_S`]), so a tip pressed on the
//! chamfer slides toward its hole as a real pin does. Its tip deflects by
//! F / k under a lateral tip force F and it yields, with linear kinematic hardening, above the
//! damage force; it is damaged, too, when the top face pushes it axially past its Euler
//! buckling load.

use nalgebra::{Vector2, Vector3};
use rapier3d_f64::prelude::ColliderHandle;

/// One pin of the socket.
#[derive(Debug, Clone)]
pub(crate) struct Pin {
    /// The pin's axis collider on the socket body.
    pub(crate) collider: ColliderHandle,
    /// Root position in the tool frame (the straight pin's XY).
    pub(crate) root_in_tool: Vector2<f64>,
    /// Length below the body (m).
    pub(crate) length_m: f64,
    /// The manufacturing bend: the unloaded tip's offset from straight, tool frame (m).
    pub(crate) bend_m: Vector2<f64>,
    /// The permanent set from yielding, tool frame (m).
    pub(crate) set_m: Vector2<f64>,
    /// The present elastic tip deflection, tool frame (m).
    pub(crate) elastic_m: Vector2<f64>,
    /// Lateral bending stiffness at the tip (N/m).
    pub(crate) stiffness_n_per_m: f64,
    /// Lateral tip force above which the pin yields (N).
    pub(crate) damage_force_n: f64,
    /// Axial load on the board's top face at which the pin buckles (N).
    pub(crate) buckling_force_n: f64,
    /// Largest axial load from the top face seen (N).
    pub(crate) peak_axial_force_n: f64,
    /// Whether the pin has yielded (bent for good, or buckled).
    pub(crate) damaged: bool,
    /// Largest lateral tip force seen (N).
    pub(crate) peak_force_n: f64,
    /// Whether the pin's axis rested on the board's top face after the last step.
    pub(crate) on_top: bool,
    /// The lateral tip force of the step being taken, tool frame (N).
    pub(crate) pending_force_n: Vector2<f64>,
    /// The tip's deflection under the chamfer's lateral push that the collider follows, tool
    /// frame (m); zero off the chamfer.
    pub(crate) give_m: Vector2<f64>,
}

impl Pin {
    /// The unloaded tip offset from the straight position (bend plus permanent set).
    pub(crate) fn rest_offset_m(&self) -> Vector2<f64> {
        self.bend_m + self.set_m
    }

    /// The unloaded tip in the tool frame (on a sphere of the pin's length about the root).
    pub(crate) fn rest_tip_in_tool(&self) -> Vector3<f64> {
        self.tip_at_offset(self.rest_offset_m())
    }

    /// The tip of the pin's collider in the tool frame: the rest shape moved by the chamfer's
    /// give.
    pub(crate) fn collider_tip_in_tool(&self) -> Vector3<f64> {
        self.tip_at_offset(self.rest_offset_m() + self.give_m)
    }

    fn tip_at_offset(&self, d: Vector2<f64>) -> Vector3<f64> {
        let z = (self.length_m * self.length_m - d.norm_squared())
            .max(0.0)
            .sqrt();
        Vector3::new(self.root_in_tool.x + d.x, self.root_in_tool.y + d.y, -z)
    }

    /// Moves the give toward the deflection `chamfer_force_n / k` of this step's chamfer push
    /// (tool frame XY, N, at the tip), over [`CHAMFER_GIVE_TIME_S`]; returns whether it
    /// changed. Off the chamfer a zero give stays zero, so boards without a chamfer never move
    /// a pin's collider this way.
    pub(crate) fn relax_give(&mut self, chamfer_force_n: Vector2<f64>, dt_s: f64) -> bool {
        if chamfer_force_n == Vector2::zeros() && self.give_m == Vector2::zeros() {
            return false;
        }
        let target = chamfer_force_n / self.stiffness_n_per_m;
        self.give_m += (target - self.give_m) * (dt_s / CHAMFER_GIVE_TIME_S).min(1.0);
        if target == Vector2::zeros() && self.give_m.norm() < 1e-9 {
            self.give_m = Vector2::zeros();
        }
        true
    }

    /// The stiffness (N/m) against a lateral force at `arm_m` from the root along the pin: a
    /// cantilever's 3EI/a^3, i.e. the tip stiffness times (L / a)^3, capped at
    /// [`MAX_STIFFNESS_RATIO`] times the tip's to keep the explicit wall force stable.
    pub(crate) fn stiffness_at_n_per_m(&self, arm_m: f64) -> f64 {
        let ratio = (self.length_m / arm_m.max(1e-9)).powi(3);
        self.stiffness_n_per_m * ratio.min(MAX_STIFFNESS_RATIO)
    }

    /// Takes the lateral force at the tip (tool frame XY, N) of this step: sets the elastic
    /// deflection F / k and yields the pin if the force passes the damage force. Bilinear with
    /// linear kinematic hardening of modulus k (return mapping on the set): under a load F above
    /// the damage force F_d the tip moves F / k + (F - F_d) / k and keeps a permanent set of
    /// (F - F_d) / k when unloaded. Returns whether the set changed.
    pub(crate) fn load(&mut self, force_n: Vector2<f64>) -> bool {
        let k = self.stiffness_n_per_m;
        self.peak_force_n = self.peak_force_n.max(force_n.norm());
        self.elastic_m = force_n / k;
        // Relative force: applied force less the back force of the hardening.
        let relative = force_n - self.set_m * k;
        let excess = relative.norm() - self.damage_force_n;
        if excess > 0.0 {
            self.set_m += relative / relative.norm() * (excess / k);
            self.damaged = true;
            true
        } else {
            false
        }
    }
}

/// The time over which a pin's collider follows the chamfer's push (s). The pin itself
/// responds in microseconds; the lag keeps the rigid chamfer contact and the moving collider
/// from chattering (a step's give would otherwise open the contact, and the next close it).
pub(crate) const CHAMFER_GIVE_TIME_S: f64 = 0.002;

/// The cap on the wall contact's stiffness relative to the tip's (a contact at half the
/// length or nearer the root counts as at half the length).
pub(crate) const MAX_STIFFNESS_RATIO: f64 = 8.0;

#[cfg(test)]
mod tests {
    use super::*;

    fn pin() -> Pin {
        Pin {
            collider: ColliderHandle::invalid(),
            root_in_tool: Vector2::zeros(),
            length_m: 0.0035,
            bend_m: Vector2::zeros(),
            set_m: Vector2::zeros(),
            elastic_m: Vector2::zeros(),
            stiffness_n_per_m: 50_000.0,
            damage_force_n: 3.0,
            buckling_force_n: 140.0,
            peak_axial_force_n: 0.0,
            damaged: false,
            peak_force_n: 0.0,
            on_top: false,
            pending_force_n: Vector2::zeros(),
            give_m: Vector2::zeros(),
        }
    }

    #[test]
    fn overload_leaves_the_set_of_linear_hardening_and_unloading_is_elastic() {
        let mut p = pin();
        assert!(!p.load(Vector2::new(2.9, 0.0)));
        assert!((p.elastic_m.x - 2.9 / 50_000.0).abs() < 1e-15);
        assert!(p.load(Vector2::new(4.5, 0.0)));
        assert!((p.set_m.x - 1.5 / 50_000.0).abs() < 1e-12);
        assert!(!p.load(Vector2::zeros()));
        assert!(p.damaged);
        // Reloading to the same force does not yield further.
        assert!(!p.load(Vector2::new(4.5, 0.0)));
        assert!((p.stiffness_at_n_per_m(0.00175) - 8.0 * 50_000.0).abs() < 1e-6);
    }

    #[test]
    fn the_collider_gives_way_to_the_chamfer_and_springs_back_off_it() {
        let mut p = pin();
        let dt = 0.001;
        // Nothing on the chamfer: nothing moves.
        assert!(!p.relax_give(Vector2::zeros(), dt));
        assert_eq!(p.collider_tip_in_tool(), p.rest_tip_in_tool());
        // A steady 2 N push: the give approaches F / k = 40 um, half the way in a step of half
        // the relaxation time.
        let push = Vector2::new(-2.0, 0.0);
        assert!(p.relax_give(push, dt));
        assert!((p.give_m.x + 2.0 / 50_000.0 * dt / CHAMFER_GIVE_TIME_S).abs() < 1e-15);
        for _ in 0..50 {
            p.relax_give(push, dt);
        }
        assert!((p.give_m.x + 4e-5).abs() < 1e-9, "{:?}", p.give_m);
        let tip = p.collider_tip_in_tool();
        assert!((tip.x + 4e-5).abs() < 1e-9 && tip.z < -0.0034);
        // Off the chamfer it springs back to the rest shape, exactly.
        for _ in 0..200 {
            p.relax_give(Vector2::zeros(), dt);
        }
        assert_eq!(p.give_m, Vector2::zeros());
        assert!(!p.relax_give(Vector2::zeros(), dt));
    }
}
