//! Every terrain kind: the mesh against the exact profile, seeds, validation.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use wlv_sim::{Ground, Mesh, Terrain};

fn obstacles(seed: u64) -> Terrain {
    Terrain::Obstacles {
        seed,
        count: 40,
        height_range_m: [0.01, 0.04],
        radius_range_m: [0.12, 0.25],
        start_x_m: 0.5,
        length_m: 3.0,
        half_width_m: 0.4,
    }
}

fn iso(class: char, seed: u64, length_m: f64) -> Terrain {
    Terrain::Iso8608 {
        class,
        seed,
        start_x_m: 0.5,
        length_m,
        track_correlation: 0.5,
        components: 256,
    }
}

fn every_kind() -> Vec<Terrain> {
    vec![
        Terrain::Flat {},
        Terrain::terrain_2(0.8),
        Terrain::terrain_3(0.6),
        obstacles(7),
        Terrain::Slope {
            start_x_m: 0.7,
            angle_deg: 10.0,
            length_m: 1.2,
        },
        Terrain::Step {
            x_m: 1.0012,
            height_m: 0.05,
            edge_m: 0.005,
        },
        iso('C', 3, 4.0),
    ]
}

/// A deterministic spread of points in [0, 1)^2 (a 2-D Halton sequence).
fn halton(i: u32, base: u32) -> f64 {
    let (mut f, mut r, mut i) = (1.0, 0.0, i);
    while i > 0 {
        f /= f64::from(base);
        r += f * f64::from(i % base);
        i /= base;
    }
    r
}

/// The worst |mesh - height_at| over points spread inside every triangle.
fn worst_interpolation_error(g: &Ground, mesh: &Mesh) -> f64 {
    let mut worst: f64 = 0.0;
    for tri in &mesh.triangles {
        let [a, b, c] = tri.map(|i| mesh.vertices[i as usize]);
        for k in 1..8 {
            let (mut u, mut v) = (halton(k, 2), halton(k, 3));
            if u + v > 1.0 {
                (u, v) = (1.0 - u, 1.0 - v);
            }
            let p: Vec<f64> = (0..3)
                .map(|d| a[d] + u * (b[d] - a[d]) + v * (c[d] - a[d]))
                .collect();
            worst = worst.max((p[2] - g.height_at(p[0], p[1])).abs());
        }
    }
    worst
}

/// Vertices lie on the profile, every triangle faces up, and anywhere inside a triangle the
/// mesh is within the stated bound of `height_at`.
#[test]
fn every_kind_meshes_within_its_stated_bound() {
    for t in every_kind() {
        let g = t.build().unwrap();
        let mesh = g.mesh(-1.0, 5.0, 1.0);
        for v in &mesh.vertices {
            assert!((v[2] - g.height_at(v[0], v[1])).abs() < 1e-12, "{t:?}");
        }
        for tri in &mesh.triangles {
            let [a, b, c] = tri.map(|i| mesh.vertices[i as usize]);
            let n_z = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
            assert!(n_z > 0.0, "{t:?}: a triangle faces down");
        }
        let bound = g.mesh_error_bound_m();
        let worst = worst_interpolation_error(&g, &mesh);
        println!("{t:?}: worst {worst:e} m, bound {bound:e} m");
        assert!(
            worst <= bound + 1e-12,
            "{t:?}: error {worst} m > bound {bound} m"
        );
        // the bound is tight enough to mean something: under 1 mm for every bundled kind
        assert!(bound < 1e-3, "{t:?}: bound {bound}");
    }
}

/// The same seed gives the same ground; another seed another.
#[test]
fn seeded_terrains_are_reproducible() {
    for (a, b, c) in [
        (obstacles(7), obstacles(7), obstacles(8)),
        (iso('D', 1, 6.0), iso('D', 1, 6.0), iso('D', 2, 6.0)),
    ] {
        let (ga, gb, gc) = (a.build().unwrap(), b.build().unwrap(), c.build().unwrap());
        let pts: Vec<(f64, f64)> = (0..500)
            .map(|i| (0.5 + 3.0 * halton(i, 2), -0.4 + 0.8 * halton(i, 3)))
            .collect();
        assert!(pts
            .iter()
            .all(|&(x, y)| ga.height_at(x, y).to_bits() == gb.height_at(x, y).to_bits()));
        assert!(pts
            .iter()
            .any(|&(x, y)| (ga.height_at(x, y) - gc.height_at(x, y)).abs() > 1e-3));
    }
}

