//! The compact trace a run keeps in memory for plots and metrics, and the names of legs and
//! joints used by every recorder.

use wlv_ctrl::Setpoint;
use wlv_kin::LegId;
use wlv_sim::Sample;

/// Hip, knee and wheel of four legs.
pub const JOINTS: usize = 12;

/// A wheel is on the ground when the normal force exceeds this, N.
pub const CONTACT_N: f64 = 1.0;

/// `fl_hip`, `fl_knee`, `fl_wheel`, ... in `motor_index` order.
pub fn joint_name(k: usize) -> String {
    let leg = LegId::ALL.get(k / 3).copied().unwrap_or(LegId::FrontLeft);
    let joint = ["hip", "knee", "wheel"]
        .get(k % 3)
        .copied()
        .unwrap_or("hip");
    format!("{}_{joint}", leg_name(leg))
}

/// `fl`, `fr`, `rl`, `rr`.
pub fn leg_name(leg: LegId) -> &'static str {
    match leg {
        LegId::FrontLeft => "fl",
        LegId::FrontRight => "fr",
        LegId::RearLeft => "rl",
        LegId::RearRight => "rr",
    }
}
/// One logged instant, reduced to what plots and metrics need.
#[derive(Clone, Debug, Default)]
pub struct TraceRow {
    /// s
    pub t_s: f64,
    /// Centre of mass x, m.
    pub x_m: f64,
    /// Centre of mass z, m.
    pub z_m: f64,
    /// deg
    pub roll_deg: f64,
    /// deg
    pub pitch_deg: f64,
    /// Centre of mass above the mean of the wheel centres, m (the stand height on flat
    /// ground with the body level).
    pub stand_height_m: f64,
    /// Set-point roll, deg.
    pub desired_roll_deg: f64,
    /// Set-point pitch, deg.
    pub desired_pitch_deg: f64,
    /// Wheel centres' x, m.
    pub wheel_x_m: [f64; 4],
    /// Wheel centres' z, m.
    pub wheel_z_m: [f64; 4],
    /// Applied joint torques, N m.
    pub torque_nm: [f64; JOINTS],
    /// The controller's torques before the motors, N m.
    pub commanded_nm: [f64; JOINTS],
    /// Joint speeds, rad/s.
    pub speed_rad_s: [f64; JOINTS],
    /// Set-point height, m.
    pub desired_height_m: f64,
    /// Joint angles, deg.
    pub angle_deg: [f64; JOINTS],
    /// Centre of mass y, m.
    pub y_m: f64,
    /// True heading, deg.
    pub yaw_deg: f64,
    /// True yaw rate about the world's z, deg/s.
    pub yaw_rate_deg_s: f64,
    /// The controller's yaw-rate set point, deg/s, and whether it steered.
    pub yaw_rate_set_deg_s: f64,
    /// See `yaw_rate_set_deg_s`.
    pub yaw_control: bool,
    /// Horizontal speed of the centre of mass, m/s.
    pub horizontal_speed_m_s: f64,
    /// With a course: the pose guidance was given (x, y m, yaw deg).
    pub pose_estimate: Option<[f64; 3]>,
    /// With a course: guidance has finished it.
    pub course_done: bool,
    /// The legs drive the body (no supervisor, or one driving): the health check's rows.
    pub driving: bool,
}

