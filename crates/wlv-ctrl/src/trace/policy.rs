//! A learned policy as 32-bit words, so that the MCU runs the policy a trace was recorded with
//! (`wlv replay LOG --export-trace T --export-policy P` writes it; the firmware reads it beside
//! the trace): a header ([`PolicyHeader`]), then the network's parameters as f32 bits, in
//! [`Mlp`](crate::policy::Mlp)'s order.

use crate::policy::{ActionKind, ActionScale, Activation, MAX_LAYERS, MAX_WIDTH};

/// The first word of a policy file ("WLVP", little-endian).
pub const POLICY_MAGIC: u32 = u32::from_le_bytes(*b"WLVP");
/// The layout's version.
pub const POLICY_VERSION: u32 = 1;
/// Words of the header: magic, version, action kind, every, activation, the widths' count,
/// the widths (`MAX_LAYERS + 1`, zero past the count), the three scales, the parameters'
/// count.
pub const POLICY_HEADER_WORDS: usize = 6 + (MAX_LAYERS + 1) + 3 + 1;

/// What a policy file's header says: everything but the parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PolicyHeader {
    /// What the action drives.
    pub kind: ActionKind,
    /// Control periods a policy step.
    pub every: u32,
    /// The hidden layers' activation.
    pub activation: Activation,
    /// The layer widths, input first (the first `width_count`).
    pub widths: [usize; MAX_LAYERS + 1],
    /// How many of `widths` there are.
    pub width_count: usize,
    /// What an action of 1 means.
    pub scale: ActionScale,
}

impl PolicyHeader {
    /// The layer widths.
    pub fn widths(&self) -> &[usize] {
        self.widths.get(..self.width_count).unwrap_or(&[])
    }

    /// How many parameters follow the header: each layer's weights and biases.
    pub fn params(&self) -> usize {
        self.widths().windows(2).map(|w| w[1] * (w[0] + 1)).sum()
    }

    /// The header's words.
    pub fn encode(&self) -> [u32; POLICY_HEADER_WORDS] {
        let mut w = [0u32; POLICY_HEADER_WORDS];
        w[0] = POLICY_MAGIC;
        w[1] = POLICY_VERSION;
        w[2] = match self.kind {
            ActionKind::Posture => 0,
            ActionKind::LegTorques => 1,
            ActionKind::Torques => 2,
        };
        w[3] = self.every;
        w[4] = match self.activation {
            Activation::Tanh => 0,
            Activation::Relu => 1,
        };
        w[5] = self.width_count as u32;
        for (slot, &width) in w[6..6 + MAX_LAYERS + 1].iter_mut().zip(self.widths()) {
            *slot = width as u32;
        }
        let s = 6 + MAX_LAYERS + 1;
        w[s] = self.scale.tilt_rad.to_bits();
        w[s + 1] = self.scale.height_m.to_bits();
        w[s + 2] = self.scale.residual_nm.to_bits();
        w[s + 3] = self.params() as u32;
        w
    }

    /// The header of `words`, or `None` if they are not one of this layout: the magic or the
    /// version wrong, an unknown kind or activation, `every` 0, 2 to `MAX_LAYERS + 1` widths
    /// each 1 to `MAX_WIDTH` (zero past them), or a parameter count that is not theirs.
    pub fn decode(words: &[u32; POLICY_HEADER_WORDS]) -> Option<Self> {
        if words[0] != POLICY_MAGIC || words[1] != POLICY_VERSION || words[3] == 0 {
            return None;
        }
        let kind = match words[2] {
            0 => ActionKind::Posture,
            1 => ActionKind::LegTorques,
            2 => ActionKind::Torques,
            _ => return None,
        };
        let activation = match words[4] {
            0 => Activation::Tanh,
            1 => Activation::Relu,
            _ => return None,
        };
        let width_count = words[5] as usize;
        if !(2..=MAX_LAYERS + 1).contains(&width_count) {
            return None;
        }
        let mut widths = [0usize; MAX_LAYERS + 1];
        for (i, (slot, &word)) in widths.iter_mut().zip(&words[6..]).enumerate() {
            let w = word as usize;
            let ok = if i < width_count {
                (1..=MAX_WIDTH).contains(&w)
            } else {
                w == 0
            };
            if !ok {
                return None;
            }
            *slot = w;
        }
        let s = 6 + MAX_LAYERS + 1;
        let header = Self {
            kind,
            every: words[3],
            activation,
            widths,
            width_count,
            scale: ActionScale {
                tilt_rad: f32::from_bits(words[s]),
                height_m: f32::from_bits(words[s + 1]),
                residual_nm: f32::from_bits(words[s + 2]),
            },
        };
        (words[s + 3] as usize == header.params()).then_some(header)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn header() -> PolicyHeader {
        PolicyHeader {
            kind: ActionKind::LegTorques,
            every: 10,
            activation: Activation::Relu,
            widths: [39, 64, 8, 0, 0],
            width_count: 3,
            scale: ActionScale {
                tilt_rad: 0.05,
                height_m: 0.02,
                residual_nm: 12.5,
            },
        }
    }

    #[test]
    fn a_header_comes_back_as_it_went_and_counts_its_parameters() {
        let h = header();
        assert_eq!(h.params(), 64 * 40 + 8 * 65);
        let w = h.encode();
        assert_eq!(w[0], u32::from_le_bytes(*b"WLVP"));
        assert_eq!(w[POLICY_HEADER_WORDS - 1], (64 * 40 + 8 * 65) as u32);
        assert_eq!(PolicyHeader::decode(&w), Some(h));
        for (kind, activation) in [
            (ActionKind::Posture, Activation::Tanh),
            (ActionKind::Torques, Activation::Tanh),
        ] {
            let h = PolicyHeader {
                kind,
                activation,
                ..header()
            };
            assert_eq!(PolicyHeader::decode(&h.encode()), Some(h));
        }
        // the widest shape the network allows
        let wide = PolicyHeader {
            widths: [MAX_WIDTH; MAX_LAYERS + 1],
            width_count: MAX_LAYERS + 1,
            ..header()
        };
        assert_eq!(PolicyHeader::decode(&wide.encode()), Some(wide));
    }

    #[test]
    fn a_header_with_any_word_out_of_its_layout_is_refused() {
        let good = header().encode();
        let s = 6 + MAX_LAYERS + 1;
        let bad: [(usize, u32); 11] = [
            (0, 0x5456_4c57),
            (1, 2),
            (2, 3),
            (3, 0),
            (4, 2),
            (5, 1),
            (5, MAX_LAYERS as u32 + 2),
            (6, 0),
            (7, MAX_WIDTH as u32 + 1),
            (9, 5),
            (s + 3, good[s + 3] + 1),
        ];
        for (i, v) in bad {
            let mut w = good;
            w[i] = v;
            assert_eq!(PolicyHeader::decode(&w), None, "word {i} = {v}");
        }
        // fewer widths: the count of parameters must follow
        let mut w = good;
        w[5] = 2;
        w[8] = 0;
        assert_eq!(PolicyHeader::decode(&w), None);
        w[s + 3] = 64 * 40;
        assert_eq!(PolicyHeader::decode(&w).map(|h| h.widths()[1]), Some(64));
    }
}
