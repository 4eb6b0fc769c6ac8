//! Terrains: a serde description ([`Terrain`]), the built ground ([`Ground`]) with its exact
//! `height_at`, and the rapier trimesh made from it with a stated error bound.

mod composite;
mod iso8608;
mod mesh;
mod obstacles;

use crate::SimError;
use composite::Placed;
use iso8608::Wave;
use obstacles::Bump;
use std::f64::consts::{PI, TAU};

/// The default width of a step's edge, m.
#[cfg(feature = "serde")]
fn default_edge_m() -> f64 {
    0.005
}

/// The default correlation of an ISO road's two tracks.
#[cfg(feature = "serde")]
fn default_track_correlation() -> f64 {
    0.5
}

/// The default number of cosines per track of an ISO road.
#[cfg(feature = "serde")]
fn default_components() -> u32 {
    256
}

/// A terrain's place seen from above ([`Ground::footprints`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Footprint {
    /// Its corners in the world (x, y), m, counter-clockwise; `None`: it spans every y.
    pub corners: Option<[(f64, f64); 4]>,
    /// Its x range, m.
    pub x_range: (f64, f64),
    /// Its kind, as a scenario names it (`sinewave`, `iso8608`, ...).
    pub kind: &'static str,
    /// Its own friction coefficient, where it sets one.
    pub friction: Option<f64>,
}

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
        /// Where the right track's waves start, m. Default 0.
        #[cfg_attr(feature = "serde", serde(default))]
        start_x_m: f64,
        /// How far the left track's waves lead the right's, in periods (terrain 3: 0.5).
        /// Default 0.
        #[cfg_attr(feature = "serde", serde(default))]
        left_lead_periods: f64,
    },
    /// Scattered smooth bumps (the thesis's terrain 1): `count` raised-cosine domes
    /// `h = height (1 + cos(pi r / radius)) / 2` for `r < radius`, centres uniform over
    /// `start_x_m..start_x_m + length_m` and `|y| <= half_width_m`, heights and radii uniform in
    /// their ranges. Domes never overlap (a candidate that would is drawn again, up to 100
    /// times), so the surface stays smooth and the mesh bound holds.
    Obstacles {
        /// Seed of the generator. Default 0.
        #[cfg_attr(feature = "serde", serde(default))]
        seed: u64,
        /// Number of bumps.
        count: u32,
        /// Lowest and highest bump, m.
        height_range_m: [f64; 2],
        /// Smallest and largest base radius, m.
        radius_range_m: [f64; 2],
        /// Where the field starts, m. Default 0.
        #[cfg_attr(feature = "serde", serde(default))]
        start_x_m: f64,
        /// Its length along x, m.
        length_m: f64,
        /// Half its width, m (the wheels run at |y| of about 0.25 m).
        half_width_m: f64,
    },
    /// A ramp: flat, then rising at `angle_deg` over `length_m` along x, then flat at the top.
    Slope {
        /// Where the ramp starts, m. Default 0.
        #[cfg_attr(feature = "serde", serde(default))]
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
        /// Width of the edge, m. Default 0.005.
        #[cfg_attr(feature = "serde", serde(default = "default_edge_m"))]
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
        /// Seed of the generator. Default 0.
        #[cfg_attr(feature = "serde", serde(default))]
        seed: u64,
        /// Where the road starts, m. Default 0.
        #[cfg_attr(feature = "serde", serde(default))]
        start_x_m: f64,
        /// Its length, m.
        length_m: f64,
        /// How alike the two tracks are, 0..1. Default 0.5 (half the profile shared).
        #[cfg_attr(feature = "serde", serde(default = "default_track_correlation"))]
        track_correlation: f64,
        /// Number of cosines per track. Default 256.
        #[cfg_attr(feature = "serde", serde(default = "default_components"))]
        components: u32,
    },
    /// Terrains placed in the plane: each patch is any other kind, in its own frame (its x
    /// along `yaw_deg` from `origin_m`), over its own footprint, with its own friction if it
    /// says so. Heights add where patches overlap; the last patch's friction wins.
    Composite {
        /// The patches (`[[terrain.patch]]`), at most 64.
        patch: Vec<Patch>,
    },
}

