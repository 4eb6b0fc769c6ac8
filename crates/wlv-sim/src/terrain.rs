//! Terrains: a serde description ([`Terrain`]), the built ground ([`Ground`]) with its exact
//! `height_at`, and the rapier trimesh made from it with a stated error bound.

use crate::rng::SplitMix64;
use crate::SimError;
use std::f64::consts::{PI, TAU};

/// One terrain. Heights are above the flat ground plane z = 0. Seeded kinds give the same
/// ground for the same seed on every machine (the generator is wlv's own SplitMix64).
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(
    feature = "serde",
    serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)
)]
pub enum Terrain {
    /// Flat ground at z = 0 (a struct variant so that unknown fields are rejected).
    Flat {},
    /// Sine waves along x starting at a trough (thesis Eq 4-11, 6.4): over each track,
    /// `h(s) = amplitude (1 - cos(2 pi s / wavelength))` for `0 <= s <= periods * wavelength`,
    /// where `s = x - start_x_m` on the right track (y < 0) and `s = x - start_x_m + lead` on
    /// the left (y >= 0), `lead = left_lead_periods * wavelength`. Flat elsewhere.
    Sinewave {
        /// Wavelength, m (thesis 0.400).
        wavelength_m: f64,
        /// Amplitude, m: half the peak-to-peak height (thesis 0.040).
        amplitude_m: f64,
        /// Number of whole periods on each track (terrain 2: 5, terrain 3: 3).
        periods: u32,
        /// Where the right track's waves start, m.
        start_x_m: f64,
        /// How far the left track's waves lead the right's, in periods (terrain 3: 0.5).
        left_lead_periods: f64,
    },
    /// Scattered smooth bumps (the thesis's terrain 1): `count` raised-cosine domes
    /// `h = height (1 + cos(pi r / radius)) / 2` for `r < radius`, centres uniform over
    /// `start_x_m..start_x_m + length_m` and `|y| <= half_width_m`, heights and radii uniform in
    /// their ranges. Domes never overlap (a candidate that would is drawn again, up to 100
    /// times), so the surface stays smooth and the mesh bound holds.
    Obstacles {
        /// Seed of the generator.
        seed: u64,
        /// Number of bumps.
        count: u32,
        /// Lowest and highest bump, m.
        height_range_m: [f64; 2],
        /// Smallest and largest base radius, m.
        radius_range_m: [f64; 2],
        /// Where the field starts, m.
        start_x_m: f64,
        /// Its length along x, m.
        length_m: f64,
        /// Half its width, m (the wheels run at |y| of about 0.25 m).
        half_width_m: f64,
    },
    /// A ramp: flat, then rising at `angle_deg` over `length_m` along x, then flat at the top.
    Slope {
        /// Where the ramp starts, m.
        start_x_m: f64,
        /// Its angle, degrees (negative goes down).
        angle_deg: f64,
        /// Its horizontal length, m.
        length_m: f64,
    },
    /// A step of `height_m` at `x_m`, its edge a ramp `edge_m` wide (a trimesh cannot hold a
    /// vertical face under a rolling wheel; 5 mm is a sharp kerb to a 0.1 m wheel).
    Step {
        /// Where the edge starts, m.
        x_m: f64,
        /// Height, m (negative: a step down).
        height_m: f64,
        /// Width of the edge, m. Default in scenarios 0.005.
        edge_m: f64,
    },
    /// A random road profile of ISO 8608 class A (smoothest) to H: displacement PSD
    /// `Gd(n) = Gd(n0) (n / n0)^-2`, `n0 = 0.1` cycles/m, `Gd(n0) = 16e-6 * 4^k` m^3 for class
    /// index k (A = 0), synthesised as a sum of `components` cosines with seeded phases over the
    /// standard's band 0.011..2.83 cycles/m. The two tracks share `track_correlation` of their
    /// profile (1: identical, 0: independent). The road fades in and out over 1 m (raised
    /// cosine) so it joins the flat ground smoothly.
    Iso8608 {
        /// Class letter, "A" to "H".
        class: char,
        /// Seed of the generator.
        seed: u64,
        /// Where the road starts, m.
        start_x_m: f64,
        /// Its length, m.
        length_m: f64,
        /// How alike the two tracks are, 0..1.
        track_correlation: f64,
        /// Number of cosines per track.
        components: u32,
    },
}

