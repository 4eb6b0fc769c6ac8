//! A composite terrain's patches, placed in the world: the frame change, the footprint, the
//! fade, and what the mesh needs to know (spacing, curvature bounds, lines to keep).

use super::{fade_window, Ground, Patch, Terrain, MESH_DXY_2D_M, MESH_DX_M};
use crate::SimError;
use std::f64::consts::PI;

/// The composite mesh's coarsest spacing, m (flat ground between patches).
pub(super) const COARSE_M: f64 = 0.5;

/// A patch built and placed.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Placed {
    pub(super) ground: Ground,
    origin: (f64, f64),
    /// cos and sin of the yaw.
    turn: (f64, f64),
    /// The footprint along the patch's x, m.
    along: (f64, f64),
    half_width: f64,
    fade: f64,
    pub(super) friction: Option<f64>,
    /// The footprint's bounding box in the world: (x from, to), (y from, to).
    pub(super) bounds: ((f64, f64), (f64, f64)),
}

/// Rewrites a terrain error's field from `terrain.` to `terrain.patch[i].`.
fn in_patch(i: usize, e: SimError) -> SimError {
    match e {
        SimError::Config {
            field,
            value,
            allowed,
        } => SimError::Config {
            field: field.replacen("terrain.", &format!("terrain.patch[{i}]."), 1),
            value,
            allowed,
        },
        other => other,
    }
}

/// Checks patch `i` (its errors name `terrain.patch[i].field`).
pub(super) fn validate(i: usize, p: &Patch) -> Result<(), SimError> {
    let field = |f: &str| format!("terrain.patch[{i}].{f}");
    let bad = |f: &str, v: f64, allowed: &str| SimError::invalid(field(f), v, allowed);
    if matches!(p.terrain, Terrain::Composite { .. }) {
        return Err(SimError::invalid(
            field("kind"),
            "\"composite\"",
            "any kind but composite",
        ));
    }
    p.terrain.validate().map_err(|e| in_patch(i, e))?;
    for (k, v) in p.origin_m.iter().enumerate() {
        if !(v.is_finite() && v.abs() <= 1e4) {
            return Err(bad(&format!("origin_m[{k}]"), *v, "finite, |v| <= 10000 m"));
        }
    }
    if !(p.yaw_deg.is_finite() && p.yaw_deg.abs() <= 360.0) {
        return Err(bad("yaw_deg", p.yaw_deg, "-360..360 deg"));
    }
    if !(p.width_m.is_finite() && p.width_m > 0.0 && p.width_m <= 100.0) {
        return Err(bad("width_m", p.width_m, "0 < width <= 100 m"));
    }
    let along = along(i, p)?;
    let length = along.1 - along.0;
    if !(length > 0.0 && length <= 1000.0) {
        return Err(bad(
            "along_m",
            length,
            "[from, to] with 0 < to - from <= 1000 m",
        ));
    }
    let most = (p.width_m / 2.0).min(length / 2.0);
    if !(p.fade_m.is_finite() && p.fade_m >= 0.0 && p.fade_m <= most) {
        return Err(bad(
            "fade_m",
            p.fade_m,
            "0 <= fade <= half the footprint's width and length",
        ));
    }
    if let Some(f) = p.friction {
        if !(f.is_finite() && (0.01..=2.0).contains(&f)) {
            return Err(bad("friction", f, "0.01..2"));
        }
    }
    Ok(())
}

/// The footprint along the patch's x: `along_m`, or the terrain's feature range.
fn along(i: usize, p: &Patch) -> Result<(f64, f64), SimError> {
    match p.along_m {
        Some([a, b]) if a.is_finite() && b.is_finite() => Ok((a, b)),
        Some([a, _]) => Err(SimError::invalid(
            format!("terrain.patch[{i}].along_m"),
            a,
            "finite [from, to], m",
        )),
        None => p
            .terrain
            .build()
            .ok()
            .and_then(|g| g.feature_x_range())
            .ok_or_else(|| {
                SimError::invalid(
                    format!("terrain.patch[{i}].along_m"),
                    "(missing)",
                    "[from, to] in m: a flat patch has no extent of its own",
                )
            }),
    }
}