impl TraceRow {
    /// The row of a sample.
    pub fn of(s: &Sample, sp: &Setpoint<f32>) -> Self {
        let mut r = TraceRow {
            t_s: s.t_s,
            x_m: s.position_m.x,
            z_m: s.position_m.z,
            roll_deg: s.attitude.roll_rad.to_degrees(),
            pitch_deg: s.attitude.pitch_rad.to_degrees(),
            desired_roll_deg: f64::from(sp.roll_rad).to_degrees(),
            desired_pitch_deg: f64::from(sp.pitch_rad).to_degrees(),
            ..TraceRow::default()
        };
        for (i, w) in s.wheel_centre_m.iter().enumerate() {
            r.wheel_x_m[i] = w.x;
            r.wheel_z_m[i] = w.z;
        }
        for (k, j) in s.joints.iter().enumerate() {
            r.torque_nm[k] = j.applied_nm;
            r.commanded_nm[k] = j.commanded_nm;
            r.speed_rad_s[k] = j.speed_rad_s;
            r.angle_deg[k] = j.angle_rad.to_degrees();
        }
        r.desired_height_m = f64::from(sp.height_m);
        r.stand_height_m = r.z_m - r.wheel_z_m.iter().sum::<f64>() / 4.0;
        r.y_m = s.position_m.y;
        r.yaw_deg = s.attitude.yaw_rad.to_degrees();
        r.yaw_rate_deg_s =
            wlv_ctrl::world_yaw_rate(&s.attitude, &s.angular_velocity_rad_s).to_degrees();
        r.yaw_rate_set_deg_s = f64::from(s.setpoint.yaw_rate_rad_s).to_degrees();
        r.yaw_control = s.setpoint.yaw_control;
        r.horizontal_speed_m_s = s.velocity_m_s.x.hypot(s.velocity_m_s.y);
        r.pose_estimate = s.pose_estimate.map(|p| {
            [
                f64::from(p.x_m),
                f64::from(p.y_m),
                f64::from(p.yaw_rad).to_degrees(),
            ]
        });
        r.course_done = s.guidance.is_some_and(|g| g.done);
        r.driving = super::events::driving(s);
        r
    }
}

/// The `f64` words a [`TraceRow`] is stored as in a spilled trace.
const ROW_WORDS: usize = 77;

impl TraceRow {
    /// The row as words (bools as 0 and 1, an absent pose estimate as a 0 flag).
    fn to_words(&self) -> [f64; ROW_WORDS] {
        // destructured so that a new field cannot be forgotten here
        let TraceRow {
            t_s,
            x_m,
            z_m,
            roll_deg,
            pitch_deg,
            stand_height_m,
            desired_roll_deg,
            desired_pitch_deg,
            wheel_x_m,
            wheel_z_m,
            torque_nm,
            commanded_nm,
            speed_rad_s,
            desired_height_m,
            angle_deg,
            y_m,
            yaw_deg,
            yaw_rate_deg_s,
            yaw_rate_set_deg_s,
            yaw_control,
            horizontal_speed_m_s,
            pose_estimate,
            course_done,
            driving,
        } = self;
        let flag = |b: bool| if b { 1.0 } else { 0.0 };
        let words = [*t_s, *x_m, *z_m, *roll_deg, *pitch_deg, *stand_height_m]
            .into_iter()
            .chain([*desired_roll_deg, *desired_pitch_deg, *desired_height_m])
            .chain(wheel_x_m.iter().chain(wheel_z_m).copied())
            .chain(torque_nm.iter().chain(commanded_nm).copied())
            .chain(speed_rad_s.iter().chain(angle_deg).copied())
            .chain([*y_m, *yaw_deg, *yaw_rate_deg_s, *yaw_rate_set_deg_s])
            .chain([
                flag(*yaw_control),
                *horizontal_speed_m_s,
                flag(*course_done),
                flag(*driving),
            ])
            .chain([flag(pose_estimate.is_some())])
            .chain(pose_estimate.unwrap_or([0.0; 3]));
        let mut out = [0.0; ROW_WORDS];
        for (o, v) in out.iter_mut().zip(words) {
            *o = v;
        }
        out
    }

    /// The row of [`TraceRow::to_words`]' words.
    fn from_words(w: &[f64; ROW_WORDS]) -> Self {
        let mut it = w.iter().copied();
        let mut next = || it.next().unwrap_or(0.0);
        let mut r = TraceRow {
            t_s: next(),
            x_m: next(),
            z_m: next(),
            roll_deg: next(),
            pitch_deg: next(),
            stand_height_m: next(),
            desired_roll_deg: next(),
            desired_pitch_deg: next(),
            desired_height_m: next(),
            ..TraceRow::default()
        };
        let arrays: [&mut [f64]; 6] = [
            &mut r.wheel_x_m,
            &mut r.wheel_z_m,
            &mut r.torque_nm,
            &mut r.commanded_nm,
            &mut r.speed_rad_s,
            &mut r.angle_deg,
        ];
        for a in arrays {
            a.iter_mut().for_each(|v| *v = next());
        }
        r.y_m = next();
        r.yaw_deg = next();
        r.yaw_rate_deg_s = next();
        r.yaw_rate_set_deg_s = next();
        r.yaw_control = next() != 0.0;
        r.horizontal_speed_m_s = next();
        r.course_done = next() != 0.0;
        r.driving = next() != 0.0;
        let has_pose = next() != 0.0;
        let pose = [next(), next(), next()];
        r.pose_estimate = has_pose.then_some(pose);
        r
    }
}

