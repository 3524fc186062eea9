//! The rapier world of the twin: the arm multibody (fixed base, six servoed revolute joints,
//! the gripper merged into the wrist, the socket on a sprung prismatic link), each compliant
//! pin its own small articulation fixed to the socket, and the drilled board as a fixed
//! compound collider.

use ::nalgebra::{UnitQuaternion, Vector2, Vector3};
use pintwin_core::{Joints, Pose, WorldTruth};
use rapier3d_f64::math::{Pose as RPose, Rotation as RRotation, Vector as RVector};
use rapier3d_f64::prelude::*;

use crate::board::{board_shapes, polygon_face_radius_m};
use crate::convert::{pose_from_rapier, pose_to_rapier, vec_from_rapier, vec_to_rapier};
use crate::pins::Pin;
use crate::urdf::{ArmModel, BodySpec, ShapeSpec};
use crate::{PhysicsSettings, SimError};

/// Collider tag of arm links (not behind the wrist sensor).
const TAG_ARM: u128 = 0;
/// Collider tag of what hangs on the wrist sensor: gripper, socket, pins.
const TAG_TOOL: u128 = 1;
/// Collider tag of the board.
const TAG_BOARD: u128 = 2;

const GROUP_ARM: Group = Group::GROUP_1;
const GROUP_TOOL: Group = Group::GROUP_2;
const GROUP_BOARD: Group = Group::GROUP_3;

/// Density of brass (kg/m^3), for the pins' mass.
const PIN_DENSITY_KG_M3: f64 = 8500.0;

/// A force and a torque about the tool origin, both in the world frame.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct WorldWrench {
    pub(crate) force_n: Vector3<f64>,
    pub(crate) torque_nm: Vector3<f64>,
}

/// The physics of one cell.
pub(crate) struct TwinWorld {
    pub(crate) world: PhysicsWorld,
    multibody: MultibodyIndex,
    joint_links: [usize; 6],
    tool_body: RigidBodyHandle,
    last_from_tool: Pose,
    pub(crate) pins: Vec<Pin>,
    board_collider: ColliderHandle,
    pub(crate) world_from_board: Pose,
    settings: PhysicsSettings,
    /// External loads on pin tips (world frame, N), applied every step.
    pub(crate) pin_loads_n: Vec<Option<Vector3<f64>>>,
    /// The socket's link id in the arm's articulation.
    socket_link: usize,
    /// The socket's mass with its pins (kg).
    socket_mass_kg: f64,
}

fn rotation_x_to(axis: &Vector3<f64>) -> UnitQuaternion<f64> {
    UnitQuaternion::rotation_between(&Vector3::x(), axis).unwrap_or_else(|| {
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI)
    })
}

fn mass_properties(body: &BodySpec) -> MassProperties {
    body.inertials
        .iter()
        .map(|i| {
            let m = i.inertia;
            let matrix = rapier3d_f64::math::Matrix::from_cols(
                RVector::new(m[0][0], m[1][0], m[2][0]),
                RVector::new(m[0][1], m[1][1], m[2][1]),
                RVector::new(m[0][2], m[1][2], m[2][2]),
            );
            MassProperties::with_inertia_matrix(RVector::ZERO, i.mass_kg, matrix)
                .transform_by(&pose_to_rapier(&i.body_from_inertial))
        })
        .sum()
}

fn shape_collider(shape: &ShapeSpec) -> Option<ColliderBuilder> {
    use urdf_rs::Geometry;
    // URDF cylinders and capsules run along Z, rapier's along Y.
    let y_to_z = Pose::from_parts(
        ::nalgebra::Translation3::identity(),
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::FRAC_PI_2),
    );
    let (builder, local) = match &shape.geometry {
        Geometry::Box { size } => {
            let [x, y, z] = size.0;
            (
                ColliderBuilder::cuboid(0.5 * x, 0.5 * y, 0.5 * z),
                Pose::identity(),
            )
        }
        Geometry::Cylinder { radius, length } => {
            (ColliderBuilder::cylinder(0.5 * length, *radius), y_to_z)
        }
        Geometry::Capsule { radius, length } => {
            (ColliderBuilder::capsule_y(0.5 * length, *radius), y_to_z)
        }
        Geometry::Sphere { radius } => (ColliderBuilder::ball(*radius), Pose::identity()),
        Geometry::Mesh { .. } => return None,
    };
    Some(builder.position(pose_to_rapier(&(shape.body_from_shape * local))))
}