/// A triangle mesh: vertices and counter-clockwise (seen from above) index triples.
#[derive(Clone, Debug, Default)]
pub struct Mesh {
    /// Vertices, m.
    pub vertices: Vec<[f64; 3]>,
    /// Triangles.
    pub triangles: Vec<[u32; 3]>,
}

/// The mesh's spacing along x, m. Chords of the sine sag below the arc by at most
/// `A (2 pi / lambda)^2 dx^2 / 8`: 0.031 mm for the thesis's wave at 5 mm.
pub const MESH_DX_M: f64 = 0.005;

/// The mesh's spacing along x and y where the ground varies across (obstacles), m. Coarser
/// than [`MESH_DX_M`] because a ball wheel's contact test visits every triangle under its
/// 0.2 x 0.2 m bounding box: at 5 x 10 mm that is 1600 triangles a wheel and the run slows
/// fivefold; at 10 x 20 mm, 200.
pub const MESH_DXY_2D_M: (f64, f64) = (0.01, 0.02);

/// The ISO 8608 band, cycles/m.
const ISO_BAND: (f64, f64) = (0.011, 2.83);
/// The ISO road's fade-in and fade-out length, m.
const ISO_FADE_M: f64 = 1.0;

#[derive(Clone, Copy, Debug, PartialEq)]
struct Bump {
    x: f64,
    y: f64,
    height: f64,
    radius: f64,
}

#[derive(Clone, Copy, Debug, PartialEq)]
struct Wave {
    amplitude: f64,
    /// rad/m
    k: f64,
    phase: f64,
}

#[derive(Clone, Debug, PartialEq)]
enum Detail {
    None,
    Bumps(Vec<Bump>),
    /// Right and left tracks.
    Road([Vec<Wave>; 2]),
}

/// A terrain made ready: its random parts drawn, its heights exact.
#[derive(Clone, Debug, PartialEq)]
pub struct Ground {
    terrain: Terrain,
    detail: Detail,
}

fn bad(field: &'static str, value: f64, allowed: &'static str) -> SimError {
    SimError::invalid(field, value, allowed)
}

fn require(
    field: &'static str,
    value: f64,
    ok: bool,
    allowed: &'static str,
) -> Result<(), SimError> {
    if value.is_finite() && ok {
        Ok(())
    } else {
        Err(bad(field, value, allowed))
    }
}

fn range_ok(r: [f64; 2], min: f64) -> bool {
    r[0].is_finite() && r[1].is_finite() && r[0] >= min && r[1] >= r[0]
}

/// The ISO 8608 class index (A = 0 .. H = 7).
fn iso_class_index(class: char) -> Option<u32> {
    let c = class.to_ascii_uppercase();
    ('A'..='H')
        .contains(&c)
        .then(|| u32::from(c) - u32::from('A'))
}

impl Terrain {
    /// The thesis's terrain 2: 5 symmetric periods.
    pub fn terrain_2(start_x_m: f64) -> Self {
        Terrain::Sinewave {
            wavelength_m: 0.4,
            amplitude_m: 0.04,
            periods: 5,
            start_x_m,
            left_lead_periods: 0.0,
        }
    }

    /// The thesis's terrain 3: 3 periods, the left track half a period ahead.
    pub fn terrain_3(start_x_m: f64) -> Self {
        Terrain::Sinewave {
            wavelength_m: 0.4,
            amplitude_m: 0.04,
            periods: 3,
            start_x_m,
            left_lead_periods: 0.5,
        }
    }