/// Bumps have the heights asked for, never overlap into a taller mound, and sit in the field
/// (centres within it, so a bump reaches out by at most its radius, 0.25 m).
#[test]
fn obstacles_stay_within_their_ranges() {
    let g = obstacles(11).build().unwrap();
    let mut highest: f64 = 0.0;
    for i in 0..20_000 {
        let (x, y) = (-0.5 + 5.0 * halton(i, 2), -1.0 + 2.0 * halton(i, 3));
        let h = g.height_at(x, y);
        assert!((0.0..=0.04 + 1e-12).contains(&h), "h({x}, {y}) = {h}");
        if !(0.25..=3.75).contains(&x) || y.abs() > 0.65 {
            assert_eq!(h, 0.0, "a bump outside the field at ({x}, {y})");
        }
        highest = highest.max(h);
    }
    assert!(highest > 0.02, "highest point {highest}");
    let (lo, hi) = g.feature_x_range().unwrap();
    assert!(lo >= 0.25 && hi <= 3.75 && hi > lo);
}

/// An ISO 8608 road has the variance its class's PSD integrates to, and each class up is
/// rougher by a factor 2 in RMS (4 in PSD).
#[test]
fn iso_8608_profiles_have_their_class_variance() {
    // over the band the variance is Gd(n0) n0^2 (1/n_lo - 1/n_hi) (the cosines' a^2/2 add up
    // to that, up to the midpoint rule); measure it away from the fades on a long road
    let expected = |k: i32| {
        let gd0 = 16e-6 * 4f64.powi(k);
        (gd0 * 0.01 * (1.0 / 0.011 - 1.0 / 2.83)).sqrt()
    };
    let mut rms_by_class = Vec::new();
    for (k, class) in ['A', 'C', 'E'].into_iter().enumerate() {
        let mut mean_sq = 0.0;
        let seeds = 8;
        for seed in 0..seeds {
            let g = iso(class, seed, 400.0).build().unwrap();
            let n = 20_000;
            let ms: f64 = (0..n)
                .map(|i| {
                    g.height_at(2.0 + 396.0 * f64::from(i) / f64::from(n), -0.2)
                        .powi(2)
                })
                .sum::<f64>()
                / f64::from(n);
            mean_sq += ms / seeds as f64;
        }
        let rms = mean_sq.sqrt();
        let want = expected(2 * k as i32);
        println!("class {class}: rms {rms:.5} m, expected {want:.5} m");
        assert!(
            (rms / want - 1.0).abs() < 0.2,
            "class {class}: {rms} vs {want}"
        );
        rms_by_class.push(rms);
    }
    // A -> C -> E: two classes up each, RMS x4
    for w in rms_by_class.windows(2) {
        assert!((w[1] / w[0] - 4.0).abs() < 1.2, "{rms_by_class:?}");
    }
}

/// The two tracks of an ISO road correlate as asked.
#[test]
fn iso_track_correlation_is_what_was_asked() {
    for want in [0.0, 0.5, 1.0] {
        let t = Terrain::Iso8608 {
            class: 'B',
            seed: 5,
            start_x_m: 0.0,
            length_m: 2000.0,
            track_correlation: want,
            components: 512,
        };
        let g = t.build().unwrap();
        let (mut rr, mut ll, mut rl) = (0.0, 0.0, 0.0);
        for i in 0..50_000 {
            let x = 2.0 + 1996.0 * f64::from(i) / 50_000.0;
            let (r, l) = (g.height_at(x, -0.2), g.height_at(x, 0.2));
            rr += r * r;
            ll += l * l;
            rl += r * l;
        }
        let got = rl / (rr * ll).sqrt();
        assert!((got - want).abs() < 0.15, "asked {want}, got {got}");
    }
}