/// Sides of the prism that stands for a round pin. Its vertex radius is chosen so the mean of
/// inradius and circumradius is the pin radius (deviation +-0.24 % of the radius at 32 sides).
pub const PIN_SIDES: usize = 32;

/// A pin of radius `r` and length `l` hanging along -Z from the origin: a convex prism (flat
/// tip; polyhedral contact manifolds are robust where a cylinder's approximated cap is not).
fn pin_collider(r: f64, l: f64) -> ColliderBuilder {
    let half_angle = std::f64::consts::PI / PIN_SIDES as f64;
    let r_vertex = 2.0 * r / (1.0 + half_angle.cos());
    let pts: Vec<RVector> = (0..PIN_SIDES)
        .flat_map(|k| {
            let a = 2.0 * half_angle * k as f64;
            let (s, c) = a.sin_cos();
            [
                RVector::new(r_vertex * c, r_vertex * s, 0.0),
                RVector::new(r_vertex * c, r_vertex * s, -l),
            ]
        })
        .collect();
    ColliderBuilder::convex_hull(&pts).unwrap_or_else(|| {
        // Unreachable for a prism; a cylinder in the same place keeps the pin whole.
        let y_to_z = RRotation::from_rotation_x(std::f64::consts::FRAC_PI_2);
        ColliderBuilder::cylinder(0.5 * l, r)
            .position(RPose::from_parts(RVector::new(0.0, 0.0, -0.5 * l), y_to_z))
    })
}

