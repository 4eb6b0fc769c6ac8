//! The obstacle field (terrain 1): seeded, non-overlapping raised-cosine bumps.

use crate::rng::SplitMix64;

/// One bump: `height (1 + cos(pi r / radius)) / 2` within `radius` of its centre.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Bump {
    pub(super) x: f64,
    pub(super) y: f64,
    pub(super) height: f64,
    pub(super) radius: f64,
}

/// Up to `count` bumps drawn over `start_x_m..start_x_m + length_m` and `|y| <= half_width_m`,
/// each redrawn (up to 100 times) until it overlaps none before it.
pub(super) fn draw(
    seed: u64,
    count: u32,
    height_range_m: [f64; 2],
    radius_range_m: [f64; 2],
    start_x_m: f64,
    length_m: f64,
    half_width_m: f64,
) -> Vec<Bump> {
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
    bumps
}