/// One patch of a [`Terrain::Composite`]. Its footprint in its own frame is `along_m` in x and
/// `|y| <= width_m / 2`; outside it the patch adds nothing. Heights fade in over `fade_m` inside
/// each edge (a raised cosine), so a patch whose edges are not at height zero joins the ground
/// smoothly.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Patch {
    /// The terrain, in the patch's frame (any kind but composite).
    #[cfg_attr(feature = "serde", serde(flatten))]
    pub terrain: Terrain,
    /// Where the patch's frame origin is in the world, m.
    #[cfg_attr(feature = "serde", serde(default))]
    pub origin_m: [f64; 2],
    /// Its heading: the world angle of the patch's x axis, degrees, left positive.
    #[cfg_attr(feature = "serde", serde(default))]
    pub yaw_deg: f64,
    /// The footprint along the patch's x, m; default the terrain's own feature range (flat:
    /// required).
    #[cfg_attr(feature = "serde", serde(default))]
    pub along_m: Option<[f64; 2]>,
    /// The footprint's width across, m. Default 1.
    #[cfg_attr(feature = "serde", serde(default = "default_patch_width"))]
    pub width_m: f64,
    /// How far inside each edge the heights fade in, m. Default 0 (cut at the edges).
    #[cfg_attr(feature = "serde", serde(default))]
    pub fade_m: f64,
    /// The wheels' friction coefficient on the patch (ice 0.1-0.2, wet asphalt 0.5); default
    /// the plant's.
    #[cfg_attr(feature = "serde", serde(default))]
    pub friction: Option<f64>,
}

#[cfg(feature = "serde")]
fn default_patch_width() -> f64 {
    1.0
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

#[derive(Clone, Debug, PartialEq)]
enum Detail {
    None,
    Bumps(Vec<Bump>),
    /// Right and left tracks.
    Road([Vec<Wave>; 2]),
    /// A composite's patches, each built and placed.
    Patches(Vec<Placed>),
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

/// Checks a sinewave's fields.
fn validate_sinewave(
    wavelength_m: f64,
    amplitude_m: f64,
    start_x_m: f64,
    left_lead_periods: f64,
) -> Result<(), SimError> {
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
    )
}

/// Checks an obstacle field's fields.
fn validate_obstacles(
    count: u32,
    height_range_m: [f64; 2],
    radius_range_m: [f64; 2],
    start_x_m: f64,
    length_m: f64,
    half_width_m: f64,
) -> Result<(), SimError> {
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
    )
}

/// Checks a slope's fields.
fn validate_slope(start_x_m: f64, angle_deg: f64, length_m: f64) -> Result<(), SimError> {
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
    )
}

/// Checks a step's fields.
fn validate_step(x_m: f64, height_m: f64, edge_m: f64) -> Result<(), SimError> {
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
    )
}

/// Checks an ISO 8608 road's fields.
fn validate_iso8608(
    class: char,
    start_x_m: f64,
    length_m: f64,
    track_correlation: f64,
    components: u32,
) -> Result<(), SimError> {
    iso_class_index(class)
        .ok_or_else(|| SimError::invalid("terrain.class", format!("\"{class}\""), "A to H"))?;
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
    )
}

/// Checks a composite's patch count and each patch.
fn validate_composite(patch: &[Patch]) -> Result<(), SimError> {
    require(
        "terrain.patch",
        patch.len() as f64,
        (1..=64).contains(&patch.len()),
        "1 to 64 patches",
    )?;
    for (i, p) in patch.iter().enumerate() {
        composite::validate(i, p)?;
    }
    Ok(())
}

