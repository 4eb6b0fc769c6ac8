//! Terrains: an exact height profile (`height_at`) and the rapier trimesh built from it.

/// One terrain. Heights are above the flat ground plane z = 0.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(
    feature = "serde",
    serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)
)]
pub enum Terrain {
    /// Flat ground at z = 0.
    Flat,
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

    /// The exact ground height at (x, y), m.
    pub fn height_at(&self, x: f64, y: f64) -> f64 {
        match *self {
            Terrain::Flat => 0.0,
            Terrain::Sinewave {
                wavelength_m,
                amplitude_m,
                periods,
                start_x_m,
                left_lead_periods,
            } => {
                let lead = if y >= 0.0 {
                    left_lead_periods * wavelength_m
                } else {
                    0.0
                };
                let s = x - start_x_m + lead;
                if s <= 0.0 || s >= f64::from(periods) * wavelength_m {
                    0.0
                } else {
                    amplitude_m * (1.0 - (std::f64::consts::TAU * s / wavelength_m).cos())
                }
            }
        }
    }

    /// The x range where the terrain is not flat, for each track (right, left), m; `None` for
    /// flat ground.
    pub fn feature_x_range(&self) -> Option<(f64, f64)> {
        match *self {
            Terrain::Flat => None,
            Terrain::Sinewave {
                wavelength_m,
                periods,
                start_x_m,
                left_lead_periods,
                ..
            } => {
                let lead = left_lead_periods * wavelength_m;
                Some((
                    start_x_m - lead.max(0.0),
                    start_x_m + f64::from(periods) * wavelength_m - lead.min(0.0),
                ))
            }
        }
    }

    /// The mesh over `x_min..x_max` and `|y| <= half_width_m`: two strips (right y < 0, left
    /// y > 0) so that a track may differ from the other, sampled every [`MESH_DX_M`].
    pub fn mesh(&self, x_min: f64, x_max: f64, half_width_m: f64) -> Mesh {
        let n = ((x_max - x_min) / MESH_DX_M).ceil().max(1.0) as u32;
        let mut mesh = Mesh::default();
        for (y0, y1) in [(-half_width_m, -1e-6), (1e-6, half_width_m)] {
            let base = mesh.vertices.len() as u32;
            for i in 0..=n {
                let x = x_min + f64::from(i) * (x_max - x_min) / f64::from(n);
                mesh.vertices.push([x, y0, self.height_at(x, y0)]);
                mesh.vertices.push([x, y1, self.height_at(x, y1)]);
            }
            for i in 0..n {
                let (a, b, c, d) = (
                    base + 2 * i,
                    base + 2 * i + 1,
                    base + 2 * i + 2,
                    base + 2 * i + 3,
                );
                // a = (x_i, y0), b = (x_i, y1), c = (x_i+1, y0), d = (x_i+1, y1): CCW from above
                mesh.triangles.push([a, c, d]);
                mesh.triangles.push([a, d, b]);
            }
        }
        mesh
    }
}
