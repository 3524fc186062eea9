//! The rapier world of the twin: the arm multibody (fixed base, six servoed revolute joints,
//! the gripper merged into the wrist, the socket on a sprung prismatic link), each compliant
//! pin a quasi-static cantilever on the socket (its collider the pin's axis, see `pins`), and
//! the drilled board as the analytic [`DrilledPlate`] (for the pins) plus its slab (for the
//! rest).

use ::nalgebra::{UnitQuaternion, Vector2, Vector3};
use pintwin_core::{Joints, Pose, WorldTruth};
use rapier3d_f64::math::{Pose as RPose, Vector as RVector};
use rapier3d_f64::parry::query::{DefaultQueryDispatcher, QueryDispatcher};
use rapier3d_f64::prelude::*;

use crate::convert::{pose_from_rapier, pose_to_rapier, vec_from_rapier, vec_to_rapier};
use crate::dispatch::PlateDispatcher;
use crate::pins::Pin;
use crate::plate::{DrilledPlate, Feature};
use crate::urdf::{ArmModel, BodySpec, ShapeSpec};
use crate::{PhysicsSettings, SimError};

mod board_forces;
mod multirate;

/// Collider tag of arm links (not behind the wrist sensor).
const TAG_ARM: u128 = 0;
/// Collider tag of what hangs on the wrist sensor: gripper, socket, pins.
const TAG_TOOL: u128 = 1;
/// Collider tag of the board.
const TAG_BOARD: u128 = 2;

