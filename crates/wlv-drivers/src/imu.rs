//! The IMU as the robot's software needs it: each control period the body's angular velocity
//! (rad/s) and the specific force (m/s^2, gravity reading as +1 g up at rest), in the body's
//! frame (x forward, y left, z up). wlv-ctrl's AHRS makes the attitude of them
//! (`controller.attitude_source = "ahrs"`), as the simulation's sensor model does.
//!
//! [`ImuSource`] is what a board provides; [`Bmi088`] is one, on the `bmi088` driver crate
//! (embedded-hal 1.0 SPI). [`AxisMap`] turns the chip's axes into the body's, however the chip
//! is mounted.

use embedded_hal::delay::DelayNs;
use embedded_hal::spi::SpiDevice;
use wlv_ctrl::Imu;

/// One reading, in the chip's own axes.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ImuReading {
    /// Angular velocity, rad/s.
    pub angular_velocity_rad_s: [f32; 3],
    /// Specific force, m/s^2.
    pub linear_acceleration_m_s2: [f32; 3],
}

/// An IMU the stack can read once a period.
pub trait ImuSource {
    /// What a failed read gives.
    type Error;
    /// The latest reading.
    fn read(&mut self) -> Result<ImuReading, Self::Error>;
}

/// The chip's mounting: the body's axes as signed chip axes (each row one body axis: `+1` or
/// `-1` in the chip axis it is), a proper rotation (no mirror).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct AxisMap {
    rows: [[i8; 3]; 3],
}

impl AxisMap {
    /// The chip's axes are the body's.
    pub const IDENTITY: Self = Self {
        rows: [[1, 0, 0], [0, 1, 0], [0, 0, 1]],
    };

    /// A mounting, or `None` unless every row and column has one `+-1` and the rest zeros and
    /// the determinant is +1 (a mirror image cannot be mounted).
    pub fn new(rows: [[i8; 3]; 3]) -> Option<Self> {
        let one = |v: i8| v == 1 || v == -1;
        let rows_ok = rows.iter().all(|r| {
            r.iter().filter(|&&v| one(v)).count() == 1 && r.iter().all(|&v| v == 0 || one(v))
        });
        let cols_ok = (0..3).all(|c| rows.iter().filter(|r| r[c] != 0).count() == 1);
        let m = rows.map(|r| r.map(i32::from));
        let det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
        (rows_ok && cols_ok && det == 1).then_some(Self { rows })
    }

    /// A chip vector in the body's axes.
    pub fn to_body(&self, v: [f32; 3]) -> [f32; 3] {
        self.rows.map(|r| {
            r.iter()
                .zip(v)
                .fold(0.0f32, |sum, (&m, x)| sum + f32::from(m) * x)
        })
    }

    /// The reading as wlv-ctrl's IMU input, in the body's axes. The attitude is left zero: the
    /// AHRS (`attitude_source = "ahrs"`) makes it from these.
    pub fn body_imu(&self, r: &ImuReading) -> Imu<f32> {
        let w = self.to_body(r.angular_velocity_rad_s);
        let a = self.to_body(r.linear_acceleration_m_s2);
        Imu {
            angular_velocity_rad_s: wlv_kin::Vec3::new(w[0], w[1], w[2]),
            linear_acceleration_m_s2: wlv_kin::Vec3::new(a[0], a[1], a[2]),
            ..Imu::default()
        }
    }
}

/// The BMI088's accelerometer at its reset range, +-6 g: m/s^2 a count.
pub const BMI088_ACCEL_M_S2_PER_COUNT: f32 = 6.0 * 9.806_65 / 32768.0;
/// The BMI088's gyro at +-2000 deg/s (the driver's setting): 16.384 counts a deg/s, so rad/s
/// a count.
pub const BMI088_GYRO_RAD_S_PER_COUNT: f32 = core::f32::consts::PI / 180.0 / 16.384;

type Accel<S> = bmi088::Accelerometer<bmi088::SpiInterface<S>>;
type Gyro<S> = bmi088::Gyroscope<bmi088::SpiInterface<S>>;

/// Bosch's BMI088 on two SPI devices (its accelerometer and its gyro have a chip select each),
/// through the `bmi088` crate. The driver leaves the accelerometer at its reset configuration
/// (+-6 g, 100 Hz output) and sets the gyro to +-2000 deg/s at a 2 kHz output.
pub struct Bmi088<A, G> {
    accel: Accel<A>,
    gyro: Gyro<G>,
}

/// What can go wrong with the BMI088.
#[derive(Debug)]
pub enum Bmi088Error<EA, EG> {
    /// The accelerometer's bus, or it did not answer with its chip id.
    Accel(bmi088::Error<EA, EA>),
    /// The gyro's.
    Gyro(bmi088::Error<EG, EG>),
}

impl<A, EA, G, EG> Bmi088<A, G>
where
    A: SpiDevice<u8, Error = EA>,
    G: SpiDevice<u8, Error = EG>,
    EA: core::fmt::Debug,
    EG: core::fmt::Debug,
{
    /// Resets both parts, checks their chip ids and configures them.
    pub fn new(accel: A, gyro: G, delay: &mut impl DelayNs) -> Result<Self, Bmi088Error<EA, EG>> {
        let mut accel = bmi088::Builder::new_accel_spi(accel);
        let mut gyro = bmi088::Builder::new_gyro_spi(gyro);
        accel.setup(delay).map_err(Bmi088Error::Accel)?;
        gyro.setup(delay).map_err(Bmi088Error::Gyro)?;
        Ok(Self { accel, gyro })
    }
}

impl<A, EA, G, EG> ImuSource for Bmi088<A, G>
where
    A: SpiDevice<u8, Error = EA>,
    G: SpiDevice<u8, Error = EG>,
    EA: core::fmt::Debug,
    EG: core::fmt::Debug,
{
    type Error = Bmi088Error<EA, EG>;

    fn read(&mut self) -> Result<ImuReading, Self::Error> {
        let a = self.accel.get_accel().map_err(Bmi088Error::Accel)?;
        let w = self.gyro.get_gyro().map_err(Bmi088Error::Gyro)?;
        Ok(ImuReading {
            angular_velocity_rad_s: w.map(|c| f32::from(c) * BMI088_GYRO_RAD_S_PER_COUNT),
            linear_acceleration_m_s2: a.map(|c| f32::from(c) * BMI088_ACCEL_M_S2_PER_COUNT),
        })
    }
}