/// A step reaches its height at the end of its edge; a slope its grade.
#[test]
fn slope_and_step_have_their_shape() {
    let g = Terrain::Step {
        x_m: 1.0,
        height_m: 0.05,
        edge_m: 0.01,
    }
    .build()
    .unwrap();
    assert_eq!(g.height_at(0.999, 0.3), 0.0);
    assert!((g.height_at(1.005, 0.3) - 0.025).abs() < 1e-12);
    assert!((g.height_at(2.0, -0.3) - 0.05).abs() < 1e-12);
    let g = Terrain::Slope {
        start_x_m: 1.0,
        angle_deg: 10.0,
        length_m: 2.0,
    }
    .build()
    .unwrap();
    let grade = (g.height_at(2.0, 0.0) - g.height_at(1.5, 0.0)) / 0.5;
    assert!((grade - 10f64.to_radians().tan()).abs() < 1e-12);
    assert!((g.height_at(5.0, 0.0) - 2.0 * 10f64.to_radians().tan()).abs() < 1e-12);
}

/// Out-of-range fields are errors that name the field.
#[test]
fn bad_terrains_name_the_field() {
    let cases = [
        (
            Terrain::Sinewave {
                wavelength_m: 0.0,
                amplitude_m: 0.04,
                periods: 3,
                start_x_m: 0.0,
                left_lead_periods: 0.0,
            },
            "terrain.wavelength_m",
        ),
        (
            Terrain::Obstacles {
                seed: 0,
                count: 3,
                height_range_m: [0.05, 0.01],
                radius_range_m: [0.1, 0.2],
                start_x_m: 0.0,
                length_m: 1.0,
                half_width_m: 0.4,
            },
            "terrain.height_range_m",
        ),
        (iso('Z', 0, 10.0), "terrain.class"),
        (iso('A', 0, 1.0), "terrain.length_m"),
        (
            Terrain::Step {
                x_m: 0.0,
                height_m: f64::NAN,
                edge_m: 0.005,
            },
            "terrain.height_m",
        ),
        (
            Terrain::Slope {
                start_x_m: 0.0,
                angle_deg: 60.0,
                length_m: 1.0,
            },
            "terrain.angle_deg",
        ),
    ];
    for (t, field) in cases {
        let e = t.build().expect_err("rejected");
        assert!(e.to_string().contains(field), "{t:?}: {e}");
    }
}

fn patch(terrain: Terrain, origin_m: [f64; 2], yaw_deg: f64) -> wlv_sim::Patch {
    wlv_sim::Patch {
        terrain,
        origin_m,
        yaw_deg,
        along_m: None,
        width_m: 1.2,
        // a patch cut off at its edges ends in a one-cell ramp, which no bound covers
        fade_m: 0.3,
        friction: None,
    }
}

/// Every kind placed in the plane, on and off the axes, each fading in, one icy.
fn course_ground() -> Terrain {
    let mut fading = patch(
        Terrain::Slope {
            start_x_m: -0.6,
            angle_deg: 10.0,
            length_m: 1.2,
        },
        [9.0, 2.0],
        90.0,
    );
    fading.along_m = Some([-0.9, 0.9]);
    fading.width_m = 2.0;
    fading.fade_m = 0.3;
    let mut ice = patch(Terrain::Flat {}, [3.0, -2.0], 0.0);
    ice.fade_m = 0.0;
    ice.along_m = Some([0.0, 2.0]);
    ice.friction = Some(0.2);
    Terrain::Composite {
        patch: vec![
            patch(Terrain::terrain_2(0.0), [0.0, 0.0], 0.0),
            patch(Terrain::terrain_3(0.2), [3.0, 0.0], 180.0),
            patch(obstacles(3), [5.0, 0.0], 0.0),
            patch(iso('D', 4, 3.0), [6.0, 3.0], 90.0),
            patch(Terrain::terrain_2(0.0), [1.0, 3.0], 30.0),
            fading,
            ice,
        ],
    }
}

