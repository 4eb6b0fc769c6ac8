//! A board skeleton for a wheel-legged robot: an STM32F405 at 168 MHz under Embassy running
//! the robot's whole software (`wlv_ctrl::Robot`, supervised: the same code, built from the
//! same crates, as the QEMU image `firmware/m4f-qemu` proves bit-identical to the host) in a
//! 1 kHz control task:
//!
//! 1. the motors' replies on both CAN buses into the encoder readings (`wlv_drivers::joints`),
//! 2. the BMI088 over SPI1 into the IMU reading, its axes mapped to the body's,
//! 3. the e-stop input (PC13, active low) as the supervisor's e-stop request,
//! 4. one step of the software,
//! 5. the twelve torques out as MIT-mode frames: the front legs on CAN1, the rear on CAN2
//!    (twelve frames at 1 Mbit/s would take 1.3 ms on one bus: more than the period).
//!
//! It builds here (`cargo build --release` in this folder); it is not run: there is no board.
//! The pins are an STM32F405 board's usual ones and the parameters wlv-ctrl's defaults (the
//! thesis vehicle); a robot of one's own puts its own here.

#![no_std]
#![no_main]

use core::cell::RefCell;
use embassy_executor::Spawner;
use embassy_stm32::can::{self, Can, Frame};
use embassy_stm32::gpio::{Input, Level, Output, Pull, Speed};
use embassy_stm32::time::Hertz;
use embassy_stm32::{bind_interrupts, peripherals, rcc, spi, Config};
use embassy_time::{Delay, Duration, Instant, Ticker};
use embedded_hal_bus::spi::RefCellDevice;
use panic_halt as _;
use wlv_ctrl::{Params, Request, Robot, RobotInput, Setpoint, SupervisorParams};
use wlv_drivers::imu::{AxisMap, Bmi088, ImuSource};
use wlv_drivers::joints::{JointMap, Motors};
use wlv_drivers::mit::{MitRanges, MitReply};
use wlv_drivers::CanFrame;

bind_interrupts!(struct Irqs {
    CAN1_RX0 => can::Rx0InterruptHandler<peripherals::CAN1>;
    CAN1_RX1 => can::Rx1InterruptHandler<peripherals::CAN1>;
    CAN1_SCE => can::SceInterruptHandler<peripherals::CAN1>;
    CAN1_TX => can::TxInterruptHandler<peripherals::CAN1>;
    CAN2_RX0 => can::Rx0InterruptHandler<peripherals::CAN2>;
    CAN2_RX1 => can::Rx1InterruptHandler<peripherals::CAN2>;
    CAN2_SCE => can::SceInterruptHandler<peripherals::CAN2>;
    CAN2_TX => can::TxInterruptHandler<peripherals::CAN2>;
});

/// The control period.
const PERIOD_US: u64 = 1000;
/// A motor whose reply has not come for this many periods, or an IMU that has not answered for
/// this many, stops the robot (the supervisor's damping): its reading is stale.
const STALE_PERIODS: u32 = 20;
/// The CAN buses' bit rate.
const CAN_BITRATE: u32 = 1_000_000;

/// 168 MHz from an 8 MHz crystal (HSE / 4 x 168 / 2), APB1 42 MHz (the CAN buses' clock).
fn clocks() -> Config {
    let mut c = Config::default();
    c.rcc.hse = Some(rcc::Hse {
        freq: Hertz(8_000_000),
        mode: rcc::HseMode::Oscillator,
    });
    c.rcc.pll_src = rcc::PllSource::HSE;
    c.rcc.pll = Some(rcc::Pll {
        prediv: rcc::PllPreDiv::DIV4,
        mul: rcc::PllMul::MUL168,
        divp: Some(rcc::PllPDiv::DIV2),
        divq: Some(rcc::PllQDiv::DIV7),
        divr: None,
    });
    c.rcc.sys = rcc::Sysclk::PLL1_P;
    c.rcc.ahb_pre = rcc::AHBPrescaler::DIV1;
    c.rcc.apb1_pre = rcc::APBPrescaler::DIV4;
    c.rcc.apb2_pre = rcc::APBPrescaler::DIV2;
    c
}

/// The motors: ids 1 to 12 in wlv-ctrl's order (FL, FR, RL, RR; hip, knee, wheel), the knees
/// through a 6:1 belt and the right side's hips and knees mounted mirrored (reversed).
fn motors() -> Motors {
    let mut joints = [JointMap::default(); 12];
    for (k, j) in joints.iter_mut().enumerate() {
        let (leg, joint) = (k / 3, k % 3);
        let right = leg % 2 == 1;
        *j = JointMap {
            gear_ratio: if joint == 1 { 6.0 } else { 1.0 },
            reversed: right && joint < 2,
            zero_offset_rad: 0.0,
        };
    }
    let mut ids = [0u8; 12];
    for (k, id) in ids.iter_mut().enumerate() {
        *id = k as u8 + 1;
    }
    Motors { joints, ids }
}

/// A frame of wlv-drivers' as the CAN peripheral's.
fn to_peripheral(f: &CanFrame) -> Option<Frame> {
    Frame::new_standard(f.id, f.bytes()).ok()
}

/// A received frame's identifier and bytes as wlv-drivers'.
fn from_peripheral(f: &Frame) -> Option<CanFrame> {
    match f.id() {
        embedded_can::Id::Standard(id) => Some(CanFrame::new(id.as_raw(), f.data())),
        embedded_can::Id::Extended(_) => None,
    }
}

