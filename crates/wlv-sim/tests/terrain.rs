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
