//! The only file that builds rapier bodies, colliders and joints.
//!
//! Two joint models ([`JointModel`]): one multibody rooted at the body (free root, 12 revolute
//! DoF): exact joint kinematics, stable with one solver iteration at 1 ms; or impulse joints
//! (iterative constraints between free bodies): about twice as fast per step, but they need
//! four solver iterations and the joints drift slightly. Each link's body frame
//! sits at its proximal joint; at joint angle 0 a link points along the body's +x, and every
//! joint turns about the body's +y, so a joint coordinate is exactly the hip-frame angle of
//! wlv-kin (positive from forward toward down).

use crate::config::{JointModel, Region, StartPosture, VelocityTerms};
use crate::convert::v3;
use crate::{Ground, Plant, SimConfig, SimError, WheelModel};
use rapier3d::prelude::*;
use wlv_ctrl::guidance::Pose2;
use wlv_kin::LegId;

/// A joint's handle in either model.
#[derive(Clone, Copy, Debug)]
pub enum JointHandle {
    /// In the multibody.
    Multibody(MultibodyJointHandle),
    /// An impulse joint, with its two bodies.
    Impulse(ImpulseJointHandle, RigidBodyHandle, RigidBodyHandle),
}

/// Handles of one leg's parts.
#[derive(Clone, Copy, Debug)]
pub struct LegParts {
    /// Thigh body.
    pub thigh: RigidBodyHandle,
    /// Calf body.
    pub calf: RigidBodyHandle,
    /// Wheel body.
    pub wheel: RigidBodyHandle,
    /// Hip joint (body to thigh).
    pub hip: JointHandle,
    /// Knee joint (thigh to calf).
    pub knee: JointHandle,
    /// Wheel joint (calf to wheel).
    pub axle: JointHandle,
    /// The wheel's collider.
    pub wheel_collider: ColliderHandle,
    /// The thigh's and the calf's colliders (they touch only the ground).
    pub link_colliders: [ColliderHandle; 2],
}

/// The built world.
pub struct Assembly {
    /// Rapier's world.
    pub world: PhysicsWorld,
    /// The body.
    pub body: RigidBodyHandle,
    /// The body's collider (a box of `plant.body_size_m`; it touches only the ground).
    pub body_collider: ColliderHandle,
    /// The legs, FL, FR, RL, RR.
    pub legs: [LegParts; 4],
    /// The ground's collider.
    pub ground: ColliderHandle,
    /// The ground's other colliders: the parts of a composite terrain with their own friction.
    pub patches: Vec<ColliderHandle>,
}

/// Builds the vehicle in its default posture with its body's centre of mass at the start pose
/// (`SimConfig::start_pose`) and its wheels `config.drop_height_m` above the ground, the ground
/// meshed over `region`.
pub fn assemble(
    config: &SimConfig,
    terrain: &Ground,
    region: Region,
    solver_iterations: usize,
) -> Result<Assembly, SimError> {
    // the legs start in the plant's default posture, or folded
    let folded_plant;
    let plant = match config.start_posture {
        StartPosture::Standing => &config.plant,
        StartPosture::Folded => {
            folded_plant = folded(&config.plant);
            &folded_plant
        }
    };
    let mut world = new_world(plant, config.physics_dt_s, solver_iterations);
    // 0 substeps turns rapier's CCD off, its test of every moving body included
    world.integration_parameters.max_ccd_substeps = usize::from(config.continuous_collision);
    let (ground, patches) = insert_ground(
        &mut world,
        plant,
        terrain,
        region,
        config.drives_in_the_plane(),
    )?;
    let pose = config.start_pose();
    let com_z = start_height(plant, terrain, &pose) + config.drop_height_m;
    let start = Vector::new(pose.x_m as Real, pose.y_m as Real, com_z as Real);
    let body = insert_body(&mut world, plant, start);
    let [bx, by, bz] = plant.body_size_m;
    let body_collider = world.colliders.insert_with_parent(
        ColliderBuilder::cuboid((bx / 2.0) as Real, (by / 2.0) as Real, (bz / 2.0) as Real)
            .density(0.0)
            .friction(LINK_FRICTION)
            .collision_groups(vehicle_part())
            .build(),
        body,
        &mut world.bodies,
    );
    let mut legs = Vec::with_capacity(4);
    for leg in LegId::ALL {
        legs.push(insert_leg(
            &mut world,
            plant,
            body,
            leg,
            start,
            config.joints,
        )?);
    }
    let legs: [LegParts; 4] = legs
        .try_into()
        .map_err(|_| SimError::Assembly("expected four legs"))?;
    if config.joints == JointModel::Multibody {
        set_default_angles(&mut world, &plant.geometry, &legs)?;
        if let JointHandle::Multibody(h) = legs[0].hip {
            if let Some((mb, _)) = world.multibody_joints.get_mut(h) {
                mb.set_explicit_velocity_terms(config.velocity_terms == VelocityTerms::Explicit);
                mb.set_fused_mass_matrix(config.mass_arithmetic.fused_mass_matrix);
                mb.set_leg_block_factorization(config.mass_arithmetic.leg_block_factorization);
            }
        }
    }
    if pose.yaw_rad != 0.0 {
        turn_about(&mut world, start, pose.yaw_rad as Real, &legs);
    }
    Ok(Assembly {
        world,
        body,
        body_collider,
        legs,
        ground,
        patches,
    })
}

