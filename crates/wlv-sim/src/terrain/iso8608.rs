//! ISO 8608 road profiles: a seeded sum of cosines with the class's displacement PSD
//! `Gd(n) = Gd(n0) (n / n0)^-2` over the band, the two tracks correlated as asked.

use super::ISO_BAND;
use crate::rng::SplitMix64;
use std::f64::consts::TAU;

/// One cosine of a track: `amplitude cos(k s + phase)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Wave {
    pub(super) amplitude: f64,
    /// rad/m
    pub(super) k: f64,
    pub(super) phase: f64,
}

/// The right and left tracks of class `k` (A = 0 .. H = 7): `components` cosines each, the
/// left one `track_correlation * right + sqrt(1 - c^2) * independent`.
pub(super) fn draw(k: u32, seed: u64, components: u32, track_correlation: f64) -> [Vec<Wave>; 2] {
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
    [shared, left]
}
