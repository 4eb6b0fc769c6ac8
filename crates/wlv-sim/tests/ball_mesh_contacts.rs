//! The vendored parry's shortcuts for a ball on a triangle mesh (vendor/README.md, "parry3d"):
//! the triangles a ball cannot reach, and those whose normal cones turn its contact away, are
//! skipped without the projection. The manifolds must be exactly those of computing every
//! triangle the published way, on wlv's own terrain meshes, with the ball on either side of the
//! pair.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use rapier3d::parry::query::{ContactManifold, DefaultQueryDispatcher, PersistentQueryDispatcher};
use rapier3d::parry::shape::{Ball, TriMesh, TriMeshFlags};
use rapier3d::prelude::{Pose, Real, Vector};
use wlv_sim::{Ground, SplitMix64, Terrain};

type Manifold = ContactManifold<(), ()>;

/// A manifold's geometry, as bits: its triangle, normals and points.
fn geometry(triangle: u32, m: &Manifold) -> String {
    format!(
        "{triangle}: n1 {:?} n2 {:?} {:?}",
        m.local_n1,
        m.local_n2,
        m.points
            .iter()
            .map(|p| (p.local_p1, p.local_p2, p.dist, p.fid1, p.fid2))
            .collect::<Vec<_>>()
    )
}

/// Every non-empty manifold the mesh's own query gives, sorted by triangle.
fn through_mesh(
    mesh: &TriMesh,
    ball: &Ball,
    pose: &Pose,
    prediction: Real,
    flip: bool,
) -> Vec<String> {
    let mut manifolds: Vec<Manifold> = Vec::new();
    let mut workspace = None;
    let dispatcher = DefaultQueryDispatcher;
    if flip {
        dispatcher
            .contact_manifolds(
                &pose.inverse(),
                ball,
                mesh,
                prediction,
                &mut manifolds,
                &mut workspace,
            )
            .unwrap();
    } else {
        dispatcher
            .contact_manifolds(pose, mesh, ball, prediction, &mut manifolds, &mut workspace)
            .unwrap();
    }
    let mut out: Vec<String> = manifolds
        .iter()
        .filter(|m| !m.points.is_empty())
        .map(|m| geometry(if flip { m.subshape2 } else { m.subshape1 }, m))
        .collect();
    out.sort();
    out
}

/// The same, each triangle within 0.3 m of the ball computed as the published crate does: the
/// ball-convex manifold with the triangle's normal cones, no shortcut.
fn triangle_by_triangle(
    mesh: &TriMesh,
    ball: &Ball,
    pose: &Pose,
    prediction: Real,
    flip: bool,
) -> Vec<String> {
    let dispatcher = DefaultQueryDispatcher;
    // As the mesh's query sees the pair: the ball's pose in the mesh's frame.
    let pos12 = if flip {
        pose.inverse().inverse()
    } else {
        *pose
    };
    let mut out = Vec::new();
    for i in 0..mesh.num_triangles() as u32 {
        let triangle = mesh.triangle(i);
        let near = [triangle.a, triangle.b, triangle.c]
            .iter()
            .any(|v| (*v - pos12.translation).length() < 0.3);
        if !near {
            continue;
        }
        let normals = mesh.triangle_normal_constraints(i);
        let constraints = normals
            .as_ref()
            .map(|n| n as &dyn rapier3d::parry::query::details::NormalConstraints);
        let mut m: Manifold = ContactManifold::with_data(0, 0, ());
        if flip {
            dispatcher
                .contact_manifold_convex_convex(
                    &pos12.inverse(),
                    ball,
                    &triangle,
                    None,
                    constraints,
                    prediction,
                    &mut m,
                )
                .unwrap();
        } else {
            dispatcher
                .contact_manifold_convex_convex(
                    &pos12,
                    &triangle,
                    ball,
                    constraints,
                    None,
                    prediction,
                    &mut m,
                )
                .unwrap();
        }
        if !m.points.is_empty() {
            out.push(geometry(i, &m));
        }
    }
    out.sort();
    out
}

fn trimesh(ground: &Ground, x: (f64, f64), y: (f64, f64)) -> TriMesh {
    let (mesh, _) = ground.meshes(x, y, false).into_iter().next().unwrap();
    let vertices = mesh
        .vertices
        .iter()
        .map(|p| Vector::new(p[0] as Real, p[1] as Real, p[2] as Real))
        .collect();
    TriMesh::with_flags(vertices, mesh.triangles, TriMeshFlags::FIX_INTERNAL_EDGES).unwrap()
}