#[test]
fn a_composite_meshes_within_its_stated_bound_with_one_mesh_per_friction() {
    let g = course_ground().build().unwrap();
    let meshes = g.meshes((-1.0, 12.0), (-3.0, 6.0), false);
    assert_eq!(meshes.len(), 2, "the plant's friction and the ice's");
    assert_eq!((meshes[0].1, meshes[1].1), (None, Some(0.2)));
    let bound = g.mesh_error_bound_m();
    let mut worst: f64 = 0.0;
    for (mesh, _) in &meshes {
        for v in &mesh.vertices {
            assert!((v[2] - g.height_at(v[0], v[1])).abs() < 1e-12);
        }
        // the 2 um rows on a track jump are the jump itself: not interpolation
        let kept = Mesh {
            vertices: mesh.vertices.clone(),
            triangles: mesh
                .triangles
                .iter()
                .copied()
                .filter(|t| {
                    let [a, b, c] = t.map(|i| mesh.vertices[i as usize]);
                    let span = |d: usize| a[d].max(b[d]).max(c[d]) - a[d].min(b[d]).min(c[d]);
                    span(0) > 1e-5 && span(1) > 1e-5
                })
                .collect(),
        };
        for tri in &kept.triangles {
            let [a, b, c] = tri.map(|i| kept.vertices[i as usize]);
            let n_z = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
            assert!(n_z > 0.0, "a triangle faces down");
        }
        worst = worst.max(worst_interpolation_error(&g, &kept));
    }
    println!("composite: worst {worst:e} m, bound {bound:e} m");
    assert!(worst <= bound, "error {worst} m > bound {bound} m");
    // the bound sums the patches' own bounds: loose where they do not overlap
    assert!(worst > 0.0 && bound < 1e-2, "{worst} {bound}");
}

#[test]
fn patches_add_their_heights_in_their_own_frames_and_carry_their_friction() {
    let g = course_ground().build().unwrap();
    // terrain 2 along +x from (0, 0): its second crest at x = 0.6 (inside the fades)
    assert!((g.height_at(0.6, 0.1) - 0.08).abs() < 1e-12);
    // terrain 3 turned 180 deg from (3, 0): its x runs toward -x, so its left track is y < 0
    let t3 = Terrain::terrain_3(0.2).build().unwrap();
    assert!((g.height_at(2.5, -0.2) - t3.height_at(0.5, 0.2)).abs() < 1e-12);
    // the fade: at a footprint's edge a patch adds nothing
    assert!(g.height_at(0.6, 0.6).abs() < 1e-12);
    // outside every footprint: flat
    assert_eq!(g.height_at(-0.5, -2.9), 0.0);
    // two patches over one place add
    let two = Terrain::Composite {
        patch: vec![
            patch(Terrain::terrain_2(0.0), [0.0, 0.0], 0.0),
            patch(Terrain::terrain_2(0.0), [0.0, 0.0], 0.0),
        ],
    }
    .build()
    .unwrap();
    assert!((two.height_at(0.6, 0.0) - 0.16).abs() < 1e-12);
    assert_eq!(g.friction_at(4.0, -2.0), Some(0.2));
    assert_eq!(g.friction_at(4.0, -3.0), None);
    // the slope turned 90 deg: its x is the world's y, so it rises along +y
    assert!(g.height_at(9.0, 2.5) > g.height_at(9.0, 1.5) + 0.1);
}

#[test]
fn a_bad_patch_is_named_by_its_index_and_field() {
    let mut t = course_ground();
    if let Terrain::Composite { patch } = &mut t {
        patch[1].terrain = Terrain::Sinewave {
            wavelength_m: 0.01,
            amplitude_m: 0.04,
            periods: 3,
            start_x_m: 0.0,
            left_lead_periods: 0.0,
        };
        patch[2].fade_m = -1.0;
    }
    let e = t.build().unwrap_err().to_string();
    assert!(e.contains("terrain.patch[1].wavelength_m"), "{e}");
    let mut flat = Terrain::Composite {
        patch: vec![patch(Terrain::Flat {}, [0.0, 0.0], 0.0)],
    };
    if let Terrain::Composite { patch } = &mut flat {
        patch[0].fade_m = 0.0;
    }
    let e = flat.build().unwrap_err().to_string();
    assert!(e.contains("terrain.patch[0].along_m"), "{e}");
    if let Terrain::Composite { patch } = &mut flat {
        patch[0].along_m = Some([0.0, 1.0]);
        patch[0].friction = Some(5.0);
    }
    let e = flat.build().unwrap_err().to_string();
    assert!(
        e.contains("terrain.patch[0].friction") && e.contains("0.01..2"),
        "{e}"
    );
}