impl Terrain {
    /// The kind's name, as a scenario's `kind` gives it.
    pub fn kind_name(&self) -> &'static str {
        match self {
            Terrain::Flat {} => "flat",
            Terrain::Sinewave { .. } => "sinewave",
            Terrain::Obstacles { .. } => "obstacles",
            Terrain::Slope { .. } => "slope",
            Terrain::Step { .. } => "step",
            Terrain::Iso8608 { .. } => "iso8608",
            Terrain::Composite { .. } => "composite",
        }
    }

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

    /// Checks every field of the kind (the error names it, e.g. `terrain.length_m`, with the
    /// allowed range).
    pub fn validate(&self) -> Result<(), SimError> {
        match *self {
            Terrain::Flat {} => Ok(()),
            Terrain::Sinewave {
                wavelength_m,
                amplitude_m,
                start_x_m,
                left_lead_periods,
                ..
            } => validate_sinewave(wavelength_m, amplitude_m, start_x_m, left_lead_periods),
            Terrain::Obstacles {
                count,
                height_range_m,
                radius_range_m,
                start_x_m,
                length_m,
                half_width_m,
                ..
            } => validate_obstacles(
                count,
                height_range_m,
                radius_range_m,
                start_x_m,
                length_m,
                half_width_m,
            ),
            Terrain::Slope {
                start_x_m,
                angle_deg,
                length_m,
            } => validate_slope(start_x_m, angle_deg, length_m),
            Terrain::Step {
                x_m,
                height_m,
                edge_m,
            } => validate_step(x_m, height_m, edge_m),
            Terrain::Iso8608 {
                class,
                start_x_m,
                length_m,
                track_correlation,
                components,
                ..
            } => validate_iso8608(class, start_x_m, length_m, track_correlation, components),
            Terrain::Composite { ref patch } => validate_composite(patch),
        }
    }

    /// Checks the description and draws its random parts into a [`Ground`].
    pub fn build(&self) -> Result<Ground, SimError> {
        self.validate()?;
        let detail = match *self {
            Terrain::Obstacles {
                seed,
                count,
                height_range_m,
                radius_range_m,
                start_x_m,
                length_m,
                half_width_m,
            } => Detail::Bumps(obstacles::draw(
                seed,
                count,
                height_range_m,
                radius_range_m,
                start_x_m,
                length_m,
                half_width_m,
            )),
            Terrain::Iso8608 {
                class,
                seed,
                components,
                track_correlation,
                ..
            } => match iso_class_index(class) {
                Some(k) => Detail::Road(iso8608::draw(k, seed, components, track_correlation)),
                None => Detail::None,
            },
            Terrain::Composite { ref patch } => Detail::Patches(
                patch
                    .iter()
                    .enumerate()
                    .map(|(i, p)| Placed::new(i, p))
                    .collect::<Result<_, _>>()?,
            ),
            _ => Detail::None,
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
            (_, Detail::Patches(patches)) => patches.iter().map(|p| p.height_at(x, y)).sum(),
            _ => 0.0,
        }
    }

    /// The friction at (x, y) where a composite's patch sets its own; `None`: the plant's.
    pub fn friction_at(&self, x: f64, y: f64) -> Option<f64> {
        match &self.detail {
            Detail::Patches(patches) => patches
                .iter()
                .rev()
                .find(|p| p.friction.is_some() && p.contains(x, y))
                .and_then(|p| p.friction),
            _ => None,
        }
    }

    /// Where the ground is not plain flat ground, seen from above (for a plot): a composite's
    /// patches, each its own footprint; any other kind its x range across every y.
    pub fn footprints(&self) -> Vec<Footprint> {
        match &self.detail {
            Detail::Patches(patches) => patches
                .iter()
                .map(|p| Footprint {
                    corners: Some(p.corners()),
                    x_range: p.bounds.0,
                    kind: p.ground.terrain.kind_name(),
                    friction: p.friction,
                })
                .collect(),
            _ => self
                .feature_x_range()
                .map(|x_range| Footprint {
                    corners: None,
                    x_range,
                    kind: self.terrain.kind_name(),
                    friction: None,
                })
                .into_iter()
                .collect(),
        }
    }

    /// A composite's extent in the world: (x from, to), (y from, to); `None` for other kinds.
    pub fn patch_bounds(&self) -> Option<((f64, f64), (f64, f64))> {
        match &self.detail {
            Detail::Patches(patches) => patches.iter().map(|p| p.bounds).reduce(|a, b| {
                (
                    (a.0 .0.min(b.0 .0), a.0 .1.max(b.0 .1)),
                    (a.1 .0.min(b.1 .0), a.1 .1.max(b.1 .1)),
                )
            }),
            _ => None,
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
            (_, Detail::Patches(_)) => self.patch_bounds().map(|(x, _)| x),
            _ => None,
        }
    }
}
