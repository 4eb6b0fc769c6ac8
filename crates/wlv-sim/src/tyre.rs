//! The wheel's contact with the ground: a ball of the wheel's radius (rapier's cheapest and
//! smoothest wheel on a trimesh) or a tyre of the wheel's width with a rounded crown, built on
//! the ball's contact; and rolling resistance.
//!
//! The tyre: rapier solves the ball's contact (the ground's normal, the normal force and the
//! friction); wlv moves that force to where a tyre of width `w` carries it, its centre of
//! pressure, by adding to the wheel the couple of the move (`camber_couple`), computed from the
//! last step's force. Upright, the centre of pressure is the mid-plane and nothing changes. Cambered by `g`, the tread's deflection varies across it: with a tread stiffness
//! `k` (N/m over the whole width) spread evenly across the width, the moment of the pressure
//! about the mid-plane is `k g w^2 / 12` while both edges touch, so the centre of pressure moves
//! `e = k w^2 g / (12 N)` toward the lower edge, `N` the wheel's load. Once `e` reaches the
//! tread's flat part (`w/2 - crown`), the tyre rides on its rounded edge: `e = w/2 - crown +
//! crown sin g`, never past `w/2`. The normal force acting at `e` is the camber moment; a ball's
//! contact lies under its centre and has none, so a ball cambers freely. Friction stays rapier's
//! Coulomb friction at the ball's contact (one coefficient): lateral slip is Coulomb's, the
//! friction circle included, with no cornering stiffness below it.
//!
//! Why not rapier's contact-modification hook, which could put the contact itself at the centre
//! of pressure: a pair with a hook loses rapier's contact recycling, and that cost 35 % of the
//! whole loop's speed on terrain 2 (measured with a hook that did nothing). The couple costs
//! nothing measurable. What it leaves out: the tyre's deepest point is up to
//! `(w/2 - crown) sin g` lower than the ball's (1.7 mm at 5 deg), so a cambered tyre stands that
//! much lower than it should.

use rapier3d::prelude::{Real, Vector};

/// How the wheel meets the ground.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum WheelModel {
    /// A ball of the wheel's radius: no width, no camber moment.
    Ball,
    /// A tyre of the wheel's width with a rounded crown (see the module's documentation).
    #[default]
    Tyre,
    /// rapier's round cylinder of the wheel's width and crown: the exact shape, at about half
    /// the speed, and it bumps on the mesh's edges more than a ball. For checking the tyre.
    Cylinder,
}

/// The wheel's contact model and its parameters (`plant.wheel`).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct WheelContact {
    /// Ball or tyre. Default tyre.
    pub model: WheelModel,
    /// Radius of the tyre's rounded edges (its shoulders), m, at most half the width and the
    /// radius. Default 0.005.
    pub crown_radius_m: f64,
    /// Vertical stiffness of the tread across its width, N/m: how far the centre of pressure
    /// moves with camber. Default 1e6 (the thesis's contact stiffness).
    pub tread_stiffness_n_m: f64,
    /// Rolling resistance coefficient: a torque `c N r` against the wheel's spin (`N` the
    /// wheel's load, `r` its radius), in every model. Small robot tyres are about 0.01-0.03.
    /// Default 0.015.
    pub rolling_resistance: f64,
}

impl Default for WheelContact {
    fn default() -> Self {
        Self {
            model: WheelModel::Tyre,
            crown_radius_m: 0.005,
            tread_stiffness_n_m: 1e6,
            rolling_resistance: 0.015,
        }
    }
}

/// The wheel's shape as the contact sees it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct TyreShape {
    pub radius_m: Real,
    pub half_width_m: Real,
    pub crown_radius_m: Real,
    pub tread_stiffness_n_m: Real,
}

/// Where the tyre touches a plane: the point on the tyre, and the depth of the tyre's deepest
/// point below the centre along `down`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct TyrePoint {
    pub point: Vector,
    pub deepest_m: Real,
    /// The centre of pressure's offset from the mid-plane along the axle, m.
    pub lateral_m: Real,
}

impl TyreShape {
    /// The contact of a tyre centred at `centre` with axle direction `axle` (unit) on a plane
    /// whose inward direction is `down` (unit, from the wheel into the ground), carrying
    /// `load_n`.
    pub fn contact(&self, centre: Vector, axle: Vector, down: Vector, load_n: Real) -> TyrePoint {
        let s = axle.dot(down).clamp(-1.0, 1.0); // the camber's sine: > 0 when the +axle edge is lower
        let c = (1.0 - s * s).max(0.0).sqrt();
        let radial = if c > 1e-6 {
            (down - axle * s) / c
        } else {
            down
        };
        let flat = (self.half_width_m - self.crown_radius_m).max(0.0);
        let side = if s >= 0.0 { 1.0 } else { -1.0 };
        // the deepest point: the lower edge's rounded corner
        let deepest =
            (self.radius_m - self.crown_radius_m) * c + flat * s.abs() + self.crown_radius_m;
        // the centre of pressure
        let w = 2.0 * self.half_width_m;
        let e = self.tread_stiffness_n_m * w * w * s / (12.0 * load_n.max(1.0));
        let (point, lateral) = if e.abs() < flat {
            (centre + radial * self.radius_m + axle * e, e)
        } else {
            let lateral = side * (flat + self.crown_radius_m * s.abs());
            (
                centre
                    + radial * (self.radius_m - self.crown_radius_m)
                    + axle * (side * flat)
                    + down * self.crown_radius_m,
                lateral,
            )
        };
        TyrePoint {
            point,
            deepest_m: deepest,
            lateral_m: lateral,
        }
    }
}