/// Turns every body by `yaw` about the vertical through `centre` (the vehicle is built facing
/// +x), then lets the multibody read its root's new pose.
fn turn_about(world: &mut PhysicsWorld, centre: Vector, yaw: Real, legs: &[LegParts; 4]) {
    let turn = Rotation::from_rotation_z(yaw);
    for (_, rb) in world.bodies.iter_mut() {
        if rb.is_fixed() {
            continue;
        }
        let p = centre + turn * (rb.translation() - centre);
        let q = turn * *rb.rotation();
        rb.set_position(Pose::from_parts(p, q), true);
    }
    if let JointHandle::Multibody(h) = legs[0].hip {
        if let Some((mb, _)) = world.multibody_joints.get_mut(h) {
            mb.forward_kinematics(&world.bodies, true);
            mb.update_rigid_bodies(&mut world.bodies, true);
        }
    }
}

/// An empty world: gravity, the step, the solver iterations and the contact softness.
fn new_world(plant: &Plant, dt_s: f64, solver_iterations: usize) -> PhysicsWorld {
    let mut world = PhysicsWorld {
        gravity: Vector::new(0.0, 0.0, -9.80665),
        ..PhysicsWorld::default()
    };
    world.integration_parameters.dt = dt_s as Real;
    world.integration_parameters.num_solver_iterations = solver_iterations.max(1);
    world.integration_parameters.static_contact_softness = SpringCoefficients::new(
        plant.contact_natural_frequency_hz as Real,
        plant.contact_damping_ratio as Real,
    );
    world
}

/// The ground as trimeshes over `region` (see [`Ground::meshes`]): the first with the plant's
/// friction, the others (a composite terrain's patches with their own) multiplying to theirs.
fn insert_ground(
    world: &mut PhysicsWorld,
    plant: &Plant,
    terrain: &Ground,
    region: Region,
    plane: bool,
) -> Result<(ColliderHandle, Vec<ColliderHandle>), SimError> {
    let mut handles = Vec::new();
    for (mesh, friction) in terrain.meshes(region.x_m, region.y_m, plane) {
        if mesh.triangles.is_empty() {
            continue;
        }
        let vertices: Vec<Vector> = mesh
            .vertices
            .iter()
            .map(|p| Vector::new(p[0] as Real, p[1] as Real, p[2] as Real))
            .collect();
        let builder = ColliderBuilder::trimesh_with_flags(
            vertices,
            mesh.triangles,
            TriMeshFlags::FIX_INTERNAL_EDGES,
        )
        .map_err(|e| SimError::Terrain(format!("{e:?}")))?;
        // a patch's friction against the wheels' (the plant's) is exactly its own
        let builder = match friction {
            None => builder.friction(plant.friction as Real),
            Some(f) => builder
                .friction((f / plant.friction) as Real)
                .friction_combine_rule(CoefficientCombineRule::Multiply),
        };
        handles.push(
            world
                .colliders
                .insert(builder.collision_groups(ground_part()).build()),
        );
    }
    let first = handles
        .first()
        .copied()
        .ok_or(SimError::Assembly("the ground has no triangles"))?;
    Ok((first, handles.split_off(1)))
}

/// The plant with its default posture folded (see [`StartPosture::Folded`]).
fn folded(plant: &Plant) -> Plant {
    let mut p = plant.clone();
    let g = &mut p.geometry;
    let links = g.links();
    for (branch, slot) in [
        (wlv_kin::Branch::Elbow, &mut g.front_default),
        (wlv_kin::Branch::Knee, &mut g.rear_default),
    ] {
        let knee = plant.joint_stops(branch)[1][match branch {
            wlv_kin::Branch::Elbow => 0,
            wlv_kin::Branch::Knee => 1,
        }];
        let (l1, l2) = (links.thigh_m, links.calf_m);
        let reach = (l1 * l1 + l2 * l2 + 2.0 * l1 * l2 * knee.cos()).sqrt();
        if let Ok(q) = links.ik_geometric(branch, wlv_kin::Vec2::new(0.0, reach)) {
            *slot = q;
        }
    }
    p
}