#[embassy_executor::main]
async fn main(_spawner: Spawner) {
    let p = embassy_stm32::init(clocks());

    // the BMI088 on SPI1 (SCK PA5, MISO PA6, MOSI PA7), its accelerometer's chip select PA4,
    // its gyro's PB0; mounted upside down under the body (its y and z the body's -y and -z)
    let mut spi_config = spi::Config::default();
    spi_config.frequency = Hertz(5_000_000);
    let bus = RefCell::new(spi::Spi::new_blocking(
        p.SPI1, p.PA5, p.PA7, p.PA6, spi_config,
    ));
    let accel_cs = Output::new(p.PA4, Level::High, Speed::VeryHigh);
    let gyro_cs = Output::new(p.PB0, Level::High, Speed::VeryHigh);
    let Ok(accel) = RefCellDevice::new(&bus, accel_cs, Delay);
    let Ok(gyro) = RefCellDevice::new(&bus, gyro_cs, Delay);
    let Ok(mut imu) = Bmi088::new(accel, gyro, &mut Delay) else {
        panic!("the BMI088 does not answer");
    };
    let mounting = AxisMap::new([[1, 0, 0], [0, -1, 0], [0, 0, -1]]).unwrap_or(AxisMap::IDENTITY);

    // the front legs' motors on CAN1 (RX PB8, TX PB9), the rear's on CAN2 (RX PB12, TX PB13)
    let mut front = Can::new(p.CAN1, p.PB8, p.PB9, Irqs);
    let mut rear = Can::new(p.CAN2, p.PB12, p.PB13, Irqs);
    for bus in [&mut front, &mut rear] {
        bus.modify_filters()
            .enable_bank(0, can::Fifo::Fifo0, can::filter::Mask32::accept_all());
        bus.set_bitrate(CAN_BITRATE);
        bus.enable().await;
    }
    // the e-stop button: pulled up, pressed to ground
    let estop = Input::new(p.PC13, Pull::Up);

    // the robot's software: its parameters (wlv-ctrl's defaults: the thesis vehicle) under
    // the supervisor with its defaults; on the AHRS, since the BMI088 gives rates and forces
    let defaults = Params::<f32>::default();
    let params = Params {
        attitude_source: wlv_ctrl::AttitudeSource::Ahrs,
        ahrs: wlv_ctrl::AhrsGains {
            level_calibration_s: 0.5,
            ..defaults.ahrs
        },
        ..defaults
    };
    let Ok(robot) = Robot::new(params) else {
        panic!("the parameters are refused");
    };
    let Ok(mut robot) = robot.supervised(SupervisorParams::default()) else {
        panic!("the supervisor's parameters are refused");
    };
    let motors = motors();
    let ranges = [MitRanges::AK80_6; 12];
    // each motor into its motor mode, on its own bus (the front legs' six ids on CAN1)
    let (front_ids, rear_ids) = motors.ids.split_at(6);
    for (bus, ids) in [(&mut front, front_ids), (&mut rear, rear_ids)] {
        for &id in ids {
            let enter = CanFrame::new(u16::from(id), &wlv_drivers::mit::ENTER_MOTOR_MODE);
            if let Some(f) = to_peripheral(&enter) {
                bus.write(&f).await;
            }
        }
    }

    let mut input = RobotInput {
        setpoint: Setpoint::standing(0.335),
        ..RobotInput::default()
    };
    // periods since each motor's last reply, and since the IMU's last reading
    let mut silent = [0u32; 12];
    let mut imu_silent = 0u32;
    let mut ticker = Ticker::every(Duration::from_micros(PERIOD_US));
    let mut last = Instant::now();
    loop {
        ticker.next().await;
        let now = Instant::now();
        input.sensors.dt_s = (now - last).as_micros() as f32 * 1e-6;
        last = now;
        // 1. the motors' replies, as many as came since the last period
        for bus in [&mut front, &mut rear] {
            while let Ok(envelope) = bus.try_read() {
                let Some(frame) = from_peripheral(&envelope.frame) else {
                    continue;
                };
                let Some(reply) = MitReply::decode(frame.bytes(), &ranges[0]) else {
                    continue;
                };
                if let Some(m) = motors.motor_of(reply.id) {
                    motors.apply(
                        &mut input.sensors,
                        m,
                        reply.position_rad,
                        reply.velocity_rad_s,
                    );
                    if let Some(s) = silent.get_mut(m) {
                        *s = 0;
                    }
                }
            }
        }
        for s in &mut silent {
            *s = s.saturating_add(1);
        }
        // 2. the IMU (a failed read keeps the last; twenty in a row stop the robot, below)
        match imu.read() {
            Ok(r) => {
                input.sensors.imu = mounting.body_imu(&r);
                imu_silent = 0;
            }
            Err(_) => imu_silent = imu_silent.saturating_add(1),
        }
        // 3. the e-stop (held: the supervisor damps from anywhere while it is pressed), and a
        // stale reading stops it the same way: a motor silent or the IMU failing for
        // STALE_PERIODS (after the first 100 ms: the first replies answer the first commands)
        let stale = silent.iter().any(|&s| s > STALE_PERIODS) || imu_silent > STALE_PERIODS;
        input.request = if estop.is_low() || (stale && now.as_millis() > 100) {
            Request::Stop
        } else {
            Request::None
        };
        // 4. the software
        let out = robot.step(&input);
        // 5. the torques: the front legs' six frames on CAN1, the rear's on CAN2
        let (frames, _saturated) = motors.mit_frames(&out.command, &ranges);
        let (front_frames, rear_frames) = frames.split_at(6);
        for (bus, frames) in [(&mut front, front_frames), (&mut rear, rear_frames)] {
            for f in frames {
                if let Some(f) = to_peripheral(f) {
                    // three mailboxes; a full one waits (six frames: 0.67 ms at 1 Mbit/s)
                    bus.write(&f).await;
                }
            }
        }
    }
}