/// Balls dropped at random over the mesh, from 2 cm into the ground to 3 cm above it, turned at
/// random: the two computations agree on every one, and enough of them touch.
fn check(terrain: Terrain, x: (f64, f64), y: (f64, f64), seed: u64) {
    let ground = terrain.build().unwrap();
    let mesh = trimesh(&ground, x, y);
    let mut rng = SplitMix64::new(seed);
    let mut touching = 0;
    let samples = 300;
    for k in 0..samples {
        let radius = if k % 3 == 0 { 0.05 } else { 0.1 };
        let prediction = if k % 2 == 0 { 0.02 } else { 0.002 };
        let px = rng.uniform(x.0 + 0.2, x.1 - 0.2);
        let py = rng.uniform(y.0 + 0.2, y.1 - 0.2);
        let pz = ground.height_at(px, py) + radius + rng.uniform(-0.02, 0.03);
        let axis = Vector::new(
            rng.uniform(-1.0, 1.0) as Real,
            rng.uniform(-1.0, 1.0) as Real,
            rng.uniform(-1.0, 1.0) as Real,
        );
        let pose = Pose::new(Vector::new(px as Real, py as Real, pz as Real), axis);
        let ball = Ball::new(radius as Real);
        for flip in [false, true] {
            let fast = through_mesh(&mesh, &ball, &pose, prediction as Real, flip);
            let reference = triangle_by_triangle(&mesh, &ball, &pose, prediction as Real, flip);
            assert_eq!(
                fast, reference,
                "ball r {radius} at ({px:.4}, {py:.4}, {pz:.4}), prediction {prediction}, flipped {flip}"
            );
            touching += usize::from(!fast.is_empty());
        }
    }
    // About 60 % of the balls start within reach of the ground; a test where few touched would
    // prove little.
    assert!(
        touching > samples,
        "only {touching} of {} queries touched",
        2 * samples
    );
}

#[test]
fn terrain_2_sinewave_strips() {
    check(Terrain::terrain_2(0.5), (0.4, 1.4), (-0.3, 0.3), 1);
}

#[test]
fn obstacles_grid() {
    let terrain = Terrain::Obstacles {
        seed: 7,
        count: 12,
        height_range_m: [0.01, 0.04],
        radius_range_m: [0.12, 0.25],
        start_x_m: 0.5,
        length_m: 1.0,
        half_width_m: 0.4,
    };
    check(terrain, (0.4, 1.6), (-0.4, 0.4), 2);
}

#[test]
fn terrain_3_steep_sinewave() {
    check(Terrain::terrain_3(0.5), (0.4, 1.4), (-0.3, 0.3), 3);
}

/// rapier leaves an empty manifold's normal as it was (vendor/README.md): every manifold with
/// contacts must still carry its normal in the world, on a mesh turned about two axes so the
/// rotation is not the identity, with a ball rolling over it.
#[test]
fn touching_manifolds_keep_their_world_normals() {
    use rapier3d::prelude::{ColliderBuilder, PhysicsWorld, RigidBodyBuilder, Rotation};
    let ground = Terrain::terrain_2(0.5).build().unwrap();
    let mesh = trimesh(&ground, (0.4, 1.4), (-0.3, 0.3));
    let mut world = PhysicsWorld {
        gravity: Vector::new(0.0, 0.0, -9.81),
        ..PhysicsWorld::default()
    };
    let axis_angle = Vector::new(0.05, -0.08, 0.3);
    let turn = Rotation::from_scaled_axis(axis_angle);
    let ground_collider = world.insert_collider(
        ColliderBuilder::new(rapier3d::geometry::SharedShape::new(mesh)).rotation(axis_angle),
        None,
    );
    let start = turn * Vector::new(0.7, 0.0, (ground.height_at(0.7, 0.0) + 0.12) as Real);
    let ball = world.insert_body(
        RigidBodyBuilder::dynamic()
            .translation(start)
            .linvel(turn * Vector::new(0.8, 0.1, 0.0)),
    );
    world.insert_collider(ColliderBuilder::ball(0.1).friction(0.8), Some(ball));
    let mut touching = 0;
    for _ in 0..400 {
        world.step();
        for pair in world.narrow_phase.contact_pairs() {
            let rotation1 = world.colliders[pair.collider1].rotation();
            assert!(pair.collider1 == ground_collider || pair.collider2 == ground_collider);
            for m in pair.manifolds().iter().filter(|m| !m.points.is_empty()) {
                touching += 1;
                let expected = rotation1 * m.local_n1;
                assert_eq!(m.data.normal, expected, "triangle {}", m.subshape1);
            }
        }
    }
    assert!(
        touching > 100,
        "the ball touched the mesh in only {touching} manifold-steps"
    );
}