/// The links' capsule radius, m.
const LINK_RADIUS_M: f64 = 0.025;
/// Friction of the body and the links on the ground (metal and plastic on the ground).
const LINK_FRICTION: Real = 0.5;

/// The body's and the links' collision groups: group 2, touching only group 1, the ground's:
/// never each other, never the wheels (group 3, which also touch only the ground).
fn vehicle_part() -> InteractionGroups {
    InteractionGroups::new(Group::GROUP_2, Group::GROUP_1, InteractionTestMode::And)
}

/// The wheels' collision groups (see [`vehicle_part`]).
fn wheel_part() -> InteractionGroups {
    InteractionGroups::new(Group::GROUP_3, Group::GROUP_1, InteractionTestMode::And)
}

/// The ground's collision groups: group 1, touching everything.
fn ground_part() -> InteractionGroups {
    InteractionGroups::new(Group::GROUP_1, Group::ALL, InteractionTestMode::And)
}

/// The centre of mass's height at which, in the default posture, the lowest wheel just
/// touches the ground, m.
fn start_height(plant: &Plant, terrain: &Ground, pose: &Pose2<f64>) -> f64 {
    let g = &plant.geometry;
    let (s, c) = pose.yaw_rad.sin_cos();
    LegId::ALL
        .iter()
        .map(|&leg| {
            let w = g.wheel_in_body(leg, g.default_angles(leg));
            let (x, y) = (pose.x_m + c * w.x - s * w.y, pose.y_m + s * w.x + c * w.y);
            terrain.height_at(x, y) - w.z + g.wheel_radius_m
        })
        .fold(f64::MIN, f64::max)
}

/// A payload: a 0.1 m cube of `mass_kg` centred at `at` (body frame).
fn cube(mass_kg: f64, [px, py, pz]: [f64; 3]) -> MassProperties {
    MassProperties::new(
        Vector::new(px as Real, py as Real, pz as Real),
        mass_kg as Real,
        Vector::splat((mass_kg * 0.02 / 12.0) as Real),
    )
}

/// The body's mass properties: a uniform brick with its centre of mass at the body's origin,
/// plus the plant's payload and `extra` payloads (mass, place), each a small 0.1 m cube.
pub(crate) fn body_mass_properties(plant: &Plant, extra: &[(f64, [f64; 3])]) -> MassProperties {
    let [bx, by, bz] = plant.body_size_m;
    let mb = plant.body_mass_kg;
    let payload = cube(plant.payload_kg, plant.payload_position_m);
    let brick = MassProperties::new(
        Vector::ZERO,
        mb as Real,
        Vector::new(
            (mb * (by * by + bz * bz) / 12.0) as Real,
            (mb * (bx * bx + bz * bz) / 12.0) as Real,
            (mb * (bx * bx + by * by) / 12.0) as Real,
        ),
    );
    extra
        .iter()
        .fold(brick + payload, |m, (mass, at)| m + cube(*mass, *at))
}

/// The body, its centre of mass at `at`.
fn insert_body(world: &mut PhysicsWorld, plant: &Plant, at: Vector) -> RigidBodyHandle {
    world.bodies.insert(
        RigidBodyBuilder::dynamic()
            .translation(at)
            .additional_mass_properties(body_mass_properties(plant, &[]))
            .can_sleep(false)
            .build(),
    )
}

/// A slender rod of mass `m` and length `l` along its body's +x from the origin.
fn rod(m: f64, l: f64) -> MassProperties {
    let transverse = (m * l * l / 12.0) as Real;
    MassProperties::new(
        Vector::new((l / 2.0) as Real, 0.0, 0.0),
        m as Real,
        Vector::new(1e-5, transverse, transverse),
    )
}

/// A link body at `at`, turned by `q` about +y.
fn insert_link(
    world: &mut PhysicsWorld,
    mprops: MassProperties,
    at: Vector,
    q: Real,
) -> RigidBodyHandle {
    world.bodies.insert(
        RigidBodyBuilder::dynamic()
            .translation(at)
            .rotation(Vector::new(0.0, q, 0.0))
            .additional_mass_properties(mprops)
            .can_sleep(false)
            .build(),
    )
}