/// Each range check of a patch, one out-of-range value at a time (the rest valid): refused,
/// naming `terrain.patch[0].<field>`.
#[test]
fn every_patch_range_check_names_its_field() {
    type Change = fn(&mut wlv_sim::Patch);
    let cases: [(&str, Change); 14] = [
        ("origin_m[0]", |p| p.origin_m[0] = f64::NAN),
        ("origin_m[1]", |p| p.origin_m[1] = 2e4),
        ("yaw_deg", |p| p.yaw_deg = 400.0),
        ("width_m", |p| p.width_m = 0.0),
        ("width_m", |p| p.width_m = 200.0),
        ("along_m", |p| p.along_m = Some([1.0, 1.0])),
        ("along_m", |p| p.along_m = Some([0.0, 2000.0])),
        ("along_m", |p| p.along_m = Some([f64::NAN, 1.0])),
        ("fade_m", |p| p.fade_m = -0.1),
        // more than half the 1.2 m width
        ("fade_m", |p| p.fade_m = 0.7),
        ("fade_m", |p| p.fade_m = f64::INFINITY),
        ("friction", |p| p.friction = Some(0.001)),
        ("friction", |p| p.friction = Some(5.0)),
        ("kind", |p| p.terrain = Terrain::Composite { patch: vec![] }),
    ];
    let base = patch(Terrain::terrain_2(0.0), [0.0, 0.0], 0.0);
    let ground = |p: wlv_sim::Patch| Terrain::Composite { patch: vec![p] }.validate();
    assert!(ground(base.clone()).is_ok());
    for (field, change) in cases {
        let mut p = base.clone();
        change(&mut p);
        let e = ground(p).expect_err(field).to_string();
        assert!(
            e.contains(&format!("terrain.patch[0].{field}")),
            "{field}: {e}"
        );
    }
}

/// The footprints seen from above: one per patch, each the kind it is, the ice with its
/// friction; the terrain rises only inside them (sampled on a 5 cm grid), and the friction is
/// the ice's exactly inside its corners. A plain kind spans every y over its x range.
#[test]
fn footprints_are_where_the_patches_are() {
    let g = course_ground().build().unwrap();
    let prints = g.footprints();
    let kinds: Vec<&str> = prints.iter().map(|p| p.kind).collect();
    assert_eq!(
        kinds,
        [
            "sinewave",
            "sinewave",
            "obstacles",
            "iso8608",
            "sinewave",
            "slope",
            "flat"
        ]
    );
    assert_eq!(prints[6].friction, Some(0.2));
    assert!(prints[..6].iter().all(|p| p.friction.is_none()));
    // inside a convex quadrilateral given counter-clockwise (with a hair of margin)
    let inside = |c: &[(f64, f64); 4], x: f64, y: f64, margin: f64| {
        (0..4).all(|i| {
            let (a, b) = (c[i], c[(i + 1) % 4]);
            let len = (b.0 - a.0).hypot(b.1 - a.1);
            ((b.0 - a.0) * (y - a.1) - (b.1 - a.1) * (x - a.0)) / len >= -margin
        })
    };
    let corners: Vec<[(f64, f64); 4]> = prints.iter().map(|p| p.corners.unwrap()).collect();
    for i in 0..=260 {
        for j in 0..=180 {
            let (x, y) = (-1.0 + 0.05 * f64::from(i), -3.0 + 0.05 * f64::from(j));
            if g.height_at(x, y).abs() > 1e-9 {
                assert!(
                    corners.iter().any(|c| inside(c, x, y, 1e-6)),
                    "({x}, {y}) rises outside every footprint"
                );
            }
            let icy = inside(&corners[6], x, y, -1e-6);
            if icy {
                assert_eq!(g.friction_at(x, y), Some(0.2), "({x}, {y})");
            } else if !inside(&corners[6], x, y, 1e-6) {
                assert_eq!(g.friction_at(x, y), None, "({x}, {y})");
            }
        }
    }
    let plain = Terrain::terrain_2(0.0).build().unwrap().footprints();
    assert_eq!(plain.len(), 1);
    assert_eq!((plain[0].kind, plain[0].corners), ("sinewave", None));
    assert!((plain[0].x_range.1 - plain[0].x_range.0 - 2.0).abs() < 1e-12);
    assert!(Terrain::Flat {}.build().unwrap().footprints().is_empty());
}