/// The couple that moves the ball's contact force `force` (the ground's force on the wheel)
/// from the ball's contact point `ball_point` to the tyre's centre of pressure `tyre_point`:
/// `(tyre_point - ball_point) x force`, N m. Applied to the wheel, it gives the wheel the
/// moment of the force acting within its tread: the camber moment.
pub(crate) fn camber_couple(tyre_point: Vector, ball_point: Vector, force: Vector) -> Vector {
    (tyre_point - ball_point).cross(force)
}

/// The rolling resistance torque on a wheel turning at `spin_rad_s` under `load_n`, N m: `c N r`
/// against the spin, faded in below 0.5 rad/s so a wheel at rest is not pushed back and forth.
pub(crate) fn rolling_resistance_nm(
    coefficient: f64,
    load_n: f64,
    radius_m: f64,
    spin_rad_s: f64,
) -> f64 {
    -coefficient * load_n.max(0.0) * radius_m * (spin_rad_s / 0.5).tanh()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn shape() -> TyreShape {
        TyreShape {
            radius_m: 0.1,
            half_width_m: 0.03,
            crown_radius_m: 0.01,
            tread_stiffness_n_m: 1e6,
        }
    }

    #[test]
    fn upright_it_touches_at_the_mid_plane_at_the_ball_depth() {
        let t = shape().contact(Vector::ZERO, Vector::Y, -Vector::Z, 150.0);
        assert!((t.deepest_m - 0.1).abs() < 1e-6);
        assert!(t.lateral_m.abs() < 1e-9);
        assert!((t.point - Vector::new(0.0, 0.0, -0.1)).length() < 1e-6);
    }

    #[test]
    fn cambered_5_deg_it_rides_on_its_lower_edge_within_the_tread() {
        let g = 5f32.to_radians();
        // the axle tilted so that its +y end dips: the +y edge is lower
        let axle = Vector::new(0.0, g.cos(), -g.sin());
        let t = shape().contact(Vector::ZERO, axle, -Vector::Z, 150.0);
        // e = 1e6 * 0.06^2 * sin 5deg / (12 * 150) = 0.174 m: far past the 20 mm flat, so the
        // rounded edge: 20 mm + 10 mm * sin 5 deg
        let want = 0.02 + 0.01 * g.sin();
        assert!((t.lateral_m - want).abs() < 1e-6, "{}", t.lateral_m);
        assert!(t.lateral_m < 0.03);
        // deeper than a ball by 20 mm sin 5 deg - 90 mm (1 - cos 5 deg)
        let extra = 0.02 * g.sin() - 0.09 * (1.0 - g.cos());
        assert!((t.deepest_m - 0.1 - extra).abs() < 1e-6);
        // the point is on the tyre, `deepest` below the centre
        assert!((t.point.dot(-Vector::Z) - t.deepest_m).abs() < 1e-6);
    }

    #[test]
    fn a_small_camber_moves_the_centre_of_pressure_in_proportion() {
        let g = 0.001f32;
        let axle = Vector::new(0.0, g.cos(), -g.sin());
        let t = shape().contact(Vector::ZERO, axle, -Vector::Z, 150.0);
        let want = 1e6 * 0.06 * 0.06 * g.sin() / (12.0 * 150.0);
        assert!(
            (t.lateral_m - want).abs() < 1e-6,
            "{} vs {want}",
            t.lateral_m
        );
    }

    #[test]
    fn the_couple_is_the_moment_of_the_force_moved_to_the_tread() {
        // 150 N up moved 20 mm along +y: a moment of 3 N m about -x (right-hand rule)
        let m = camber_couple(
            Vector::new(0.0, 0.02, -0.1),
            Vector::new(0.0, 0.0, -0.1),
            Vector::new(0.0, 0.0, 150.0),
        );
        assert!((m - Vector::new(3.0, 0.0, 0.0)).length() < 1e-5, "{m:?}");
    }

    #[test]
    fn rolling_resistance_opposes_the_spin() {
        let t = rolling_resistance_nm(0.02, 150.0, 0.1, 10.0);
        assert!((t + 0.3).abs() < 1e-6, "{t}");
        assert!(rolling_resistance_nm(0.02, 150.0, 0.1, -10.0) > 0.29);
        assert_eq!(rolling_resistance_nm(0.02, 150.0, 0.1, 0.0), 0.0);
    }
}