const GROUP_ARM: Group = Group::GROUP_1;
const GROUP_TOOL: Group = Group::GROUP_2;
const GROUP_BOARD: Group = Group::GROUP_3;
/// The pins' axes.
const GROUP_PIN: Group = Group::GROUP_4;
/// The drilled plate, met by the pins' axes only.
const GROUP_PLATE: Group = Group::GROUP_5;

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
    /// The board's colliders: the drilled plate (pins) and its slab (socket, gripper, arm).
    board_colliders: [ColliderHandle; 2],
    /// The plate's geometry, for the pins' wall forces.
    plate: DrilledPlate,
    /// The socket body.
    socket_body: RigidBodyHandle,
    /// Wall forces on the pins in the last step: (world point, world force).
    wall_forces: Vec<(Vector3<f64>, Vector3<f64>)>,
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
    use pintwin_kinematics::urdf_rs::Geometry;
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
        world.narrow_phase =
            NarrowPhase::with_query_dispatcher(PlateDispatcher.chain(DefaultQueryDispatcher));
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
        let pin_groups = InteractionGroups::new(GROUP_PIN, GROUP_PLATE, InteractionTestMode::And);
        let plate_groups = InteractionGroups::new(GROUP_PLATE, GROUP_PIN, InteractionTestMode::And);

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
        // The pins have no bodies of their own: the socket carries the component's mass.
        let body_mass = component.mass_kg;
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
                .ccd_enabled(settings.ccd)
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

        // The pins: each its axis as a collider on the socket body along its rest shape (see
        // `pins`): no bodies or joints of their own, so the step is the arm's 7 x 7
        // articulation and the contacts.
        let n_pins = component.pin_count();
        let mut pins = Vec::with_capacity(n_pins);
        for (i, root) in component.pin_positions_in_tool().iter().enumerate() {
            let d = truth.defects.tip_offsets_m[i];
            if d.norm() >= pin_l {
                return Err(SimError::DefectTooLarge {
                    pin: i,
                    offset_m: d.norm(),
                    length_m: pin_l,
                });
            }
            let collider = world.colliders.insert_with_parent(
                ColliderBuilder::segment(RVector::ZERO, RVector::new(0.0, 0.0, -pin_l))
                    .density(0.0)
                    .friction(settings.friction)
                    .collision_groups(pin_groups)
                    .user_data(TAG_TOOL)
                    .build(),
                socket_body,
                &mut world.bodies,
            );
            let pin = Pin {
                collider,
                root_in_tool: *root,
                length_m: pin_l,
                bend_m: d,
                set_m: Vector2::zeros(),
                elastic_m: Vector2::zeros(),
                stiffness_n_per_m: component.pin_stiffness_n_per_m(),
                damage_force_n: component.pin_damage_force_n(),
                buckling_force_n: component.pin_buckling_force_n(),
                damaged: false,
                peak_force_n: 0.0,
                on_top: false,
                pending_force_n: Vector2::zeros(),
                peak_axial_force_n: 0.0,
                give_m: Vector2::zeros(),
            };
            place_pin_collider(&mut world, &pin);
            pins.push(pin);
        }

        // The board, at its true pose.
        let world_from_board = truth.task.world_from_board();
        let board_body = world
            .bodies
            .insert(RigidBodyBuilder::fixed().pose(pose_to_rapier(&world_from_board)));
        let plate = DrilledPlate::new(board, pin_r);
        let plate_collider = world.colliders.insert_with_parent(
            ColliderBuilder::new(SharedShape::new(plate.clone()))
                .friction(settings.friction)
                .collision_groups(plate_groups)
                .user_data(TAG_BOARD)
                .build(),
            board_body,
            &mut world.bodies,
        );
        let [sx, sy] = board.size_m;
        let slab = world.colliders.insert_with_parent(
            ColliderBuilder::cuboid(0.5 * sx, 0.5 * sy, 0.5 * board.thickness_m)
                .position(RPose::from_translation(RVector::new(
                    0.0,
                    0.0,
                    -0.5 * board.thickness_m,
                )))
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
        let socket_mass_kg = body_mass;
        let mut twin = Self {
            world,
            multibody,
            joint_links,
            tool_body,
            last_from_tool,
            pins,
            board_colliders: [plate_collider, slab],
            plate,
            socket_body,
            wall_forces: Vec::new(),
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
    /// and installs the mount spring.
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
        self.apply_pin_forces();
        self.world.step();
        let mut wrench = self.contact_wrench();
        let origin = self.world_from_tool().translation.vector;
        for (p, f) in &self.wall_forces {
            wrench.force_n += f;
            wrench.torque_nm += (p - origin).cross(f);
        }
        self.update_pins();
        wrench
    }

    /// The socket body's pose in the world: the tool frame as the gripper's axial give
    /// moves it. The pins hang from it.
    fn world_from_socket(&self) -> Pose {
        pose_from_rapier(self.world.bodies[self.socket_body].position())
    }

    /// The socket's velocity at world point `p`.
    fn socket_velocity_at(&self, p: &Vector3<f64>) -> Vector3<f64> {
        vec_from_rapier(self.world.bodies[self.socket_body].velocity_at_point(vec_to_rapier(p)))
    }

    /// Puts this step's wall forces and tip loads on the socket body, and records the lateral
    /// tip force each pin carries.
    fn apply_pin_forces(&mut self) {
        let world_from_tool = self.world_from_socket();
        let board_from_world = self.world_from_board.inverse();
        let dt = self.world.integration_parameters.dt;
        let mu = self.settings.friction;
        let damping_time_s = self.settings.pin_damping_time_s;
        let mass_share = self.socket_mass_kg / self.pins.len().max(1) as f64;
        self.wall_forces.clear();
        let mut lateral = Vec::with_capacity(self.pins.len());
        for (i, pin) in self.pins.iter().enumerate() {
            let root_t = Vector3::new(pin.root_in_tool.x, pin.root_in_tool.y, 0.0);
            let root_w = world_from_tool * ::nalgebra::Point3::from(root_t);
            let tip_w = world_from_tool * ::nalgebra::Point3::from(pin.rest_tip_in_tool());
            let root_b = board_from_world * root_w;
            let tip_b = board_from_world * tip_w;
            let mut on_pin = Vector3::zeros();
            let contacts = self.plate.axis_contacts(
                vec_to_rapier(&root_b.coords),
                vec_to_rapier(&tip_b.coords),
                0.0,
                pin.on_top,
            );
            for k in contacts {
                // Walls only (radial normals); top face and chamfer are rapier contacts.
                if k.feature == Feature::Top || k.normal.z != 0.0 {
                    continue;
                }
                let q_b = vec_from_rapier(k.on_axis);
                let arm_m = (q_b - root_b.coords).norm();
                let stiffness = pin.stiffness_at_n_per_m(arm_m);
                let n = self.world_from_board.rotation * vec_from_rapier(k.normal);
                let p_w = self.world_from_board * ::nalgebra::Point3::from(q_b);
                let v = self.socket_velocity_at(&p_w.coords);
                let vn = v.dot(&n);
                let normal_n = (-k.dist_m * stiffness - vn * stiffness * damping_time_s).max(0.0);
                // Friction: Coulomb, at most what stops the socket's share in one step.
                let vt = v - n * vn;
                let friction = if vt.norm() > 0.0 {
                    -vt / vt.norm() * (mu * normal_n).min(mass_share * vt.norm() / dt)
                } else {
                    Vector3::zeros()
                };
                let f = n * normal_n + friction;
                self.wall_forces.push((p_w.coords, f));
                on_pin += f * (arm_m / pin.length_m).min(1.0);
            }
            if let Some(load) = self.pin_loads_n[i] {
                self.wall_forces.push((tip_w.coords, load));
                on_pin += load;
            }
            lateral.push(on_pin);
        }
        let rb = &mut self.world.bodies[self.socket_body];
        rb.reset_forces(false);
        rb.reset_torques(false);
        for (p, f) in &self.wall_forces {
            rb.add_force_at_point(vec_to_rapier(f), vec_to_rapier(p), true);
        }
        let tool_from_world = world_from_tool.rotation.inverse();
        for (pin, f) in self.pins.iter_mut().zip(lateral) {
            let f_tool = tool_from_world * f;
            pin.pending_force_n = Vector2::new(f_tool.x, f_tool.y);
        }
    }

    /// World position of each pin tip (rest shape plus elastic deflection).
    pub(crate) fn pin_tips_in_world(&self) -> Vec<Vector3<f64>> {
        let world_from_tool = self.world_from_socket();
        self.pins
            .iter()
            .map(|p| {
                let mut t = p.rest_tip_in_tool();
                t.x += p.elastic_m.x;
                t.y += p.elastic_m.y;
                (world_from_tool * ::nalgebra::Point3::from(t)).coords
            })
            .collect()
    }

    /// Each pin tip's offset from its straight position, in the tool frame.
    pub(crate) fn pin_tip_offsets_in_tool(&self) -> Vec<Vector2<f64>> {
        self.pins
            .iter()
            .map(|p| p.rest_offset_m() + p.elastic_m)
            .collect()
    }

    /// Each pin's unloaded tip offset (bend plus permanent set), in the tool frame.
    pub(crate) fn pin_rest_tip_offsets_in_tool(&self) -> Vec<Vector2<f64>> {
        self.pins.iter().map(Pin::rest_offset_m).collect()
    }
}

/// Puts `pin`'s axis collider along its rest shape (moved by the chamfer's give) on the
/// socket body.
pub(super) fn place_pin_collider(world: &mut PhysicsWorld, pin: &Pin) {
    let tip = pin.collider_tip_in_tool();
    let root = Vector3::new(pin.root_in_tool.x, pin.root_in_tool.y, 0.0);
    let dir = (tip - root).normalize();
    let rot = UnitQuaternion::rotation_between(&-Vector3::z(), &dir)
        .unwrap_or_else(UnitQuaternion::identity);
    let pose = Pose::from_parts(::nalgebra::Translation3::from(root), rot);
    if let Some(c) = world.colliders.get_mut(pin.collider) {
        c.set_position_wrt_parent(pose_to_rapier(&pose));
    }
}
