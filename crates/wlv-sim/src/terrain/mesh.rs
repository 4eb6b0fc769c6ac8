//! The rapier trimesh of a ground, sampled so that its distance to the exact heights stays
//! under a stated bound.

use super::{Detail, Ground, Mesh, Terrain, ISO_FADE_M, MESH_DXY_2D_M, MESH_DX_M};
use std::f64::consts::{PI, TAU};

impl Ground {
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
