//! The vendored rapier's arithmetic for the multibody's mass matrices (vendor/README.md) against
//! the published crate's: the factorization by the legs' blocks (`rapier3d::dynamics::LegBlocks`)
//! against nalgebra's dense LU on random matrices with a legged tree's pattern, and the same run
//! of terrain 2 with each; and the velocity-product forces explicit against rapier's
//! semi-implicit ones.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use rapier3d::dynamics::{LegBlocks, MassFactorization};
use rapier3d::na::{DMatrix, DVector};
use wlv_ctrl::{Mode, Params};
use wlv_sim::{run, MassArithmetic, Signal, SimConfig, Terrain, VecRecorder, VelocityTerms};

/// A free body (6 degrees of freedom in a chain) and four legs of three, the legs' degrees of
/// freedom interleaved (leg `l`'s are `6 + l`, `10 + l`, `14 + l`) to show the order is free.
fn legged_tree() -> Vec<usize> {
    let mut parent = vec![usize::MAX, 0, 1, 2, 3, 4];
    parent.extend([5, 5, 5, 5, 6, 7, 8, 9, 10, 11, 12, 13]);
    parent
}

fn ancestors(parent: &[usize], mut k: usize) -> Vec<usize> {
    let mut out = vec![k];
    while parent[k] != usize::MAX {
        k = parent[k];
        out.push(k);
    }
    out
}