impl TwinWorld {
    /// Builds the cell for `truth` with the arm at `q_rad`.
    pub(crate) fn new(
        arm: &ArmModel,
        truth: &WorldTruth,
        q_rad: &Joints,
        dt_s: f64,
        settings: PhysicsSettings,
    ) -> Result<Self, SimError> {
        let component = &truth.task.component;
        let board = &truth.task.board;
        let mut world = PhysicsWorld::new();
        // The controller compensates gravity (taken as exact), so the arm feels none; the
        // pins' weight (micronewtons) is negligible.
        world.gravity = RVector::ZERO;
        let p = &mut world.integration_parameters;
        p.dt = dt_s;
        p.length_unit = settings.length_unit_m;
        p.num_solver_iterations = settings.solver_iterations;
        p.contact_softness = SpringCoefficients::new(
            settings.contact_frequency_hz,
            settings.contact_damping_ratio,
        );
        p.static_contact_softness = p.contact_softness;
        p.contact_clustering = false;
        p.contact_recycling = false;
        p.max_ccd_substeps = 1;

        let arm_groups = InteractionGroups::new(GROUP_ARM, GROUP_BOARD, InteractionTestMode::And);
        let tool_groups = InteractionGroups::new(GROUP_TOOL, GROUP_BOARD, InteractionTestMode::And);
        let board_groups = InteractionGroups::new(
            GROUP_BOARD,
            GROUP_ARM | GROUP_TOOL,
            InteractionTestMode::And,
        );

        // Bodies at q = 0; the joints move them to q_rad below.
        let base = world.bodies.insert(
            RigidBodyBuilder::fixed().additional_mass_properties(mass_properties(&arm.base)),
        );
        let mut handles = vec![base];
        let mut world_from_body = Pose::identity();
        for (joint, body) in &arm.chain {
            world_from_body *= joint.parent_from_joint;
            let h = world.bodies.insert(
                RigidBodyBuilder::dynamic()
                    .can_sleep(false)
                    .pose(pose_to_rapier(&world_from_body))
                    .additional_mass_properties(mass_properties(body))
                    .gravity_scale(0.0),
            );
            handles.push(h);
        }
        let bodies_specs = std::iter::once(&arm.base).chain(arm.chain.iter().map(|(_, b)| b));
        for (spec, &h) in bodies_specs.zip(&handles) {
            for shape in &spec.shapes {
                if let Some(b) = shape_collider(shape) {
                    let (tag, groups) = if shape.merged {
                        (TAG_TOOL, tool_groups)
                    } else {
                        (TAG_ARM, arm_groups)
                    };
                    let c = b
                        .density(0.0)
                        .collision_groups(groups)
                        .user_data(tag)
                        .build();
                    world.colliders.insert_with_parent(c, h, &mut world.bodies);
                }
            }
        }
        let tool_body = handles[6];
        for (k, (joint, _)) in arm.chain.iter().enumerate() {
            let r = rotation_x_to(&joint.axis);
            let frame1 =
                joint.parent_from_joint * Pose::from_parts(::nalgebra::Translation3::identity(), r);
            let frame2 = Pose::from_parts(::nalgebra::Translation3::identity(), r);
            let j = GenericJointBuilder::new(JointAxesMask::LOCKED_REVOLUTE_AXES)
                .local_frame1(pose_to_rapier(&frame1))
                .local_frame2(pose_to_rapier(&frame2))
                .motor_model(JointAxis::AngX, MotorModel::AccelerationBased)
                .motor_max_force(JointAxis::AngX, joint.effort_nm)
                .build();
            world
                .multibody_joints
                .insert(handles[k], handles[k + 1], j, true)
                .ok_or_else(|| SimError::UrdfContent {
                    message: format!("joint {} closes a loop", joint.name),
                })?;
        }

        // The socket body on the tool frame, held by the gripper on an axial spring (a
        // prismatic multibody link along the tool's Z).
        let last_from_tool = arm.last_from_tool;
        let [bx, by, bz] = component.body_size_m;
        let pin_r = 0.5 * component.pin_diameter_m;
        let pin_l = component.pin_length_m;
        let pin_mass = PIN_DENSITY_KG_M3 * std::f64::consts::PI * pin_r * pin_r * pin_l;
        let body_mass = (component.mass_kg - pin_mass * component.pin_count() as f64).max(1e-4);
        let world_from_tool_0 =
            pose_from_rapier(world.bodies[tool_body].position()) * last_from_tool;
        let socket_mprops = MassProperties::new(
            RVector::new(0.0, 0.0, 0.5 * bz),
            body_mass,
            RVector::new(
                body_mass * (by * by + bz * bz) / 12.0,
                body_mass * (bx * bx + bz * bz) / 12.0,
                body_mass * (bx * bx + by * by) / 12.0,
            ),
        );
        let socket_body = world.bodies.insert(
            RigidBodyBuilder::dynamic()
                .can_sleep(false)
                .pose(pose_to_rapier(&world_from_tool_0))
                .additional_mass_properties(socket_mprops)
                .gravity_scale(0.0),
        );
        let socket = ColliderBuilder::cuboid(0.5 * bx, 0.5 * by, 0.5 * bz)
            .position(pose_to_rapier(&Pose::translation(0.0, 0.0, 0.5 * bz)))
            .density(0.0)
            .friction(settings.friction)
            .collision_groups(tool_groups)
            .user_data(TAG_TOOL)
            .build();
        world
            .colliders
            .insert_with_parent(socket, socket_body, &mut world.bodies);
        let x_to_z = Pose::from_parts(
            ::nalgebra::Translation3::identity(),
            rotation_x_to(&Vector3::z()),
        );
        let mount = GenericJointBuilder::new(JointAxesMask::LOCKED_PRISMATIC_AXES)
            .local_frame1(pose_to_rapier(&(last_from_tool * x_to_z)))
            .local_frame2(pose_to_rapier(&x_to_z))
            .build();
        world
            .multibody_joints
            .insert(tool_body, socket_body, mount, true)
            .ok_or_else(|| SimError::UrdfContent {
                message: "the socket mount closes a loop".into(),
            })?;

        // The pins: each its own small articulation, so the arm's stays 7 x 7 (see the
        // README's speed notes): an anchor body fixed to the socket at the pin's root, and the
        // pin on a spherical joint with implicit angular springs k L^2 about X, Y and twist,
        // rest shape from the defects.
        let k_theta = component.pin_bending_stiffness_n_per_m * pin_l * pin_l;
        let n_pins = component.pin_count().max(1) as f64;
        let mut pins = Vec::new();
        for (i, root) in component.pin_positions_in_tool().iter().enumerate() {
            let d = truth.defects.tip_offsets_m[i];
            if d.norm() >= pin_l {
                return Err(SimError::DefectTooLarge {
                    pin: i,
                    offset_m: d.norm(),
                    length_m: pin_l,
                });
            }
            let dir = Vector3::new(d.x, d.y, -(pin_l * pin_l - d.norm_squared()).sqrt());
            let bend = UnitQuaternion::rotation_between(&-Vector3::z(), &dir)
                .unwrap_or_else(UnitQuaternion::identity);
            let tool_from_pin =
                Pose::from_parts(::nalgebra::Translation3::new(root.x, root.y, 0.0), bend);
            let inertia_transverse = pin_mass * pin_l * pin_l / 12.0;
            let mprops = MassProperties::new(
                RVector::new(0.0, 0.0, -0.5 * pin_l),
                pin_mass,
                RVector::new(
                    inertia_transverse,
                    inertia_transverse,
                    0.5 * pin_mass * pin_r * pin_r,
                ),
            );
            let body = world.bodies.insert(
                RigidBodyBuilder::dynamic()
                    .can_sleep(false)
                    .pose(pose_to_rapier(&(world_from_tool_0 * tool_from_pin)))
                    .additional_mass_properties(mprops)
                    .gravity_scale(0.0)
                    .ccd_enabled(settings.ccd),
            );
            let c = pin_collider(pin_r, pin_l)
                .density(0.0)
                .friction(settings.friction)
                .collision_groups(tool_groups)
                .user_data(TAG_TOOL)
                .build();
            world
                .colliders
                .insert_with_parent(c, body, &mut world.bodies);
            // The anchor: a light body fixed to the socket at the pin's root, the root of the
            // pin's own articulation.
            let tool_from_root = Pose::translation(root.x, root.y, 0.0);
            let anchor_mass = body_mass / n_pins;
            let anchor_inertia = anchor_mass * pin_l * pin_l / 6.0;
            let anchor = world.bodies.insert(
                RigidBodyBuilder::dynamic()
                    .can_sleep(false)
                    .pose(pose_to_rapier(&(world_from_tool_0 * tool_from_root)))
                    .additional_mass_properties(MassProperties::new(
                        RVector::ZERO,
                        anchor_mass,
                        RVector::splat(anchor_inertia),
                    ))
                    .gravity_scale(0.0),
            );
            let fixed = GenericJointBuilder::new(JointAxesMask::LOCKED_FIXED_AXES)
                .local_frame1(pose_to_rapier(&tool_from_root))
                .local_frame2(RPose::IDENTITY)
                .build();
            world
                .impulse_joints
                .insert(socket_body, anchor, fixed, true);
            // The pin on the anchor, free about its root, the bend in the joint frame.
            let pin_joint = GenericJointBuilder::new(JointAxesMask::LOCKED_SPHERICAL_AXES)
                .local_frame1(pose_to_rapier(&Pose::from_parts(
                    ::nalgebra::Translation3::identity(),
                    bend,
                )))
                .local_frame2(RPose::IDENTITY)
                .build();
            world
                .multibody_joints
                .insert(anchor, body, pin_joint, true)
                .ok_or_else(|| SimError::UrdfContent {
                    message: "a pin joint closes a loop".into(),
                })?;
            let Some(link) = world.multibody_joints.rigid_body_link(body).copied() else {
                return Err(SimError::UrdfContent {
                    message: "a pin is not in its articulation".into(),
                });
            };
            pins.push(Pin {
                body,
                anchor,
                multibody: link.multibody,
                link_id: link.id,
                root_in_tool: *root,
                length_m: pin_l,
                bend,
                k_theta_nm_per_rad: k_theta,
                damage_force_n: component.pin_damage_force_n,
                damaged: false,
                peak_force_n: 0.0,
            });
        }

        // The board, at its true pose.
        let world_from_board = truth.task.world_from_board();
        let board_body = world
            .bodies
            .insert(RigidBodyBuilder::fixed().pose(pose_to_rapier(&world_from_board)));
        let face_r = polygon_face_radius_m(0.5 * board.hole_diameter_m, pin_r);
        let board_collider = world.colliders.insert_with_parent(
            ColliderBuilder::compound(board_shapes(board, face_r))
                .friction(settings.friction)
                .collision_groups(board_groups)
                .user_data(TAG_BOARD)
                .build(),
            board_body,
            &mut world.bodies,
        );

        let link_id =
            |h: RigidBodyHandle, w: &PhysicsWorld| w.multibody_joints.rigid_body_link(h).copied();
        let Some(tool_link) = link_id(tool_body, &world) else {
            return Err(SimError::UrdfContent {
                message: "the wrist is not in the multibody".into(),
            });
        };
        let multibody = tool_link.multibody;
        let mut joint_links = [0; 6];
        for (k, h) in handles[1..].iter().enumerate() {
            joint_links[k] = link_id(*h, &world).map_or(0, |l| l.id);
        }
        let socket_link = link_id(socket_body, &world).map_or(0, |l| l.id);
        let socket_mass_kg = body_mass + pin_mass * component.pin_count() as f64;
        let n_pins = pins.len();
        let mut twin = Self {
            world,
            multibody,
            joint_links,
            tool_body,
            last_from_tool,
            pins,
            board_collider,
            world_from_board,
            settings,
            pin_loads_n: vec![None; n_pins],
            socket_link,
            socket_mass_kg,
        };
        twin.settle_topology(q_rad);
        Ok(twin)
    }