/// A revolute joint about +y between two bodies, in the chosen model.
fn insert_joint(
    world: &mut PhysicsWorld,
    model: JointModel,
    (parent, child): (RigidBodyHandle, RigidBodyHandle),
    anchor_in_parent: Vector,
    stops: Option<[f64; 2]>,
) -> Result<JointHandle, SimError> {
    let mut joint = RevoluteJointBuilder::new(Vector::Y)
        .local_anchor1(anchor_in_parent)
        .local_anchor2(Vector::ZERO);
    if let Some([lo, hi]) = stops {
        joint = joint.limits([lo as Real, hi as Real]);
    }
    match model {
        JointModel::Multibody => world
            .multibody_joints
            .insert(parent, child, joint, true)
            .map(JointHandle::Multibody)
            .ok_or(SimError::Assembly("a joint would close a kinematic loop")),
        JointModel::Impulse => Ok(JointHandle::Impulse(
            world.impulse_joints.insert(parent, child, joint, true),
            parent,
            child,
        )),
    }
}

/// One leg in its default posture: thigh, calf and wheel bodies, their joints, the wheel's
/// collider.
fn insert_leg(
    world: &mut PhysicsWorld,
    plant: &Plant,
    body: RigidBodyHandle,
    leg: LegId,
    start: Vector,
    model: JointModel,
) -> Result<LegParts, SimError> {
    let [thigh, calf, wheel] = insert_leg_bodies(world, plant, leg, start);
    let [hip, knee, axle] =
        insert_leg_joints(world, plant, leg, model, [body, thigh, calf, wheel])?;
    let wheel_collider = insert_wheel_collider(world, plant, wheel);
    let link_colliders = insert_link_colliders(world, plant, thigh, calf);
    Ok(LegParts {
        thigh,
        calf,
        wheel,
        hip,
        knee,
        axle,
        wheel_collider,
        link_colliders,
    })
}

/// How far a leg's wheel sits outboard of its calf along the body's y (+ on the left), m.
fn wheel_outboard(g: &wlv_kin::VehicleGeometry<f64>, leg: LegId) -> f64 {
    if leg.is_left() {
        g.wheel_outboard_m
    } else {
        -g.wheel_outboard_m
    }
}

/// A leg's thigh, calf and wheel bodies at their default posture's poses.
fn insert_leg_bodies(
    world: &mut PhysicsWorld,
    plant: &Plant,
    leg: LegId,
    start: Vector,
) -> [RigidBodyHandle; 3] {
    let g = &plant.geometry;
    let (r, w, mw) = (g.wheel_radius_m, g.wheel_width_m, plant.wheel_mass_kg);
    let wheel_inertia = Vector::new(
        (mw * (3.0 * r * r + w * w) / 12.0) as Real,
        (mw * r * r / 2.0) as Real,
        (mw * (3.0 * r * r + w * w) / 12.0) as Real,
    );
    let outboard = wheel_outboard(g, leg);
    // the default posture's link poses (a rotation by q about +y takes +x to (cos q, 0, -sin q))
    let q = g.default_angles(leg);
    let (q1, q12) = (q.hip_rad, q.hip_rad + q.knee_rad);
    let along = |len: f64, angle: f64| {
        Vector::new(
            (len * angle.cos()) as Real,
            0.0,
            (-len * angle.sin()) as Real,
        )
    };
    let hip_at = start + v3(g.hip_in_body(leg));
    let knee_at = hip_at + along(g.thigh_length_m, q1);
    let wheel_at = knee_at + along(g.calf_length_m, q12) + Vector::new(0.0, outboard as Real, 0.0);
    let thigh = insert_link(
        world,
        rod(plant.thigh_mass_kg, g.thigh_length_m),
        hip_at,
        q1 as Real,
    );
    let calf = insert_link(
        world,
        rod(plant.calf_mass_kg, g.calf_length_m),
        knee_at,
        q12 as Real,
    );
    let wheel = insert_link(
        world,
        MassProperties::new(Vector::ZERO, mw as Real, wheel_inertia),
        wheel_at,
        q12 as Real,
    );
    [thigh, calf, wheel]
}

/// A leg's hip (body to thigh), knee (thigh to calf) and axle (calf to wheel) joints, the
/// first two with the joint stops when the plant has them.
fn insert_leg_joints(
    world: &mut PhysicsWorld,
    plant: &Plant,
    leg: LegId,
    model: JointModel,
    [body, thigh, calf, wheel]: [RigidBodyHandle; 4],
) -> Result<[JointHandle; 3], SimError> {
    let g = &plant.geometry;
    let outboard = wheel_outboard(g, leg);
    let [hip_stops, knee_stops] = plant.joint_stops(leg.branch());
    let stops = |s: [f64; 2]| plant.joint_stops.then_some(s);
    let hip = insert_joint(
        world,
        model,
        (body, thigh),
        v3(g.hip_in_body(leg)),
        stops(hip_stops),
    )?;
    let knee = insert_joint(
        world,
        model,
        (thigh, calf),
        Vector::new(g.thigh_length_m as Real, 0.0, 0.0),
        stops(knee_stops),
    )?;
    let axle = insert_joint(
        world,
        model,
        (calf, wheel),
        Vector::new(g.calf_length_m as Real, outboard as Real, 0.0),
        None,
    )?;
    Ok([hip, knee, axle])
}