    /// Checks the description and draws its random parts.
    pub fn build(&self) -> Result<Ground, SimError> {
        let detail = match *self {
            Terrain::Flat {} => Detail::None,
            Terrain::Sinewave {
                wavelength_m,
                amplitude_m,
                start_x_m,
                left_lead_periods,
                ..
            } => {
                require(
                    "terrain.wavelength_m",
                    wavelength_m,
                    wavelength_m >= 0.05,
                    ">= 0.05 m",
                )?;
                require(
                    "terrain.amplitude_m",
                    amplitude_m,
                    amplitude_m.abs() <= 0.5,
                    "-0.5..0.5 m",
                )?;
                require("terrain.start_x_m", start_x_m, true, "finite")?;
                require(
                    "terrain.left_lead_periods",
                    left_lead_periods,
                    left_lead_periods.abs() <= 100.0,
                    "-100..100",
                )?;
                Detail::None
            }
            Terrain::Obstacles {
                seed,
                count,
                height_range_m,
                radius_range_m,
                start_x_m,
                length_m,
                half_width_m,
            } => {
                require(
                    "terrain.height_range_m",
                    height_range_m[0],
                    range_ok(height_range_m, 0.0) && height_range_m[1] <= 0.3,
                    "[low, high] with 0 <= low <= high <= 0.3 m",
                )?;
                require(
                    "terrain.radius_range_m",
                    radius_range_m[0],
                    range_ok(radius_range_m, 0.03) && radius_range_m[1] <= 2.0,
                    "[low, high] with 0.03 <= low <= high <= 2 m",
                )?;
                require("terrain.start_x_m", start_x_m, true, "finite")?;
                require(
                    "terrain.length_m",
                    length_m,
                    length_m > 0.0 && length_m <= 1000.0,
                    "0 < length <= 1000 m",
                )?;
                require(
                    "terrain.half_width_m",
                    half_width_m,
                    half_width_m > 0.0 && half_width_m <= 2.0,
                    "0 < half width <= 2 m",
                )?;
                require(
                    "terrain.count",
                    f64::from(count),
                    count <= 10_000,
                    "0..10000",
                )?;
                let mut rng = SplitMix64::new(seed);
                let mut bumps: Vec<Bump> = Vec::with_capacity(count as usize);
                for _ in 0..count {
                    for _attempt in 0..100 {
                        let b = Bump {
                            x: start_x_m + rng.uniform(0.0, length_m),
                            y: rng.uniform(-half_width_m, half_width_m),
                            height: rng.uniform(height_range_m[0], height_range_m[1]),
                            radius: rng.uniform(radius_range_m[0], radius_range_m[1]),
                        };
                        let free = bumps
                            .iter()
                            .all(|o| (o.x - b.x).hypot(o.y - b.y) >= o.radius + b.radius);
                        if free {
                            bumps.push(b);
                            break;
                        }
                    }
                }
                Detail::Bumps(bumps)
            }
            Terrain::Slope {
                start_x_m,
                angle_deg,
                length_m,
            } => {
                require("terrain.start_x_m", start_x_m, true, "finite")?;
                require(
                    "terrain.angle_deg",
                    angle_deg,
                    angle_deg.abs() <= 45.0,
                    "-45..45 deg",
                )?;
                require(
                    "terrain.length_m",
                    length_m,
                    length_m > 0.0 && length_m <= 1000.0,
                    "0 < length <= 1000 m",
                )?;
                Detail::None
            }
            Terrain::Step {
                x_m,
                height_m,
                edge_m,
            } => {
                require("terrain.x_m", x_m, true, "finite")?;
                require(
                    "terrain.height_m",
                    height_m,
                    height_m.abs() <= 0.5,
                    "-0.5..0.5 m",
                )?;
                require(
                    "terrain.edge_m",
                    edge_m,
                    (0.001..=1.0).contains(&edge_m),
                    "0.001..1 m",
                )?;
                Detail::None
            }
            Terrain::Iso8608 {
                class,
                seed,
                start_x_m,
                length_m,
                track_correlation,
                components,
            } => {
                let k = iso_class_index(class)
                    .ok_or_else(|| bad("terrain.class", f64::from(u32::from(class)), "A to H"))?;
                require("terrain.start_x_m", start_x_m, true, "finite")?;
                require(
                    "terrain.length_m",
                    length_m,
                    (2.0 * ISO_FADE_M..=10_000.0).contains(&length_m),
                    "2..10000 m",
                )?;
                require(
                    "terrain.track_correlation",
                    track_correlation,
                    (0.0..=1.0).contains(&track_correlation),
                    "0..1",
                )?;
                require(
                    "terrain.components",
                    f64::from(components),
                    (8..=4096).contains(&components),
                    "8..4096",
                )?;
                let gd0 = 16e-6 * 4f64.powi(k as i32);
                let n0 = 0.1;
                let (n_lo, n_hi) = ISO_BAND;
                let dn = (n_hi - n_lo) / f64::from(components);
                let mut rng = SplitMix64::new(seed);
                // the independent part sits half a bin off the shared one's frequencies, so
                // the tracks' cross terms average out along the road
                let mut draw = |offset: f64| -> Vec<Wave> {
                    (0..components)
                        .map(|i| {
                            let n = n_lo + (f64::from(i) + offset) * dn;
                            let gd = gd0 * (n / n0).powi(-2);
                            Wave {
                                amplitude: (2.0 * gd * dn).sqrt(),
                                k: TAU * n,
                                phase: rng.uniform(0.0, TAU),
                            }
                        })
                        .collect()
                };
                let shared = draw(0.25);
                let own = draw(0.75);
                let c = track_correlation;
                let s = (1.0 - c * c).max(0.0).sqrt();
                // left = c * right + sqrt(1 - c^2) * independent: same PSD, correlation c
                let mut left: Vec<Wave> = shared
                    .iter()
                    .map(|w| Wave {
                        amplitude: w.amplitude * c,
                        ..*w
                    })
                    .collect();
                left.extend(own.iter().map(|w| Wave {
                    amplitude: w.amplitude * s,
                    ..*w
                }));
                left.retain(|w| w.amplitude > 0.0);
                Detail::Road([shared, left])
            }
        };
        Ok(Ground {
            terrain: self.clone(),
            detail,
        })
    }
}