    /// Gives the articulations their degrees of freedom, sets the joints to `q_rad`, installs
    /// the mount and pin springs, and puts the pins' anchors on the socket where it now stands.
    fn settle_topology(&mut self, q_rad: &Joints) {
        let dt = self.world.integration_parameters.dt;
        self.world.integration_parameters.dt = 0.0;
        self.world.step();
        self.world.integration_parameters.dt = dt;
        let links = self.joint_links;
        let Some(mb) = self
            .world
            .multibody_joints
            .get_multibody_mut(self.multibody)
        else {
            return;
        };
        // Degrees of freedom are laid out link by link.
        let mut offsets = vec![0usize; mb.num_links()];
        let mut acc = 0;
        for (id, off) in offsets.iter_mut().enumerate() {
            *off = acc;
            acc += mb.link(id).map_or(0, |l| l.joint().ndofs());
        }
        let mut disp = vec![0.0; mb.ndofs()];
        for (k, id) in links.iter().enumerate() {
            disp[offsets[*id]] = q_rad[k];
        }
        mb.apply_displacements(&disp);
        let k_mount = self.settings.mount_stiffness_n_per_m;
        if let Some(link) = mb.link_mut(self.socket_link) {
            link.joint.set_spring(0, k_mount, 0.0);
        }
        mb.damping_mut()[offsets[self.socket_link]] =
            2.0 * self.settings.mount_damping_ratio * (k_mount * self.socket_mass_kg).sqrt();
        mb.forward_kinematics(&self.world.bodies, true);
        mb.update_rigid_bodies(&mut self.world.bodies, true);
        for (k, id) in links.iter().enumerate() {
            if let Some(link) = mb.link_mut(*id) {
                link.joint.data.set_motor(
                    JointAxis::AngX,
                    q_rad[k],
                    0.0,
                    self.settings.joint_stiffness,
                    self.settings.joint_damping,
                );
            }
        }
        // Each pin's articulation (its anchor now a free root: 6 + 3 degrees of freedom):
        // springs and damping, and the anchor on the socket.
        let world_from_tool = self.world_from_tool();
        let damping_time_s = self.settings.pin_damping_time_s;
        for pin in &self.pins {
            let tool_from_root = Pose::translation(pin.root_in_tool.x, pin.root_in_tool.y, 0.0);
            self.world.bodies[pin.anchor]
                .set_position(pose_to_rapier(&(world_from_tool * tool_from_root)), true);
            let Some(mb) = self.world.multibody_joints.get_multibody_mut(pin.multibody) else {
                continue;
            };
            // The pin joint's three degrees of freedom come after the anchor's six.
            let dof = mb.ndofs() - 3;
            if let Some(link) = mb.link_mut(pin.link_id) {
                for axis in 3..6 {
                    link.joint.set_spring(axis, pin.k_theta_nm_per_rad, 0.0);
                }
            }
            for a in 0..3 {
                mb.damping_mut()[dof + a] = pin.k_theta_nm_per_rad * damping_time_s;
            }
            mb.forward_kinematics(&self.world.bodies, true);
            mb.update_rigid_bodies(&mut self.world.bodies, true);
        }
    }

