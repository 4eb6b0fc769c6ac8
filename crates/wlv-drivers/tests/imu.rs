//! The IMU boundary: the BMI088 driver on a simulated chip (its registers behind an
//! embedded-hal SPI device, the accelerometer's dummy byte included), its counts scaled to SI
//! units by the datasheet's ranges, and the chip's mounting turned into the body's axes.

use embedded_hal::delay::DelayNs;
use embedded_hal::spi::{ErrorType, Operation, SpiDevice};
use wlv_drivers::imu::{
    AxisMap, Bmi088, ImuReading, ImuSource, BMI088_ACCEL_M_S2_PER_COUNT,
    BMI088_GYRO_RAD_S_PER_COUNT,
};

/// One part of the chip: its registers, and whether its reads send a dummy byte first (the
/// accelerometer's do, datasheet 6.1.2).
struct Part {
    regs: [u8; 128],
    dummy: bool,
}

impl Part {
    fn new(chip_id: u8, data_at: usize, counts: [i16; 3], dummy: bool) -> Self {
        let mut regs = [0u8; 128];
        regs[0] = chip_id;
        for (k, c) in counts.iter().enumerate() {
            let [lo, hi] = c.to_le_bytes();
            regs[data_at + 2 * k] = lo;
            regs[data_at + 2 * k + 1] = hi;
        }
        Self { regs, dummy }
    }
}

impl ErrorType for Part {
    type Error = core::convert::Infallible;
}

impl SpiDevice<u8> for Part {
    fn transaction(&mut self, ops: &mut [Operation<'_, u8>]) -> Result<(), Self::Error> {
        for op in ops {
            if let Operation::TransferInPlace(buf) = op {
                let reg = usize::from(buf[0] & 0x7F);
                if buf[0] & 0x80 != 0 {
                    let first = if self.dummy { 2 } else { 1 };
                    for (i, b) in buf.iter_mut().enumerate().skip(first) {
                        *b = self.regs[(reg + i - first) % 128];
                    }
                } else {
                    // a write: a reset or a configuration; the registers read keep their values
                    let _ = (reg, buf[1]);
                }
            }
        }
        Ok(())
    }
}

struct NoDelay;
impl DelayNs for NoDelay {
    fn delay_ns(&mut self, _: u32) {}
}

/// The driver resets and checks both parts, and its reading is the registers' counts at the
/// datasheet's scales: +-6 g over 32768 counts, 16.384 counts a deg/s.
#[test]
fn the_bmi088_reads_si_units_from_its_registers() {
    // 1 g on z, 0.5 g on x; 100 deg/s about y
    let accel = Part::new(0x1E, 0x12, [2731, 0, 5461], true);
    let gyro = Part::new(0x0F, 0x02, [0, 1638, -819], false);
    let mut imu = Bmi088::new(accel, gyro, &mut NoDelay).expect("both parts answer");
    let r = imu.read().unwrap();
    let g = 9.806_65;
    let close = |a: f32, b: f32, tol: f32| (a - b).abs() <= tol;
    let count = BMI088_ACCEL_M_S2_PER_COUNT;
    assert!(close(r.linear_acceleration_m_s2[2], g, count), "{r:?}");
    assert!(
        close(r.linear_acceleration_m_s2[0], 0.5 * g, count),
        "{r:?}"
    );
    let rate = BMI088_GYRO_RAD_S_PER_COUNT;
    assert!(
        close(r.angular_velocity_rad_s[1], 100f32.to_radians(), rate),
        "{r:?}"
    );
    assert!(
        close(r.angular_velocity_rad_s[2], -50f32.to_radians(), rate),
        "{r:?}"
    );
    // a part that answers another chip id is refused
    let wrong = Part::new(0x00, 0x12, [0; 3], true);
    let gyro = Part::new(0x0F, 0x02, [0; 3], false);
    assert!(Bmi088::new(wrong, gyro, &mut NoDelay).is_err());
}

/// Mountings: only proper rotations of the axes are taken; a chip mounted upside down (its z
/// down, its y to the right) reads gravity as the body's +z once mapped, and the body's roll
/// rate with its sign.
#[test]
fn the_chips_axes_become_the_bodys() {
    assert!(
        AxisMap::new([[1, 0, 0], [0, 1, 0], [0, 0, -1]]).is_none(),
        "a mirror"
    );
    assert!(
        AxisMap::new([[1, 0, 0], [1, 0, 0], [0, 0, 1]]).is_none(),
        "an axis twice"
    );
    assert!(AxisMap::new([[2, 0, 0], [0, 1, 0], [0, 0, 1]]).is_none());
    let flipped = AxisMap::new([[1, 0, 0], [0, -1, 0], [0, 0, -1]]).expect("a rotation");
    let reading = ImuReading {
        angular_velocity_rad_s: [0.3, 0.2, 0.1],
        linear_acceleration_m_s2: [0.0, 0.0, -9.8],
    };
    let imu = flipped.body_imu(&reading);
    assert_eq!(imu.linear_acceleration_m_s2.z, 9.8);
    assert_eq!(
        [
            imu.angular_velocity_rad_s.x,
            imu.angular_velocity_rad_s.y,
            imu.angular_velocity_rad_s.z
        ],
        [0.3, -0.2, -0.1]
    );
    // every one of the 24 proper rotations is accepted, and keeps a vector's length
    let mut proper = 0;
    for p in [
        [0, 1, 2],
        [0, 2, 1],
        [1, 0, 2],
        [1, 2, 0],
        [2, 0, 1],
        [2, 1, 0],
    ] {
        for signs in 0..8 {
            let mut rows = [[0i8; 3]; 3];
            for (r, &c) in p.iter().enumerate() {
                rows[r][c] = if signs >> r & 1 == 1 { -1 } else { 1 };
            }
            if let Some(m) = AxisMap::new(rows) {
                proper += 1;
                let v = m.to_body([1.0, 2.0, 3.0]);
                assert_eq!(v.iter().map(|x| x * x).sum::<f32>(), 14.0);
            }
        }
    }
    assert_eq!(proper, 24);
    assert_eq!(AxisMap::IDENTITY.to_body([1.0, 2.0, 3.0]), [1.0, 2.0, 3.0]);
}