/// Raised-cosine window over `0..len`, rising and falling over `fade` at each end.
fn fade_window(s: f64, len: f64, fade: f64) -> f64 {
    if s <= 0.0 || s >= len {
        0.0
    } else if s < fade {
        0.5 * (1.0 - (PI * s / fade).cos())
    } else if s > len - fade {
        0.5 * (1.0 - (PI * (len - s) / fade).cos())
    } else {
        1.0
    }
}

impl Ground {
    /// The description it was built from.
    pub fn terrain(&self) -> &Terrain {
        &self.terrain
    }

    /// The exact ground height at (x, y), m.
    pub fn height_at(&self, x: f64, y: f64) -> f64 {
        match (&self.terrain, &self.detail) {
            (
                &Terrain::Sinewave {
                    wavelength_m,
                    amplitude_m,
                    periods,
                    start_x_m,
                    left_lead_periods,
                },
                _,
            ) => {
                let lead = if y >= 0.0 {
                    left_lead_periods * wavelength_m
                } else {
                    0.0
                };
                let s = x - start_x_m + lead;
                if s <= 0.0 || s >= f64::from(periods) * wavelength_m {
                    0.0
                } else {
                    amplitude_m * (1.0 - (TAU * s / wavelength_m).cos())
                }
            }
            (_, Detail::Bumps(bumps)) => bumps
                .iter()
                .map(|b| {
                    let r = (x - b.x).hypot(y - b.y);
                    if r < b.radius {
                        b.height * 0.5 * (1.0 + (PI * r / b.radius).cos())
                    } else {
                        0.0
                    }
                })
                .sum(),
            (
                &Terrain::Slope {
                    start_x_m,
                    angle_deg,
                    length_m,
                },
                _,
            ) => (x - start_x_m).clamp(0.0, length_m) * angle_deg.to_radians().tan(),
            (
                &Terrain::Step {
                    x_m,
                    height_m,
                    edge_m,
                },
                _,
            ) => height_m * ((x - x_m) / edge_m).clamp(0.0, 1.0),
            (
                &Terrain::Iso8608 {
                    start_x_m,
                    length_m,
                    ..
                },
                Detail::Road(tracks),
            ) => {
                let s = x - start_x_m;
                let w = fade_window(s, length_m, ISO_FADE_M);
                if w == 0.0 {
                    return 0.0;
                }
                let track = if y >= 0.0 { &tracks[1] } else { &tracks[0] };
                w * track
                    .iter()
                    .map(|c| c.amplitude * (c.k * s + c.phase).cos())
                    .sum::<f64>()
            }
            _ => 0.0,
        }
    }