/// The wheel's collider, in the plant's wheel model.
fn insert_wheel_collider(
    world: &mut PhysicsWorld,
    plant: &Plant,
    wheel: RigidBodyHandle,
) -> ColliderHandle {
    let g = &plant.geometry;
    let (r, w) = (g.wheel_radius_m, g.wheel_width_m);
    let shape = match plant.wheel.model {
        WheelModel::Ball | WheelModel::Tyre => ColliderBuilder::ball(r as Real),
        // the cylinder's axis is its local y: the axle already
        WheelModel::Cylinder => {
            let crown = plant.wheel.crown_radius_m;
            ColliderBuilder::round_cylinder(
                (w / 2.0 - crown) as Real,
                (r - crown) as Real,
                crown as Real,
            )
        }
    };
    world.colliders.insert_with_parent(
        shape
            .density(0.0)
            .friction(plant.friction as Real)
            .collision_groups(wheel_part())
            .build(),
        wheel,
        &mut world.bodies,
    )
}

/// The thigh's and the calf's colliders.
fn insert_link_colliders(
    world: &mut PhysicsWorld,
    plant: &Plant,
    thigh: RigidBodyHandle,
    calf: RigidBodyHandle,
) -> [ColliderHandle; 2] {
    let g = &plant.geometry;
    let r = g.wheel_radius_m;
    // the links as capsules along their +x: the thigh whole, the calf up to the wheel's rim
    // (the wheel's own collider takes the rest)
    let capsule = |from: f64, to: f64| {
        ColliderBuilder::capsule_x(((to - from) / 2.0) as Real, LINK_RADIUS_M as Real)
            .translation(Vector::new(((from + to) / 2.0) as Real, 0.0, 0.0))
            .density(0.0)
            .friction(LINK_FRICTION)
            .collision_groups(vehicle_part())
            .build()
    };
    let calf_end = (g.calf_length_m - r - LINK_RADIUS_M).max(0.0);
    [
        world.colliders.insert_with_parent(
            capsule(0.0, g.thigh_length_m),
            thigh,
            &mut world.bodies,
        ),
        world
            .colliders
            .insert_with_parent(capsule(0.0, calf_end), calf, &mut world.bodies),
    ]
}

/// The multibody's joints at the default angles (a multibody starts at q = 0), and no hidden
/// joint damping (rapier's default is 0.1 N m s/rad on every DoF).
fn set_default_angles(
    world: &mut PhysicsWorld,
    g: &wlv_kin::VehicleGeometry<f64>,
    legs: &[LegParts; 4],
) -> Result<(), SimError> {
    let mb_handle = |h: JointHandle| match h {
        JointHandle::Multibody(m) => Some(m),
        JointHandle::Impulse(..) => None,
    };
    let root = mb_handle(legs[0].hip).ok_or(SimError::Assembly("no multibody"))?;
    let ndofs = world
        .multibody_joints
        .get(root)
        .map(|(m, _)| m.ndofs())
        .ok_or(SimError::Assembly("no multibody"))?;
    let mut displacement = vec![Real::default(); ndofs];
    for (leg, parts) in LegId::ALL.iter().zip(legs.iter()) {
        let q = g.default_angles(*leg);
        for (handle, angle) in [(parts.hip, q.hip_rad), (parts.knee, q.knee_rad)] {
            let handle = mb_handle(handle).ok_or(SimError::Assembly("no multibody"))?;
            let (multibody, link_id) = world
                .multibody_joints
                .get(handle)
                .ok_or(SimError::Assembly("no multibody"))?;
            let link = multibody
                .link(link_id)
                .ok_or(SimError::Assembly("no link"))?;
            if let Some(slot) = displacement.get_mut(link.assembly_id()) {
                *slot = angle as Real;
            }
        }
    }
    let (multibody, _) = world
        .multibody_joints
        .get_mut(root)
        .ok_or(SimError::Assembly("no multibody"))?;
    multibody.apply_displacements(&displacement);
    multibody.forward_kinematics(&world.bodies, true);
    multibody.update_rigid_bodies(&mut world.bodies, true);
    multibody.damping_mut().fill(0.0);
    Ok(())
}