/// `Σ Jᵀ M J` over the links, with random 6 x n Jacobians on each one's ancestors and a
/// random non-symmetric part like the gyroscopic term's.
fn tree_matrix(parent: &[usize], seed: u64, skew: f64) -> DMatrix<f64> {
    let n = parent.len();
    let mut state = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    let mut rand = move || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((state >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    };
    let mut a = DMatrix::zeros(n, n);
    for k in 0..n {
        let mut j = DMatrix::zeros(6, n);
        for c in ancestors(parent, k) {
            for r in 0..6 {
                j[(r, c)] = rand();
            }
        }
        let mut m = DMatrix::<f64>::identity(6, 6) * (1.0 + rand().abs());
        for r in 0..6 {
            for c in 0..6 {
                m[(r, c)] += skew * rand();
            }
        }
        a += j.transpose() * m * j;
    }
    a + DMatrix::identity(n, n) * 1e-3
}

/// Solves of legged-tree matrices, symmetric and not, in rapier's f32: as close to the f64
/// solution as the dense LU's; trees of another shape are left to the dense LU.
#[test]
fn the_leg_blocks_solve_as_the_dense_lu_does() {
    let parent = legged_tree();
    let mut worst = (0.0f64, 0.0f64);
    for seed in 0..50 {
        for skew in [0.0, 0.05] {
            let a = tree_matrix(&parent, seed, skew);
            let b = DVector::from_fn(parent.len(), |i, _| (i as f64 * 0.37 + seed as f64).sin());
            let exact = a.clone().lu().solve(&b).unwrap();
            let (a32, b32) = (a.map(|x| x as f32), b.map(|x| x as f32));
            let dense = a32.clone().lu().solve(&b32).unwrap();
            let legs = MassFactorization::Legs(LegBlocks::new(&a32, &parent).unwrap());
            let mut x = b32.clone();
            assert!(legs.solve_mut(&mut x));
            let err = |v: &DVector<f32>| (v.map(f64::from) - &exact).norm() / exact.norm();
            let (e_legs, e_dense) = (err(&x), err(&dense));
            worst = (worst.0.max(e_legs), worst.1.max(e_dense));
            assert!(
                e_legs < 1e-4 && e_legs < 10.0 * e_dense + 1e-6,
                "seed {seed}, skew {skew}: relative error {e_legs:e} (dense LU {e_dense:e})"
            );
        }
    }
    eprintln!(
        "relative errors against f64, worst: legs {:e}, dense {:e}",
        worst.0, worst.1
    );
    let a = tree_matrix(&parent, 2, 0.0).map(|x| x as f32);
    // a leg of two, a leg hanging from the body's first degree of freedom, a branching leg
    for (k, p) in [(17, 5), (6, 0), (14, 6)] {
        let mut bad = parent.clone();
        bad[k] = p;
        assert!(LegBlocks::new(&a, &bad).is_none(), "{k} <- {p}");
    }
}

/// 2 s of terrain 2 under the thesis's attitude controller, with the published crate's
/// arithmetic for the mass matrices and with each of the vendored ones (the fused pass over the
/// links, the legs' blocks, both): the same motion, to far below anything a test or a plot
/// resolves. The trajectories part only by rounding (rapier computes in f32), which a contact
/// event can amplify for a sample or two (a wheel's impulse, and the torques answering it, a
/// step earlier or later), so the torques are compared by each joint's peak and RMS over the
/// run, the motion sample by sample.
#[test]
fn terrain_2_runs_the_same_with_each_arithmetic() {
    for terms in [VelocityTerms::Explicit, VelocityTerms::SemiImplicit] {
        terrain_2_runs_the_same_with_each_arithmetic_with(terms);
    }
}

fn terrain_2_runs_the_same_with_each_arithmetic_with(terms: VelocityTerms) {
    // `shift`: the vehicle and the terrain moved together along x, the same physics in other
    // floating-point numbers
    let config = |shift: f64| {
        let mut c = SimConfig {
            controller: Params {
                mode: Mode::Attitude,
                ..Params::default()
            },
            terrain: Terrain::terrain_2(0.5 + shift),
            duration_s: 2.0,
            velocity_terms: terms,
            ..SimConfig::default()
        };
        c.start_x_m += shift;
        c.setpoint.wheel_speed_deg_s = Signal::constant(180.0);
        c
    };
    let run_with = |fused: bool, legs: bool, shift: f64| {
        let mut r = VecRecorder::default();
        let mut c = config(shift);
        c.mass_arithmetic = MassArithmetic {
            fused_mass_matrix: fused,
            leg_block_factorization: legs,
        };
        run(c, &mut r).unwrap();
        for s in &mut r.samples {
            s.position_m.x -= shift;
        }
        r.samples
    };
    let published = run_with(false, false, 0.0);
    assert!(
        published.last().unwrap().position_m.x > 0.5,
        "the vehicle drove"
    );
    let torque_stats = |samples: &[wlv_sim::Sample]| {
        let mut peak = [0.0f64; 12];
        let mut sum_sq = [0.0f64; 12];
        for s in samples {
            for (k, j) in s.joints.iter().enumerate() {
                peak[k] = peak[k].max(j.applied_nm.abs());
                sum_sq[k] += j.applied_nm * j.applied_nm;
            }
        }
        let rms = sum_sq.map(|x| (x / samples.len() as f64).sqrt());
        (peak, rms)
    };
    let (peak0, rms0) = torque_stats(&published);
    // [m, rad, torque peaks, torque RMS], the worst over the run, each torque relative to the
    // joint's own peak (the wheels' torques are small)
    let divergence = |other: &[wlv_sim::Sample]| {
        assert_eq!(published.len(), other.len());
        let mut worst = [0.0f64; 4];
        for (d, t) in published.iter().zip(other) {
            worst[0] = worst[0].max((d.position_m - t.position_m).norm());
            worst[1] = worst[1]
                .max((d.attitude.pitch_rad - t.attitude.pitch_rad).abs())
                .max((d.attitude.roll_rad - t.attitude.roll_rad).abs());
        }
        let (peak, rms) = torque_stats(other);
        for k in 0..12 {
            let scale = peak0[k].max(1e-3);
            worst[2] = worst[2].max((peak[k] - peak0[k]).abs() / scale);
            worst[3] = worst[3].max((rms[k] - rms0[k]).abs() / scale);
        }
        worst
    };
    // What rounding alone does: the published arithmetic on the same physics shifted by a few
    // micrometres. Measured: either about 7e-7 m or, when a contact event falls a step the other
    // way, about 7e-6 m, 3e-6 rad and 1 % of a torque's peak.
    let mut envelope = [0.0f64; 4];
    for shift in [1e-6, 2e-6, 5e-6, 1e-4] {
        let d = divergence(&run_with(false, false, shift));
        eprintln!("{terms:?}: published, shifted {shift:e} m: {d:?}");
        for k in 0..4 {
            envelope[k] = envelope[k].max(d[k]);
        }
    }
    assert!(
        envelope[0] < 2e-5 && envelope[1] < 1e-5,
        "rounding alone moved the run by {envelope:?}"
    );
    for (fused, legs) in [(true, false), (false, true), (true, true)] {
        let d = divergence(&run_with(fused, legs, 0.0));
        eprintln!("{terms:?}: fused {fused}, legs {legs}: {d:?}");
        for k in 0..4 {
            // a torque's peak: at least the 1 % a contact event falling a step the other way
            // gives (the four shifts catch one or not: with explicit terms, measured 0.04 %)
            let bound = if k >= 2 {
                (2.0 * envelope[k]).max(0.01)
            } else {
                2.0 * envelope[k] + 1e-9
            };
            assert!(
                d[k] <= bound,
                "{terms:?}: fused {fused}, legs {legs}: {d:?} against rounding's {envelope:?}"
            );
        }
    }
}

/// A free body spinning with a chain of eight links hanging from it, joints about changing
/// axes: a tree the legs' blocks refuse (the dense LU solves it) and whose deepest links have
/// more degrees of freedom in their support (up to 14) than the fused pass gathers (12), so
/// both of its paths run. 0.5 s with the published arithmetic and with the fused pass: the
/// links' positions agree to rounding (no contact here to amplify it).
#[test]
fn a_long_chain_moves_the_same_with_the_fused_mass_matrices() {
    use rapier3d::prelude::*;
    let run_chain = |fused: bool, explicit: bool| {
        let (mut world, last, links) = spinning_chain();
        let (multibody, _) = world.multibody_joints.get_mut(last).expect("the chain");
        multibody.set_explicit_velocity_terms(explicit);
        multibody.set_fused_mass_matrix(fused);
        for _ in 0..500 {
            world.step();
        }
        links
            .iter()
            .map(|&h| world.bodies[h].translation())
            .collect::<Vec<_>>()
    };
    // semi-implicit: the fused pass; explicit: the composite inertias
    for explicit in [false, true] {
        let published = run_chain(false, explicit);
        let fused = run_chain(true, explicit);
        // (a NaN would pass the distances below)
        assert!(fused.iter().all(|p| p.is_finite()), "{fused:?}");
        // the tip against the base's link: the chain changed its shape
        let moved = ((published[7] - published[0]) - Vector::new(0.7, 0.14, 0.0)).length();
        assert!(moved > 0.05, "the chain moved: {moved} m");
        let worst = published
            .iter()
            .zip(&fused)
            .map(|(p, f)| (*p - *f).length())
            .fold(0.0, Real::max);
        eprintln!(
            "long chain, explicit {explicit}, published vs vendored: {worst:e} m after 0.5 s \
             (the tip moved {moved} m)"
        );
        assert!(worst < 1e-4, "{worst:e} m");
    }
}

/// A free body spinning, with a chain of eight links whose joints turn about changing axes and
/// all move, no gravity and no contact: the world, the chain's multibody joint and the links.
fn spinning_chain() -> (
    rapier3d::prelude::PhysicsWorld,
    rapier3d::prelude::MultibodyJointHandle,
    Vec<rapier3d::prelude::RigidBodyHandle>,
) {
    use rapier3d::prelude::*;
    let mut world = PhysicsWorld {
        gravity: Vector::ZERO,
        ..PhysicsWorld::default()
    };
    world.integration_parameters.dt = 1e-3;
    let root = world.bodies.insert(
        RigidBodyBuilder::dynamic()
            .angvel(Vector::new(3.0, -2.0, 5.0))
            .additional_mass_properties(MassProperties::new(
                Vector::ZERO,
                5.0,
                Vector::new(0.2, 0.3, 0.4),
            ))
            .build(),
    );
    let mut parent = root;
    let mut links = Vec::new();
    let mut last = None;
    let axes = [Vector::X, Vector::Y, Vector::Z, Vector::new(0.6, 0.8, 0.0)];
    for k in 0..8 {
        let at = Vector::new(0.1 * (k + 1) as Real, 0.02 * k as Real, 0.0);
        let child = world.bodies.insert(
            RigidBodyBuilder::dynamic()
                .translation(at)
                .additional_mass_properties(MassProperties::new(
                    Vector::new(0.05, 0.0, 0.0),
                    0.5 + 0.1 * k as Real,
                    Vector::new(0.001, 0.002, 0.003),
                ))
                .build(),
        );
        let joint = RevoluteJointBuilder::new(axes[k % axes.len()])
            .local_anchor1(Vector::new(0.1, 0.02, 0.0))
            .local_anchor2(Vector::ZERO);
        last = Some(
            world
                .multibody_joints
                .insert(parent, child, joint, true)
                .expect("a tree"),
        );
        links.push(child);
        parent = child;
    }
    let last = last.expect("eight joints");
    // the base tumbling and every joint turning: gyroscopic and Coriolis terms throughout
    let (multibody, _) = world.multibody_joints.get_mut(last).expect("the chain");
    let mut v = multibody.generalized_velocity_mut();
    for k in 0..v.len() {
        v[k] = 2.0 * ((k as Real) * 1.7).sin();
    }
    (world, last, links)
}

/// The vendored forward kinematics keeps its last result while its inputs have the same bits:
/// a run repeated gives the same poses; a joint turned between two runs moves the links after
/// it as rapier's own single-branch kinematics (which keeps nothing) computes them; the free
/// base slid along x moves them all by as much; and so do the base turned, by a displacement or
/// by its rigid body's pose read back (which changes only the root joint's rotation).
#[test]
fn forward_kinematics_follows_every_change_of_its_inputs() {
    use rapier3d::prelude::{Pose, Rotation};
    let (mut world, handle, _) = spinning_chain();
    for _ in 0..20 {
        world.step();
    }
    let (multibody, _) = world.multibody_joints.get_mut(handle).expect("the chain");
    let tip = multibody.num_links() - 1;
    let branch = multibody.kinematic_branch(tip);
    multibody.forward_kinematics(&world.bodies, false);
    let before = *multibody.link(tip).expect("the tip").local_to_world();
    multibody.forward_kinematics(&world.bodies, false);
    assert_eq!(
        before,
        *multibody.link(tip).expect("the tip").local_to_world()
    );
    let bodies = &world.bodies;
    // move degree of freedom `dof` by `amount`, run the kinematics: the tip's new pose
    let displaced = |multibody: &mut rapier3d::dynamics::Multibody, dof: usize, amount| {
        let mut displacement = vec![0.0; multibody.ndofs()];
        displacement[dof] = amount;
        multibody.apply_displacements(&displacement);
        multibody.forward_kinematics(bodies, false);
        *multibody.link(tip).expect("the tip").local_to_world()
    };
    // how far the tip moved from `from`, and how far it is from the single-branch kinematics
    let judged = |multibody: &rapier3d::dynamics::Multibody, from: &Pose, what: &str| {
        let now = multibody.link(tip).expect("the tip").local_to_world();
        let reference = multibody.forward_kinematics_single_branch(bodies, &branch, None, None);
        let moved = (now.translation - from.translation).length();
        let off = (now.translation - reference.translation).length();
        eprintln!("{what} moved the tip {moved} m; against the single-branch kinematics {off:e} m");
        assert!(moved > 0.01 && off < 1e-6, "{what}: {moved} m, {off:e} m");
    };
    // the chain's fourth joint turned by 0.3 rad (the free base takes the first six)
    let after = displaced(multibody, 6 + 3, 0.3);
    judged(multibody, &before, "the joint's turn");
    // the free base slid 5 cm along x: a translation coordinate, no joint's rotation changes
    let slid = displaced(multibody, 0, 0.05);
    let shift = slid.translation - after.translation;
    assert!(
        (shift - rapier3d::prelude::Vector::new(0.05, 0.0, 0.0)).length() < 1e-5,
        "the slide moved the tip by {shift:?}"
    );
    // the free base turned by 0.2 rad about x: its joint's rotation
    displaced(multibody, 3, 0.2);
    judged(multibody, &slid, "the base's turn");
    // take the base's pose from its rigid body, then turn that body and read its pose back
    // again: the second time only the root joint's rotation changes
    multibody.forward_kinematics(&world.bodies, true);
    let synced = *multibody.link(tip).expect("the tip").local_to_world();
    let root = multibody.link(0).expect("the root").rigid_body_handle();
    let rotation = world.bodies[root].rotation() * Rotation::from_rotation_z(0.2);
    world.bodies[root].set_rotation(rotation, true);
    multibody.forward_kinematics(&world.bodies, true);
    let bodies = &world.bodies;
    let now = multibody.link(tip).expect("the tip").local_to_world();
    let reference = multibody.forward_kinematics_single_branch(bodies, &branch, None, None);
    let moved = (now.translation - synced.translation).length();
    let off = (now.translation - reference.translation).length();
    eprintln!("the body's turn moved the tip {moved} m; against the single branch {off:e} m");
    assert!(
        moved > 0.01 && off < 1e-6,
        "the body's turn: {moved} m, {off:e} m"
    );
}

/// With explicit velocity terms a step forms twists, not body Jacobians (vendor/README.md):
/// `forward_kinematics` called by hand after steps must still give every link's body Jacobian,
/// as rapier's single-link kinematics (which keeps nothing) computes it.
#[test]
fn body_jacobians_follow_the_steps_with_explicit_terms() {
    let (mut world, handle, _) = spinning_chain();
    let (multibody, _) = world.multibody_joints.get_mut(handle).expect("the chain");
    multibody.set_explicit_velocity_terms(true);
    for _ in 0..30 {
        world.step();
    }
    let (multibody, _) = world.multibody_joints.get_mut(handle).expect("the chain");
    multibody.forward_kinematics(&world.bodies, false);
    for link in 1..multibody.num_links() {
        let mut reference = rapier3d::na::Matrix6xX::<f32>::zeros(0);
        multibody.forward_kinematics_single_link(&world.bodies, link, None, Some(&mut reference));
        let off = (multibody.body_jacobian(link) - &reference).amax();
        let scale = reference.amax();
        assert!(
            scale > 0.01 && off < 1e-5 * scale,
            "link {link}: {off:e} of {scale}"
        );
    }
}

/// The pipeline's first forward kinematics of a step leaves the world mass properties of a link
/// its body already sits at as they are (vendor/README.md): a joint displaced by the user between
/// steps moves the links after it, and their mass properties must follow before the step
/// integrates with them. The same displacement with the world mass properties refreshed by hand
/// (`update_rigid_bodies`, which keeps nothing) must give the same bits; and after every step each
/// link's world mass properties are those of its pose.
#[test]
fn world_mass_properties_follow_a_joint_moved_between_steps() {
    let run_chain = |by_hand: bool| {
        let (mut world, handle, links) = spinning_chain();
        for step in 0..60 {
            if step == 20 || step == 40 {
                let (multibody, _) = world.multibody_joints.get_mut(handle).expect("the chain");
                let mut displacement = vec![0.0; multibody.ndofs()];
                displacement[6 + 2] = 0.4;
                multibody.apply_displacements(&displacement);
                if by_hand {
                    multibody.forward_kinematics(&world.bodies, false);
                    multibody.update_rigid_bodies(&mut world.bodies, true);
                }
            }
            world.step();
            for &h in &links {
                let body = &world.bodies[h];
                let mut fresh = body.mass_properties().clone();
                fresh.update_world_mass_properties(body.body_type(), body.position());
                assert_eq!(&fresh, body.mass_properties(), "step {step}");
            }
        }
        links
            .iter()
            .map(|&h| world.bodies[h].translation())
            .collect::<Vec<_>>()
    };
    let (pipeline, by_hand) = (run_chain(false), run_chain(true));
    assert!(pipeline.iter().all(|p| p.is_finite()), "{pipeline:?}");
    assert_eq!(pipeline, by_hand);
}

/// The spinning chain with the velocity-product forces explicit
/// (`Multibody::set_explicit_velocity_terms`) against semi-implicit (rapier's), over 1 s. With
/// no gravity, contact or damping the exact dynamics keep the kinetic energy; both integrations
/// lose some of it (measured: 2.0 % each at the chain's speeds, up to 10 rad/s; at ten times
/// those, 3.2 % semi-implicit and 2.0 % explicit, with no sign of growth). Explicit terms must
/// not be the less stable, and at the chain's speeds the two trajectories stay within the
/// integrations' own error (measured 0.62 mm apart; leaving the base out of the explicit
/// path's mass matrix puts them 0.88 m apart, and solving with the semi-implicit matrix, which
/// that path never forms, fails: both checked by editing them in).
#[test]
fn explicit_velocity_terms_keep_a_spinning_chain_on_its_course() {
    let run_chain = |explicit: bool, scale: Real| {
        let (mut world, last, links) = spinning_chain();
        let (multibody, _) = world.multibody_joints.get_mut(last).expect("the chain");
        multibody.set_explicit_velocity_terms(explicit);
        assert_eq!(multibody.explicit_velocity_terms(), explicit);
        let mut v = multibody.generalized_velocity_mut();
        for k in 0..v.len() {
            v[k] *= scale;
        }
        let energy = |world: &PhysicsWorld| {
            world
                .bodies
                .iter()
                .map(|(_, b)| f64::from(b.kinetic_energy()))
                .sum::<f64>()
        };
        world.step();
        let start = energy(&world);
        let mut drift = 0.0_f64;
        for _ in 0..1000 {
            world.step();
            drift = drift.max((energy(&world) - start).abs() / start);
        }
        let at = links
            .iter()
            .map(|&h| world.bodies[h].translation())
            .collect::<Vec<_>>();
        (drift, at)
    };
    use rapier3d::prelude::*;
    for scale in [1.0, 10.0] {
        let (drift_semi, semi) = run_chain(false, scale);
        let (drift_explicit, explicit) = run_chain(true, scale);
        // (a NaN would pass the distances below)
        assert!(explicit.iter().all(|p| p.is_finite()), "{explicit:?}");
        assert!(drift_explicit.is_finite() && drift_semi.is_finite());
        let apart = semi
            .iter()
            .zip(&explicit)
            .map(|(a, b)| f64::from((*a - *b).length()))
            .fold(0.0, f64::max);
        eprintln!(
            "spinning chain x{scale}, 1 s: energy drift semi-implicit {drift_semi:e}, explicit \
             {drift_explicit:e}; links apart {apart:e} m"
        );
        assert!(
            drift_explicit <= 1.1 * drift_semi + 1e-3 && drift_explicit < 0.05,
            "x{scale}: explicit drift {drift_explicit:e} against {drift_semi:e}"
        );
        if scale == 1.0 {
            assert!(apart < 2e-3, "{apart:e} m apart");
        }
    }
}