/// Whether `yaw` (rad) turns x onto an axis: 0 for along x, 1 for along y, `None` otherwise.
fn axis_of(turn: (f64, f64)) -> Option<usize> {
    let (c, s) = turn;
    if s.abs() < 1e-12 {
        Some(0)
    } else if c.abs() < 1e-12 {
        Some(1)
    } else {
        None
    }
}

impl Placed {
    /// Patch `i` placed (`Terrain::build` has validated it already).
    pub(super) fn new(i: usize, p: &Patch) -> Result<Self, SimError> {
        let ground = p.terrain.build().map_err(|e| in_patch(i, e))?;
        let along = along(i, p)?;
        let yaw = p.yaw_deg.to_radians();
        // exact axes for multiples of 90 deg, so the footprint's edges land on mesh lines
        let quarter = p.yaw_deg / 90.0;
        let turn = if (quarter - quarter.round()).abs() < 1e-9 {
            match (quarter.round() as i64).rem_euclid(4) {
                0 => (1.0, 0.0),
                1 => (0.0, 1.0),
                2 => (-1.0, 0.0),
                _ => (0.0, -1.0),
            }
        } else {
            (yaw.cos(), yaw.sin())
        };
        let half_width = p.width_m / 2.0;
        let (c, s) = turn;
        let (ox, oy) = (p.origin_m[0], p.origin_m[1]);
        let corners = [
            (along.0, -half_width),
            (along.0, half_width),
            (along.1, -half_width),
            (along.1, half_width),
        ]
        .map(|(u, v)| (ox + c * u - s * v, oy + s * u + c * v));
        let fold = |f: fn(f64, f64) -> f64, init: f64, k: usize| {
            corners
                .iter()
                .map(|p| if k == 0 { p.0 } else { p.1 })
                .fold(init, f)
        };
        let bounds = (
            (fold(f64::min, f64::MAX, 0), fold(f64::max, f64::MIN, 0)),
            (fold(f64::min, f64::MAX, 1), fold(f64::max, f64::MIN, 1)),
        );
        Ok(Self {
            ground,
            origin: (ox, oy),
            turn,
            along,
            half_width,
            fade: p.fade_m,
            friction: p.friction,
            bounds,
        })
    }

    /// World (x, y) in the patch's frame.
    fn local(&self, x: f64, y: f64) -> (f64, f64) {
        let (c, s) = self.turn;
        let (dx, dy) = (x - self.origin.0, y - self.origin.1);
        (c * dx + s * dy, -s * dx + c * dy)
    }

    /// The patch's frame back in the world.
    fn world(&self, u: f64, v: f64) -> (f64, f64) {
        let (c, s) = self.turn;
        (self.origin.0 + c * u - s * v, self.origin.1 + s * u + c * v)
    }

    /// Whether (x, y) is on the footprint (edges included).
    pub(super) fn contains(&self, x: f64, y: f64) -> bool {
        let (u, v) = self.local(x, y);
        u >= self.along.0 && u <= self.along.1 && v.abs() <= self.half_width
    }

    /// The footprint's corners in the world, counter-clockwise from its start's right.
    pub(super) fn corners(&self) -> [(f64, f64); 4] {
        let ((a, b), h) = (self.along, self.half_width);
        [(a, -h), (b, -h), (b, h), (a, h)].map(|(u, v)| self.world(u, v))
    }

    /// What the patch adds at (x, y), m.
    pub(super) fn height_at(&self, x: f64, y: f64) -> f64 {
        let (u, v) = self.local(x, y);
        let (a, b) = self.along;
        let w = fade_window(u - a, b - a, self.fade)
            * fade_window(v + self.half_width, 2.0 * self.half_width, self.fade);
        if w == 0.0 {
            0.0
        } else {
            w * self.ground.height_at(u, v)
        }
    }

    /// Whether the terrain varies across its own x (obstacles), not only along it.
    fn varies_across(&self) -> bool {
        matches!(self.ground.terrain, Terrain::Obstacles { .. })
    }