    /// Measured joint positions and velocities.
    pub(crate) fn joints(&self) -> (Joints, Joints) {
        let mut q = [0.0; 6];
        let mut qd = [0.0; 6];
        if let Some(mb) = self.world.multibody_joints.get_multibody(self.multibody) {
            for (k, id) in self.joint_links.iter().enumerate() {
                if let Some(link) = mb.link(*id) {
                    q[k] = link.joint().coords()[3];
                    qd[k] = mb.joint_velocity(link)[0];
                }
            }
        }
        (q, qd)
    }

    /// The tool frame's pose in the world.
    pub(crate) fn world_from_tool(&self) -> Pose {
        pose_from_rapier(self.world.bodies[self.tool_body].position()) * self.last_from_tool
    }

    /// One physics step with the servos tracking `q_ref` at velocity `qd_ref`; returns the
    /// contact wrench on the tool side during the step.
    pub(crate) fn step(&mut self, q_ref: &Joints, qd_ref: &Joints) -> WorldWrench {
        let (k, c) = (self.settings.joint_stiffness, self.settings.joint_damping);
        if let Some(mb) = self
            .world
            .multibody_joints
            .get_multibody_mut(self.multibody)
        {
            for (i, id) in self.joint_links.iter().enumerate() {
                if let Some(link) = mb.link_mut(*id) {
                    link.joint
                        .data
                        .set_motor(JointAxis::AngX, q_ref[i], qd_ref[i], k, c);
                }
            }
        }
        for (pin, load) in self.pins.iter().zip(&self.pin_loads_n) {
            let rb = &mut self.world.bodies[pin.body];
            rb.reset_forces(false);
            rb.reset_torques(false);
            if let Some(f) = load {
                let tip = rb
                    .position()
                    .transform_point(RVector::new(0.0, 0.0, -pin.length_m));
                rb.add_force_at_point(vec_to_rapier(f), tip, true);
            }
        }
        self.world.step();
        let wrench = self.contact_wrench();
        self.update_plastic();
        wrench
    }