/// Anything that can hand over a run's rows in order, as often as asked: the metrics take
/// several passes.
pub trait Rows {
    /// Calls `f` on every row, in order.
    fn each(&self, f: &mut dyn FnMut(&TraceRow)) -> std::io::Result<()>;
}

impl Rows for [TraceRow] {
    fn each(&self, f: &mut dyn FnMut(&TraceRow)) -> std::io::Result<()> {
        self.iter().for_each(f);
        Ok(())
    }
}

impl Rows for Vec<TraceRow> {
    fn each(&self, f: &mut dyn FnMut(&TraceRow)) -> std::io::Result<()> {
        self.as_slice().each(f)
    }
}

/// The rows kept in memory before a trace spills to a file: 164 s at the default 100 Hz log
/// rate, about 10 MB (every run of the reproduction and the study stays in memory).
pub const IN_MEMORY_ROWS: usize = 1 << 14;

/// A run's trace in bounded memory. Up to [`IN_MEMORY_ROWS`] rows it is a plain vector; past
/// that every row goes to an anonymous temporary file (deleted when the trace is dropped),
/// which [`Rows::each`] reads back for the metrics, and memory keeps an envelope for the plots:
/// for each bucket of `stride` consecutive rows (a power of two that doubles whenever the
/// kept rows fill up again) two rows, every field's smallest and its largest over the bucket
/// (the first with the bucket's first time, the second with its last). A line through them
/// covers what every row would have drawn, a one-sample spike included.
#[derive(Debug, Default)]
pub struct Trace {
    kept: Vec<TraceRow>,
    /// The bucket being filled (its smallest and largest words, rows in it).
    open: Option<([f64; ROW_WORDS], [f64; ROW_WORDS], usize)>,
    stride: usize,
    count: usize,
    spill: Option<std::io::BufWriter<std::fs::File>>,
    cap: usize,
}

impl Trace {
    /// An empty trace that keeps at most [`IN_MEMORY_ROWS`] rows in memory.
    pub fn new() -> Self {
        Self::with_capacity(IN_MEMORY_ROWS)
    }

    /// An empty trace that keeps at most `cap` (at least 4, rounded up to even) rows in memory.
    pub fn with_capacity(cap: usize) -> Self {
        Self {
            stride: 1,
            cap: cap.max(4).next_multiple_of(2),
            ..Self::default()
        }
    }

    /// Appends a row; fails only when the temporary file cannot be written.
    pub fn push(&mut self, row: TraceRow) -> std::io::Result<()> {
        use std::io::Write;
        let words = row.to_words();
        self.count += 1;
        if self.spill.is_none() {
            if self.kept.len() < self.cap {
                self.kept.push(row);
                return Ok(());
            }
            // the memory is full: every row so far to the file, the kept ones to buckets of 4
            let mut file = std::io::BufWriter::new(tempfile::tempfile()?);
            for r in &self.kept {
                file.write_all(bytes_of(&r.to_words()).as_slice())?;
            }
            self.spill = Some(file);
            halve(&mut self.kept);
            self.stride = 4;
        }
        if let Some(file) = &mut self.spill {
            file.write_all(bytes_of(&words).as_slice())?;
        }
        let (lo, hi, n) = self.open.get_or_insert((words, words, 0));
        for ((l, h), w) in lo.iter_mut().zip(hi.iter_mut()).zip(&words) {
            *l = l.min(*w);
            *h = h.max(*w);
        }
        *n += 1;
        if *n == self.stride {
            self.close_bucket();
        }
        Ok(())
    }

