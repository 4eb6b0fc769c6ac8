//! Why wlv-kin's `Real` is not a simba `ComplexField` (feature `nalgebra`; not part of run.sh):
//! wlv-kin's vectors and matrices are nalgebra's, and their arithmetic is nalgebra's; their
//! lengths and the rotation of an attitude go through wlv-kin's own square root and
//! trigonometry. This measures both against nalgebra's own (simba's, over libm) for the same
//! job, in f32, each repeated over inputs the compiler cannot see, and whether the results are
//! the same bits.
//!
//!     cargo run --release --features nalgebra --bin nalgebra-cost
//!
//! Prints `N <operation> <wlv-kin instructions> <nalgebra instructions> <same bits: 1 or 0>`
//! (per call; under `qemu -icount shift=0` one SysTick tick is 40 instructions, so each figure
//! is the mean over the repetitions, to about 40 / REPS).

#![no_std]
#![no_main]

use core::fmt::Write;
use core::hint::black_box;
use cortex_m::peripheral::syst::SystClkSource;
use cortex_m::peripheral::SYST;
use cortex_m_rt::entry;
use cortex_m_semihosting::{debug, hio};
use nalgebra::{Rotation3, Vector2, Vector3};
use panic_semihosting as _;
use wlv_kin::{Attitude, Mat3, Real, Vec2, Vec3, VectorExt};

const REPS: u32 = 1000;

#[path = "../line.rs"]
mod line;
use line::Line;

/// Instructions per call of `f` (REPS calls on inputs derived from the counter).
fn cost(mut f: impl FnMut(f32) -> u32) -> (u32, u32) {
    let mut acc = 0u32;
    let before = SYST::get_current();
    for i in 0..REPS {
        acc ^= f(black_box(i as f32 * 1e-3));
    }
    let after = SYST::get_current();
    let ticks = before.wrapping_sub(after) & 0x00FF_FFFF;
    (ticks * 40 / REPS, acc)
}

fn row(
    out: &mut hio::HostStream,
    name: &str,
    ours: impl FnMut(f32) -> u32,
    theirs: impl FnMut(f32) -> u32,
) {
    let (a, bits_a) = cost(ours);
    let (b, bits_b) = cost(theirs);
    let mut line = Line {
        buf: [0; 400],
        len: 0,
    };
    let _ = writeln!(line, "N {name} {a} {b} {}", u32::from(bits_a == bits_b));
    let _ = out.write_all(line.buf.get(..line.len).unwrap_or(&[]));
}

fn bits3(v: [f32; 3]) -> u32 {
    v[0].to_bits() ^ v[1].to_bits().rotate_left(11) ^ v[2].to_bits().rotate_left(22)
}

#[entry]
fn main() -> ! {
    let (Ok(mut out), Some(mut p)) = (hio::hstdout(), cortex_m::Peripherals::take()) else {
        debug::exit(debug::EXIT_FAILURE);
        loop {
            cortex_m::asm::wfi();
        }
    };
    p.SYST.set_clock_source(SystClkSource::Core);
    p.SYST.set_reload(0x00FF_FFFF);
    p.SYST.clear_current();
    p.SYST.enable_counter();

    // the same nalgebra vector, its length two ways: wlv-kin's (generic code, as the controller
    // calls it) and simba's `ComplexField::norm` (concrete f32)
    fn ours<T: Real, V: VectorExt<T>>(v: &V) -> T {
        v.norm()
    }
    row(
        &mut out,
        "vector2_norm",
        |t| ours(&Vec2::new(0.3 + t, 0.2)).to_bits(),
        |t| Vector2::new(0.3 + t, 0.2).norm().to_bits(),
    );
    row(
        &mut out,
        "vector3_norm",
        |t| ours(&Vec3::new(0.3 + t, 0.2, -t)).to_bits(),
        |t| Vector3::new(0.3 + t, 0.2, -t).norm().to_bits(),
    );
    let bits = |r: Mat3<f32>| {
        let c = r.data.0;
        bits3(c[0]) ^ bits3(c[1]).rotate_left(3) ^ bits3(c[2]).rotate_left(7)
    };
    row(
        &mut out,
        "rotation_from_roll_pitch_yaw",
        |t| bits(Attitude::new(t, 0.2, 0.0).world_from_body()),
        |t| bits(Rotation3::from_euler_angles(t, 0.2, 0.0).into_inner()),
    );
    debug::exit(debug::EXIT_SUCCESS);
    loop {
        cortex_m::asm::wfi();
    }
}
