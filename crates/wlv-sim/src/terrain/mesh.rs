//! The rapier trimesh of a ground, sampled so that its distance to the exact heights stays
//! under a stated bound.

use super::composite::COARSE_M;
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
            (_, Detail::Patches(patches)) => {
                // heights add: so do the errors, each at the spacing the mesh gives its patch
                patches
                    .iter()
                    .map(|p| {
                        let ([m_xx, m_yy, m_xy], kink) = p.curvature_bounds();
                        let (dx, dy) = p.spacing();
                        (m_xx * dx * dx + 2.0 * m_xy * dx * dy + m_yy * dy * dy) / 8.0
                            + kink * dx.max(dy) / 4.0
                    })
                    .sum()
            }
            _ => 0.0,
        }
    }

    /// Bounds on a (non-composite) terrain's height, slope and curvature along x (and for
    /// obstacles in any direction), and the largest slope change at a kink.
    pub(super) fn derivative_bounds(&self) -> (f64, f64, f64, f64) {
        match (&self.terrain, &self.detail) {
            (
                &Terrain::Sinewave {
                    wavelength_m,
                    amplitude_m,
                    ..
                },
                _,
            ) => {
                let (a, k) = (amplitude_m.abs(), TAU / wavelength_m);
                (2.0 * a, a * k, a * k * k, 0.0)
            }
            (_, Detail::Bumps(bumps)) => bumps.iter().fold((0.0, 0.0, 0.0, 0.0), |m, b| {
                let q = PI / b.radius;
                (
                    m.0.max(b.height),
                    m.1.max(b.height * q / 2.0),
                    m.2.max(b.height * q * q / 2.0),
                    0.0,
                )
            }),
            (
                &Terrain::Slope {
                    angle_deg,
                    length_m,
                    ..
                },
                _,
            ) => {
                let t = angle_deg.to_radians().tan().abs();
                (t * length_m, t, 0.0, t)
            }
            (
                &Terrain::Step {
                    height_m, edge_m, ..
                },
                _,
            ) => {
                let t = (height_m / edge_m).abs();
                (height_m.abs(), t, 0.0, t)
            }
            (_, Detail::Road(tracks)) => {
                let w1 = PI / (2.0 * ISO_FADE_M);
                let (a, ak) = tracks
                    .iter()
                    .map(|t| {
                        t.iter().fold((0.0, 0.0), |m, c| {
                            (m.0 + c.amplitude, m.1 + c.amplitude * c.k)
                        })
                    })
                    .fold((0.0f64, 0.0f64), |m, t| (m.0.max(t.0), m.1.max(t.1)));
                (
                    a,
                    w1 * a + ak,
                    self.mesh_error_bound_m() * 8.0 / (MESH_DX_M * MESH_DX_M),
                    0.0,
                )
            }
            _ => (0.0, 0.0, 0.0, 0.0),
        }
    }

    /// Where the profile has kinks along x (placed on mesh vertices).
    pub(super) fn kinks_x(&self) -> Vec<f64> {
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
        let (dx, dy) = match (&self.terrain, &self.detail) {
            // nothing to sample: memory stays independent of how far a run drives (at 5 mm,
            // an hour at 1 m/s took 0.45 GB of mesh)
            (Terrain::Flat {}, _) => (COARSE_M, MESH_DXY_2D_M.1),
            (_, Detail::Bumps(_)) => MESH_DXY_2D_M,
            _ => (MESH_DX_M, MESH_DXY_2D_M.1),
        };
        self.mesh_sampled(x_min, x_max, half_width_m, dx, dy)
    }

    /// The meshes of the ground over `x_m` by `y_m`, each with its friction (`None`: the
    /// plant's): a composite gets one per friction; another kind one, as strips along x
    /// ([`Ground::mesh`]) for a run along x, or for a run that `plane` (turns, drives
    /// anywhere) as the composite's connected grid, so no wheel crosses a strip's free edge.
    pub fn meshes(
        &self,
        x_m: (f64, f64),
        y_m: (f64, f64),
        plane: bool,
    ) -> Vec<(Mesh, Option<f64>)> {
        match &self.detail {
            Detail::Patches(_) => self.composite_meshes(x_m, y_m),
            _ if plane => {
                let half = y_m.0.abs().max(y_m.1.abs());
                let whole = Terrain::Composite {
                    patch: vec![super::Patch {
                        terrain: self.terrain.clone(),
                        origin_m: [0.0, 0.0],
                        yaw_deg: 0.0,
                        along_m: Some([x_m.0, x_m.1]),
                        width_m: 2.0 * half,
                        fade_m: 0.0,
                        friction: None,
                    }],
                };
                match whole.build() {
                    Ok(g) => g.composite_meshes(x_m, (-half, half)),
                    Err(_) => Vec::new(),
                }
            }
            _ => vec![(self.mesh(x_m.0, x_m.1, y_m.0.abs().max(y_m.1.abs())), None)],
        }
    }

    /// A composite's mesh: a tensor grid whose x lines are dense where a patch needs them
    /// (across the whole width), its y lines likewise, with every patch's edges, kinks and
    /// track jumps on lines; each cell goes to the mesh of the friction at its centre.
    fn composite_meshes(&self, x_m: (f64, f64), y_m: (f64, f64)) -> Vec<(Mesh, Option<f64>)> {
        let Detail::Patches(patches) = &self.detail else {
            return Vec::new();
        };
        let mut need_x = Vec::new();
        let mut need_y = Vec::new();
        let mut forced_x = vec![x_m.0, x_m.1];
        let mut forced_y = vec![y_m.0, y_m.1];
        for p in patches {
            let (dx, dy) = p.spacing();
            need_x.push((p.bounds.0, dx));
            need_y.push((p.bounds.1, dy));
            let (lx, ly) = p.lines();
            forced_x.extend(lx);
            forced_x.extend([p.bounds.0 .0, p.bounds.0 .1]);
            forced_y.extend(ly);
            forced_y.extend([p.bounds.1 .0, p.bounds.1 .1]);
        }
        let xs = grid_lines(x_m, forced_x, &need_x);
        let ys = grid_lines(y_m, forced_y, &need_y);
        let cols = ys.len() as u32;
        let vertices: Vec<[f64; 3]> = xs
            .iter()
            .flat_map(|&x| ys.iter().map(move |&y| (x, y)))
            .map(|(x, y)| [x, y, self.height_at(x, y)])
            .collect();
        // cells by friction, each mesh keeping only its vertices
        let mut meshes: Vec<(Mesh, Option<f64>, Vec<u32>)> = Vec::new();
        for i in 0..(xs.len() as u32).saturating_sub(1) {
            for j in 0..cols.saturating_sub(1) {
                let (x0, x1) = (xs[i as usize], xs[i as usize + 1]);
                let (y0, y1) = (ys[j as usize], ys[j as usize + 1]);
                let f = self.friction_at((x0 + x1) / 2.0, (y0 + y1) / 2.0);
                let k = match meshes.iter().position(|m| m.1 == f) {
                    Some(k) => k,
                    None => {
                        meshes.push((Mesh::default(), f, vec![u32::MAX; vertices.len()]));
                        meshes.len() - 1
                    }
                };
                let (mesh, _, index) = &mut meshes[k];
                let a = i * cols + j;
                let (b, c) = (a + 1, a + cols);
                let d = c + 1;
                let mut local = |g: u32| -> u32 {
                    let slot = &mut index[g as usize];
                    if *slot == u32::MAX {
                        *slot = mesh.vertices.len() as u32;
                        mesh.vertices.push(vertices[g as usize]);
                    }
                    *slot
                };
                let (a, b, c, d) = (local(a), local(b), local(c), local(d));
                mesh.triangles.push([a, c, d]);
                mesh.triangles.push([a, d, b]);
            }
        }
        // the plant's friction first
        meshes.sort_by_key(|m| m.1.is_some());
        meshes.into_iter().map(|(m, f, _)| (m, f)).collect()
    }

    /// A regular grid over `x_m` by `y_m` every `spacing_m` or finer (for display: no error
    /// bound, no kinks on lines), two triangles a cell.
    pub fn mesh_grid(&self, x_m: (f64, f64), y_m: (f64, f64), spacing_m: f64) -> Mesh {
        let lines = |(a, b): (f64, f64)| -> Vec<f64> {
            let n = ((b - a) / spacing_m.max(1e-3)).ceil().clamp(1.0, 4096.0) as u32;
            (0..=n)
                .map(|i| a + (b - a) * f64::from(i) / f64::from(n))
                .collect()
        };
        let (xs, ys) = (lines(x_m), lines(y_m));
        let mut mesh = Mesh::default();
        for &x in &xs {
            for &y in &ys {
                mesh.vertices.push([x, y, self.height_at(x, y)]);
            }
        }
        let cols = ys.len() as u32;
        for i in 0..(xs.len() as u32).saturating_sub(1) {
            for j in 0..cols - 1 {
                let a = i * cols + j;
                let b = a + cols;
                mesh.triangles.push([a, b, a + 1]);
                mesh.triangles.push([a + 1, b, b + 1]);
            }
        }
        mesh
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

/// Grid lines over `range`: every forced line inside it, and between consecutive ones an even
/// spacing no coarser than the finest `need` covering the interval (else [`COARSE_M`]).
fn grid_lines(range: (f64, f64), forced: Vec<f64>, need: &[((f64, f64), f64)]) -> Vec<f64> {
    let mut breaks: Vec<f64> = forced
        .into_iter()
        .filter(|v| v.is_finite() && *v >= range.0 && *v <= range.1)
        .collect();
    breaks.sort_by(f64::total_cmp);
    breaks.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
    let mut lines = Vec::new();
    for w in breaks.windows(2) {
        let (a, b) = (w[0], w[1]);
        let mid = (a + b) / 2.0;
        let step = need
            .iter()
            .filter(|((lo, hi), _)| mid >= *lo && mid <= *hi)
            .map(|(_, s)| *s)
            .fold(COARSE_M, f64::min);
        let n = ((b - a) / step).ceil().max(1.0) as u32;
        lines.extend((0..n).map(|i| a + (b - a) * f64::from(i) / f64::from(n)));
    }
    if let Some(last) = breaks.last() {
        lines.push(*last);
    }
    lines
}