    /// Sum of the contact forces the board applies to gripper, socket and pins (world frame),
    /// and their torque about the tool origin.
    fn contact_wrench(&self) -> WorldWrench {
        let dt = self.world.integration_parameters.dt;
        let origin = self.world_from_tool().translation.vector;
        let mut w = WorldWrench::default();
        for pair in self
            .world
            .narrow_phase
            .contact_pairs_with(self.board_collider)
        {
            let (other, board_is_first) = if pair.collider1 == self.board_collider {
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
                let n = vec_from_rapier(m.data.normal);
                for pt in &m.points {
                    let d = &pt.data;
                    if d.impulse == 0.0 && d.tangent_impulse.norm() == 0.0 {
                        continue;
                    }
                    let ws = d.warmstart_tangent_impulse.norm();
                    let tangent = if ws > 0.0 {
                        vec_from_rapier(d.warmstart_tangent_world) * (d.tangent_impulse.norm() / ws)
                    } else {
                        Vector3::zeros()
                    };
                    // Impulse on collider 1 from collider 2: against the normal (which points
                    // from 1 to 2), plus friction.
                    let on_first = -n * d.impulse + tangent;
                    let on_tool = if board_is_first { -on_first } else { on_first } / dt;
                    let p = vec_from_rapier(pose1.transform_point(pt.local_p1));
                    w.force_n += on_tool;
                    w.torque_nm += (p - origin).cross(&on_tool);
                }
            }
        }
        w
    }

    /// Plastic update: a pin whose elastic tip force passes the damage threshold takes a
    /// permanent set that brings the force back to the threshold (see [`Pin::plastic_update`]).
    fn update_plastic(&mut self) {
        for pin in &mut self.pins {
            if let Some(link) = self
                .world
                .multibody_joints
                .get_multibody_mut(pin.multibody)
                .and_then(|mb| mb.link_mut(pin.link_id))
            {
                pin.plastic_update(&mut link.joint);
            }
        }
    }

    /// World position of each pin tip.
    pub(crate) fn pin_tips_in_world(&self) -> Vec<Vector3<f64>> {
        self.pins
            .iter()
            .map(|p| {
                let pose = self.world.bodies[p.body].position();
                vec_from_rapier(pose.transform_point(RVector::new(0.0, 0.0, -p.length_m)))
            })
            .collect()
    }

    /// Each pin tip's offset from its straight position, in the tool frame.
    pub(crate) fn pin_tip_offsets_in_tool(&self) -> Vec<Vector2<f64>> {
        let tool_from_world = self.world_from_tool().inverse();
        self.pin_tips_in_world()
            .iter()
            .zip(&self.pins)
            .map(|(t, p)| {
                let v = tool_from_world * ::nalgebra::Point3::from(*t);
                Vector2::new(v.x, v.y) - p.root_in_tool
            })
            .collect()
    }

    /// Each pin's unloaded tip offset (bend plus permanent set), in the tool frame.
    pub(crate) fn pin_rest_tip_offsets_in_tool(&self) -> Vec<Vector2<f64>> {
        self.pins
            .iter()
            .map(|p| {
                self.world
                    .multibody_joints
                    .get_multibody(p.multibody)
                    .and_then(|mb| mb.link(p.link_id))
                    .map_or_else(Vector2::zeros, |l| p.rest_tip_offset_in_tool(l.joint()))
            })
            .collect()
    }
}