    /// Moves the open bucket into the kept rows, halving them (buckets merged in pairs) when
    /// they are full.
    fn close_bucket(&mut self) {
        let Some((lo, hi, _)) = self.open.take() else {
            return;
        };
        if self.kept.len() + 2 > self.cap {
            halve(&mut self.kept);
            self.stride *= 2;
        }
        self.kept.push(TraceRow::from_words(&lo));
        self.kept.push(TraceRow::from_words(&hi));
    }

    /// Rows pushed.
    pub fn len(&self) -> usize {
        self.count
    }

    /// Whether no row was pushed.
    pub fn is_empty(&self) -> bool {
        self.count == 0
    }

    /// Whether the rows went to a temporary file (the kept rows are then an envelope of
    /// buckets of [`Trace::stride`] rows).
    pub fn spilled(&self) -> bool {
        self.spill.is_some()
    }

    /// 1, or with a spilled trace the rows in each kept bucket.
    pub fn stride(&self) -> usize {
        self.stride
    }

    /// The rows kept in memory: every row, or a spilled trace's envelope (two rows a bucket;
    /// the last bucket once [`Trace::flush`] closed it).
    pub fn kept(&self) -> &[TraceRow] {
        &self.kept
    }

    /// The kept rows, for the plots.
    pub fn into_kept(mut self) -> Vec<TraceRow> {
        self.close_bucket();
        self.kept
    }

    /// Writes out what is buffered, so that [`Rows::each`] reads every row, and closes the
    /// last bucket of the envelope.
    pub fn flush(&mut self) -> std::io::Result<()> {
        use std::io::Write;
        self.close_bucket();
        match &mut self.spill {
            Some(f) => f.flush(),
            None => Ok(()),
        }
    }
}

/// Every group of four rows (four rows, or two buckets' smallest and largest) as one
/// bucket's smallest and largest, in place: half the rows, no copy of them.
fn halve(kept: &mut Vec<TraceRow>) {
    let buckets = kept.len().div_ceil(4);
    for i in 0..buckets {
        let mut lo = [f64::INFINITY; ROW_WORDS];
        let mut hi = [f64::NEG_INFINITY; ROW_WORDS];
        for r in kept.iter().skip(4 * i).take(4) {
            for ((l, h), v) in lo.iter_mut().zip(hi.iter_mut()).zip(&r.to_words()) {
                *l = l.min(*v);
                *h = h.max(*v);
            }
        }
        // rows 2i and 2i + 1 were read already (2i + 1 < 4i past the first group)
        if let Some(r) = kept.get_mut(2 * i) {
            *r = TraceRow::from_words(&lo);
        }
        if let Some(r) = kept.get_mut(2 * i + 1) {
            *r = TraceRow::from_words(&hi);
        }
    }
    kept.truncate(2 * buckets);
}

fn bytes_of(words: &[f64; ROW_WORDS]) -> [u8; 8 * ROW_WORDS] {
    let mut b = [0; 8 * ROW_WORDS];
    for (chunk, w) in b.chunks_exact_mut(8).zip(words) {
        chunk.copy_from_slice(&w.to_le_bytes());
    }
    b
}