    /// The x range where the terrain is not flat, over both tracks, m; `None` for flat ground.
    pub fn feature_x_range(&self) -> Option<(f64, f64)> {
        match (&self.terrain, &self.detail) {
            (Terrain::Flat {}, _) => None,
            (
                &Terrain::Sinewave {
                    wavelength_m,
                    periods,
                    start_x_m,
                    left_lead_periods,
                    ..
                },
                _,
            ) => {
                let lead = left_lead_periods * wavelength_m;
                Some((
                    start_x_m - lead.max(0.0),
                    start_x_m + f64::from(periods) * wavelength_m - lead.min(0.0),
                ))
            }
            (_, Detail::Bumps(bumps)) => {
                let lo = bumps
                    .iter()
                    .map(|b| b.x - b.radius)
                    .fold(f64::MAX, f64::min);
                let hi = bumps
                    .iter()
                    .map(|b| b.x + b.radius)
                    .fold(f64::MIN, f64::max);
                (lo <= hi).then_some((lo, hi))
            }
            (
                &Terrain::Slope {
                    start_x_m,
                    length_m,
                    ..
                },
                _,
            ) => Some((start_x_m, start_x_m + length_m)),
            (&Terrain::Step { x_m, edge_m, .. }, _) => Some((x_m, x_m + edge_m)),
            (
                &Terrain::Iso8608 {
                    start_x_m,
                    length_m,
                    ..
                },
                _,
            ) => Some((start_x_m, start_x_m + length_m)),
            _ => None,
        }
    }

    /// The largest vertical distance between the mesh and `height_at` anywhere on the mesh, m:
    /// linear interpolation over a triangle of side lengths `dx`, `dy` errs by at most
    /// `M (dx^2 + dy^2) / 8` where `M` bounds the second derivative along any direction.
    /// Piecewise-linear kinds (flat, slope, step) have their kinks on mesh vertices: exact.
    pub fn mesh_error_bound_m(&self) -> f64 {
        let dx2 = MESH_DX_M * MESH_DX_M;
        match (&self.terrain, &self.detail) {
            (
                &Terrain::Sinewave {
                    wavelength_m,
                    amplitude_m,
                    ..
                },
                _,
            ) => amplitude_m.abs() * (TAU / wavelength_m).powi(2) * dx2 / 8.0,
            (_, Detail::Bumps(bumps)) => {
                let m = bumps
                    .iter()
                    .map(|b| b.height * 0.5 * (PI / b.radius).powi(2))
                    .fold(0.0, f64::max);
                let (dx, dy) = MESH_DXY_2D_M;
                m * (dx * dx + dy * dy) / 8.0
            }
            (_, Detail::Road(tracks)) => {
                // h = w p: |h''| <= |w''| sum a + 2 |w'| sum a k + sum a k^2
                let (w1, w2) = (
                    PI / (2.0 * ISO_FADE_M),
                    PI * PI / (2.0 * ISO_FADE_M.powi(2)),
                );
                tracks
                    .iter()
                    .map(|t| {
                        let (a, ak, akk) = t.iter().fold((0.0, 0.0, 0.0), |acc, c| {
                            (
                                acc.0 + c.amplitude,
                                acc.1 + c.amplitude * c.k,
                                acc.2 + c.amplitude * c.k * c.k,
                            )
                        });
                        (w2 * a + 2.0 * w1 * ak + akk) * dx2 / 8.0
                    })
                    .fold(0.0, f64::max)
            }
            _ => 0.0,
        }
    }

