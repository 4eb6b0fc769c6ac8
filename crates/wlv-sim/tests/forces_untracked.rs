//! The vendored rapier's `RigidBodySet::forces_mut` (vendor/README.md): forces and torques set
//! without marking the body modified must move it exactly as `get_mut` does, and must still
//! wake a sleeping body.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use rapier3d::prelude::*;

/// A box resting on fixed ground, and a world to step it in.
fn world_with_a_box() -> (PhysicsWorld, RigidBodyHandle) {
    let mut world = PhysicsWorld {
        gravity: Vector::new(0.0, 0.0, -9.81),
        ..PhysicsWorld::default()
    };
    world.insert_collider(
        ColliderBuilder::cuboid(5.0, 5.0, 0.1).translation(Vector::new(0.0, 0.0, -0.1)),
        None,
    );
    let body =
        world.insert_body(RigidBodyBuilder::dynamic().translation(Vector::new(0.0, 0.0, 0.2)));
    world.insert_collider(
        ColliderBuilder::cuboid(0.2, 0.1, 0.2).friction(0.5),
        Some(body),
    );
    (world, body)
}

/// The force and torque of step `k`: they change every step, as a motor's do.
fn load(k: usize) -> (Vector, Vector) {
    let s = (k as Real * 0.05).sin();
    (
        Vector::new(3.0 + 2.0 * s, 1.0, 0.0),
        Vector::new(0.0, 0.0, 0.4 * s),
    )
}

/// The box's pose after `steps`, its loads set through `forces_mut` or `get_mut`.
fn run(steps: usize, untracked: bool) -> Pose {
    let (mut world, body) = world_with_a_box();
    for k in 0..steps {
        let (force, torque) = load(k);
        if untracked {
            let mut rb = world.bodies.forces_mut(body).unwrap();
            rb.reset_forces(false);
            rb.reset_torques(false);
            rb.add_force(force, true);
            rb.add_torque(torque, true);
        } else {
            let rb = world.bodies.get_mut(body).unwrap();
            rb.reset_forces(false);
            rb.reset_torques(false);
            rb.add_force(force, true);
            rb.add_torque(torque, true);
        }
        world.step();
    }
    *world.bodies[body].position()
}

#[test]
fn forces_set_untracked_move_a_body_exactly_as_tracked_ones() {
    let steps = 600;
    let tracked = run(steps, false);
    let untracked = run(steps, true);
    // the loads matter: the box slides and turns under them
    let (rest, _) = world_with_a_box();
    assert!(
        tracked.translation.x > 0.05,
        "the box should slide: {:?} (from {:?})",
        tracked.translation,
        rest.bodies.iter().next().map(|(_, b)| b.translation()),
    );
    assert_eq!(
        tracked, untracked,
        "forces_mut must give the same step, bit for bit, as get_mut"
    );
}

#[test]
fn forces_set_untracked_wake_a_sleeping_body() {
    let (mut world, body) = world_with_a_box();
    for _ in 0..50 {
        world.step();
    }
    world.bodies.get_mut(body).unwrap().sleep();
    world.step();
    assert!(world.bodies[body].is_sleeping());
    let before = world.bodies[body].translation();
    world
        .bodies
        .forces_mut(body)
        .unwrap()
        .add_force(Vector::new(50.0, 0.0, 0.0), true);
    for _ in 0..100 {
        world.step();
    }
    let rb = &world.bodies[body];
    assert!(!rb.is_sleeping(), "the force must wake the body");
    assert!(
        rb.translation().x - before.x > 0.01,
        "the woken body must move under the force: {:?} -> {:?}",
        before,
        rb.translation()
    );
}