    /// The world spacing the mesh needs over the patch: its kind's own spacing in its frame
    /// (5 mm along, 20 mm across where it varies across or fades, else coarse), turned onto
    /// the world axes; a patch not on an axis gets the finer of the two both ways.
    pub(super) fn spacing(&self) -> (f64, f64) {
        let (du, dv) = if matches!(self.ground.terrain, Terrain::Flat {}) {
            (COARSE_M, COARSE_M)
        } else if self.varies_across() {
            MESH_DXY_2D_M
        } else if self.fade > 0.0 || self.splits_tracks() {
            (MESH_DX_M, MESH_DXY_2D_M.1)
        } else {
            (MESH_DX_M, COARSE_M)
        };
        match axis_of(self.turn) {
            Some(0) => (du, dv),
            Some(_) => (dv, du),
            None => (du.min(dv), du.min(dv)),
        }
    }

    /// Whether the two tracks (the patch's y < 0 and y >= 0) differ, so its centre line is a
    /// jump to keep on the mesh.
    fn splits_tracks(&self) -> bool {
        match self.ground.terrain {
            Terrain::Sinewave {
                left_lead_periods, ..
            } => left_lead_periods != 0.0,
            Terrain::Iso8608 {
                track_correlation, ..
            } => track_correlation < 1.0,
            _ => false,
        }
    }

    /// World lines the mesh must have (x lines, y lines): for a patch on an axis, its
    /// footprint's edges, its terrain's kinks, and each side of a track jump.
    pub(super) fn lines(&self) -> (Vec<f64>, Vec<f64>) {
        let Some(axis) = axis_of(self.turn) else {
            return (Vec::new(), Vec::new());
        };
        let mut along = vec![self.along.0, self.along.1];
        along.extend(self.ground.kinks_x());
        let mut across = vec![-self.half_width, self.half_width];
        if self.fade > 0.0 {
            along.extend([self.along.0 + self.fade, self.along.1 - self.fade]);
            across.extend([self.fade - self.half_width, self.half_width - self.fade]);
        }
        if self.splits_tracks() {
            across.extend([-1e-6, 1e-6]);
        }
        let to_world = |u: f64, v: f64| self.world(u, v);
        let us: Vec<(f64, f64)> = along.iter().map(|&u| to_world(u, 0.0)).collect();
        let vs: Vec<(f64, f64)> = across.iter().map(|&v| to_world(0.0, v)).collect();
        if axis == 0 {
            (
                us.iter().map(|p| p.0).collect(),
                vs.iter().map(|p| p.1).collect(),
            )
        } else {
            (
                vs.iter().map(|p| p.0).collect(),
                us.iter().map(|p| p.1).collect(),
            )
        }
    }

    /// Bounds on |h_xx|, |h_yy|, |h_xy| of what the patch adds, in the world, plus the largest
    /// slope change at a kink that is not on a mesh line (a patch off the axes).
    pub(super) fn curvature_bounds(&self) -> ([f64; 3], f64) {
        let (k0, k1, k2, kink) = self.ground.derivative_bounds();
        let (w1, w2) = if self.fade > 0.0 {
            (
                PI / (2.0 * self.fade),
                PI * PI / (2.0 * self.fade * self.fade),
            )
        } else {
            (0.0, 0.0)
        };
        // h = w(u) w(v) k: the product rule, |w| <= 1
        let m_uu = w2 * k0 + 2.0 * w1 * k1 + k2;
        let (m_vv, m_uv) = if self.varies_across() {
            (m_uu, w1 * w1 * k0 + 2.0 * w1 * k1 + k2)
        } else {
            (w2 * k0, w1 * (w1 * k0 + k1))
        };
        let (c, s) = self.turn;
        let (c2, s2, cs) = (c * c, s * s, (c * s).abs());
        let m_xx = c2 * m_uu + 2.0 * cs * m_uv + s2 * m_vv;
        let m_yy = s2 * m_uu + 2.0 * cs * m_uv + c2 * m_vv;
        let m_xy = (c2 - s2).abs() * m_uv + cs * (m_uu + m_vv);
        let off_axis_kink = if axis_of(self.turn).is_some() {
            0.0
        } else {
            kink
        };
        ([m_xx, m_yy, m_xy], off_axis_kink)
    }
}