impl Rows for Trace {
    /// Every row: from memory, or read back from the temporary file (flush it first).
    fn each(&self, f: &mut dyn FnMut(&TraceRow)) -> std::io::Result<()> {
        use std::io::{Read, Seek};
        let Some(spill) = &self.spill else {
            return self.kept.each(f);
        };
        if !spill.buffer().is_empty() {
            return Err(std::io::Error::other(
                "the trace's file is read before its last rows were written (flush first)",
            ));
        }
        let mut file = spill.get_ref();
        file.seek(std::io::SeekFrom::Start(0))?;
        let mut reader = std::io::BufReader::with_capacity(1 << 16, file);
        let mut bytes = [0; 8 * ROW_WORDS];
        let mut words = [0.0; ROW_WORDS];
        for _ in 0..self.count {
            reader.read_exact(&mut bytes)?;
            for (w, chunk) in words.iter_mut().zip(bytes.chunks_exact(8)) {
                let mut b = [0; 8];
                b.copy_from_slice(chunk);
                *w = f64::from_le_bytes(b);
            }
            f(&TraceRow::from_words(&words));
        }
        // later rows are appended where the writing stopped
        file.seek(std::io::SeekFrom::End(0))?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A row whose every word differs: `seed + i / 64` for its i-th, bools and the pose
    /// estimate's presence as given.
    fn row(seed: f64, flags: bool) -> TraceRow {
        let mut w = [0.0; ROW_WORDS];
        for (i, v) in w.iter_mut().enumerate() {
            *v = seed + i as f64 / 64.0;
        }
        let mut r = TraceRow::from_words(&w);
        r.yaw_control = flags;
        r.course_done = !flags;
        r.pose_estimate = flags.then_some([seed, -seed, 0.5]);
        r
    }

    fn same(a: &TraceRow, b: &TraceRow) -> bool {
        a.to_words() == b.to_words() && format!("{a:?}") == format!("{b:?}")
    }

    #[test]
    fn a_row_survives_its_words() {
        for flags in [true, false] {
            let r = row(3.0, flags);
            let back = TraceRow::from_words(&r.to_words());
            assert!(same(&r, &back), "{r:?}\n{back:?}");
        }
        // every word is a field: none is left at the default by the decoder
        let mut r = row(1.0, true);
        r.course_done = true;
        let words = r.to_words();
        assert!(words.iter().all(|&w| w != 0.0), "{words:?}");
        assert_eq!(r.angle_deg[11], 1.0 + (9 + 8 + 24 + 23) as f64 / 64.0);
        assert_eq!(r.t_s, 1.0);
    }

    #[test]
    fn a_trace_past_its_memory_goes_to_a_file_and_keeps_an_envelope() {
        let mut t = Trace::with_capacity(8);
        let mut rows: Vec<TraceRow> = (0..37).map(|i| row(f64::from(i), i % 3 == 0)).collect();
        rows[21].pitch_deg = 1000.0; // a one-sample spike
        for (i, r) in rows.iter().enumerate() {
            t.push(r.clone()).unwrap();
            assert_eq!(t.spilled(), i >= 8, "row {i}");
            assert!(t.kept().len() <= 8);
        }
        assert_eq!(t.len(), 37);
        // reading before the last rows are written is an error, not a short trace
        assert!(t.each(&mut |_| {}).is_err());
        t.flush().unwrap();
        // the envelope: (smallest, largest) pairs over consecutive buckets covering every row
        let kept = t.kept();
        assert!(kept.len() <= 8 && kept.len() % 2 == 0, "{}", kept.len());
        // 37 rows in 4 buckets: of at most 16 rows
        assert_eq!(t.stride(), 16);
        let mut next = 0.0;
        for pair in kept.chunks(2) {
            let (lo, hi) = (&pair[0], &pair[1]);
            assert_eq!(lo.t_s, next, "buckets follow each other");
            assert!(hi.t_s >= lo.t_s && hi.t_s - lo.t_s < 16.0);
            assert!(lo.x_m <= hi.x_m && lo.angle_deg[11] <= hi.angle_deg[11]);
            next = hi.t_s + 1.0;
        }
        assert_eq!(next, 37.0, "the last row is in the last bucket");
        assert!(
            kept.iter().any(|r| r.pitch_deg == 1000.0),
            "the spike is kept"
        );
        for _pass in 0..2 {
            let mut back = Vec::new();
            t.each(&mut |r| back.push(r.clone())).unwrap();
            assert_eq!(back.len(), rows.len());
            assert!(back.iter().zip(&rows).all(|(a, b)| same(a, b)));
        }
        // rows pushed after a reading are appended, not written over the first ones
        t.push(row(99.0, true)).unwrap();
        t.flush().unwrap();
        let mut ts = Vec::new();
        t.each(&mut |r| ts.push(r.t_s)).unwrap();
        assert_eq!(ts.len(), 38);
        assert_eq!((ts[0], ts[36], ts[37]), (0.0, 36.0, 99.0));
    }

    #[test]
    fn a_short_trace_stays_in_memory_whole() {
        let mut t = Trace::new();
        for i in 0..100 {
            t.push(row(f64::from(i), false)).unwrap();
        }
        assert!(!t.spilled() && t.stride() == 1 && t.kept().len() == 100);
        let mut n = 0;
        t.each(&mut |r| {
            assert_eq!(r.t_s, f64::from(n));
            n += 1;
        })
        .unwrap();
        assert_eq!(n, 100);
    }
}