    /// Where the profile has kinks along x (placed on mesh vertices).
    fn kinks_x(&self) -> Vec<f64> {
        match self.terrain {
            Terrain::Slope {
                start_x_m,
                length_m,
                ..
            } => vec![start_x_m, start_x_m + length_m],
            Terrain::Step { x_m, edge_m, .. } => vec![x_m, x_m + edge_m],
            _ => Vec::new(),
        }
    }

    /// The strips across y: `(y0, y1, rows)`. A profile that differs between the tracks gets
    /// one strip per track, so the jump at y = 0 is not smeared over a triangle.
    fn strips(&self, half_width_m: f64, dy: f64) -> Vec<(f64, f64, u32)> {
        match (&self.terrain, &self.detail) {
            (
                &Terrain::Obstacles {
                    half_width_m: w, ..
                },
                Detail::Bumps(bumps),
            ) => {
                let r = bumps.iter().map(|b| b.radius).fold(0.0, f64::max);
                let inner = (w + r).min(half_width_m);
                let rows = ((2.0 * inner) / dy).ceil().max(1.0) as u32;
                let mut s = vec![(-inner, inner, rows)];
                if inner < half_width_m {
                    s.push((-half_width_m, -inner, 1));
                    s.push((inner, half_width_m, 1));
                }
                s
            }
            _ => vec![(-half_width_m, -1e-6, 1), (1e-6, half_width_m, 1)],
        }
    }

    /// The mesh over `x_min..x_max` and `|y| <= half_width_m`, sampled every [`MESH_DX_M`]
    /// ([`MESH_DXY_2D_M`] where the ground varies across)
    /// along x (plus the kinks), in strips across y (see [`Ground::mesh_error_bound_m`]).
    pub fn mesh(&self, x_min: f64, x_max: f64, half_width_m: f64) -> Mesh {
        let (dx, dy) = match self.detail {
            Detail::Bumps(_) => MESH_DXY_2D_M,
            _ => (MESH_DX_M, MESH_DXY_2D_M.1),
        };
        self.mesh_sampled(x_min, x_max, half_width_m, dx, dy)
    }

    /// [`Ground::mesh`] at other spacings (e.g. a coarser mesh for display); the error bound
    /// holds only at the default spacings.
    pub fn mesh_sampled(
        &self,
        x_min: f64,
        x_max: f64,
        half_width_m: f64,
        dx: f64,
        dy: f64,
    ) -> Mesh {
        let n = ((x_max - x_min) / dx).ceil().max(1.0) as u32;
        let mut xs: Vec<f64> = (0..=n)
            .map(|i| x_min + f64::from(i) * (x_max - x_min) / f64::from(n))
            .collect();
        xs.extend(
            self.kinks_x()
                .into_iter()
                .filter(|&k| k > x_min && k < x_max),
        );
        xs.sort_by(f64::total_cmp);
        xs.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
        let mut mesh = Mesh::default();
        for (y0, y1, rows) in self.strips(half_width_m, dy) {
            let base = mesh.vertices.len() as u32;
            let cols = rows + 1;
            for &x in &xs {
                for j in 0..cols {
                    let y = y0 + (y1 - y0) * f64::from(j) / f64::from(rows);
                    mesh.vertices.push([x, y, self.height_at(x, y)]);
                }
            }
            for i in 0..(xs.len() as u32).saturating_sub(1) {
                for j in 0..rows {
                    // a = (x_i, y_j), b = (x_i, y_j+1), c = (x_i+1, y_j), d = (x_i+1, y_j+1)
                    let a = base + i * cols + j;
                    let (b, c) = (a + 1, a + cols);
                    let d = c + 1;
                    mesh.triangles.push([a, c, d]);
                    mesh.triangles.push([a, d, b]);
                }
            }
        }
        mesh
    }
}
