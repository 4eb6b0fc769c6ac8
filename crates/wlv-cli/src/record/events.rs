//! Events worth a line in the log panel: motors entering saturation, wheels leaving and
//! regaining the ground, the scenario's scheduled events beginning and ending.

use super::trace::{joint_name, leg_name, CONTACT_N, JOINTS};
use wlv_kin::LegId;
use wlv_sim::Sample;

/// Something worth a line in the log panel.
#[derive(Clone, Debug, PartialEq)]
pub struct Event {
    /// When, s.
    pub t_s: f64,
    /// foxglove.Log level: 2 INFO, 3 WARNING, 4 ERROR.
    pub level: u8,
    /// What happened.
    pub message: String,
}

/// The shortest time off the ground the health check counts as a lift-off, s.
pub const HOP_S: f64 = 0.02;

/// Turns the samples into events: motors entering saturation, wheels leaving and regaining the
/// ground. Also counts lift-offs and time in the air.
#[derive(Clone, Debug, Default)]
pub struct EventTracker {
    started: bool,
    in_contact: [bool; 4],
    torque_limited: u16,
    /// Lift-offs per wheel.
    pub liftoffs: [u32; 4],
    /// Time each wheel spent off the ground, s.
    pub airborne_s: [f64; 4],
    /// The current and the longest single time off the ground, per wheel, s.
    pub episode_s: [(f64, f64); 4],
    /// Saturation episodes.
    pub saturations: u32,
    /// The scheduled events' descriptions (`SimConfig::event`), logged when they start and end.
    pub scheduled: Vec<String>,
    active_events: u64,
    /// The supervisor's states as they changed: (time s, state, fault reason).
    pub supervisor: Vec<SupervisorChange>,
    /// The largest force of the ground on the body and the links, N.
    pub peak_body_ground_force_n: f64,
    /// Time the body or a link (not a wheel) was on the ground while the legs drove the body
    /// ([`driving`]), s.
    pub ground_touch_s: f64,
    /// The stand height, as a share of the set one, below which the body counts as sunk (the
    /// health check's `min_stand_fraction`; 0 watches nothing).
    pub min_stand_fraction: f64,
    /// The longest stretch the body was sunk below `min_stand_fraction` while driving (no
    /// supervisor, or one driving), s, and the lowest share seen then.
    pub sunk_longest_s: f64,
    /// See `sunk_longest_s` (none: never watched while driving).
    pub lowest_stand_fraction: Option<f64>,
    /// The wheels' radius, m (a set point's world height less it is a stand height).
    pub wheel_radius_m: f64,
    sunk_since: Option<f64>,
    /// The longest single time a wheel was off the ground while driving, s.
    pub driving_liftoff_s: f64,
    /// Lift-offs of at least [`HOP_S`] while driving, and the distance driven (the centre of
    /// mass's track in the plane), m.
    pub driving_liftoffs: u32,
    /// See `driving_liftoffs`.
    pub driving_m: f64,
    last_xy: Option<(f64, f64)>,
    driving_episode_s: [f64; 4],
    /// Whether each wheel's time off the ground began on the ground (not the start's drop).
    left_the_ground: [bool; 4],
    links_touching: u8,
    body_touching: bool,
}

/// One change of the supervisor's state, for summary.json.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct SupervisorChange {
    /// When, s.
    pub t_s: f64,
    /// The new state.
    pub state: &'static str,
    /// Why, for a fault.
    pub fault: Option<String>,
}

impl EventTracker {
    /// The events since the last sample (`dt_s` since it).
    pub fn update(&mut self, s: &Sample, dt_s: f64) -> Vec<Event> {
        let mut out = Vec::new();
        let contact: Vec<bool> = s.contact_force_n.iter().map(|f| f.z > CONTACT_N).collect();
        let limited = s.command.status.torque_limited;
        if self.started {
            self.track_wheels(s, &contact, dt_s, &mut out);
            self.track_saturation(s.t_s, limited, &mut out);
        }
        self.track_scheduled(s, &mut out);
        self.track_supervisor(s, &mut out);
        self.track_ground_touches(s, &mut out);
        if self.started && (s.body_ground_force_n > 0.0 || s.links_touching != 0) && driving(s) {
            self.ground_touch_s += dt_s;
        }
        self.track_stand_height(s);
        let driving = driving(s);
        let xy = (s.position_m.x, s.position_m.y);
        if let (true, Some((x, y))) = (self.started && driving, self.last_xy) {
            self.driving_m += (xy.0 - x).hypot(xy.1 - y);
        }
        self.last_xy = Some(xy);
        for (i, c) in contact.iter().enumerate() {
            let was = self.in_contact.get(i).copied().unwrap_or(false);
            let (Some(episode), Some(left)) = (
                self.driving_episode_s.get_mut(i),
                self.left_the_ground.get_mut(i),
            ) else {
                continue;
            };
            if !c && (was || *episode == 0.0) {
                // a time off the ground begins: a lift-off only from the ground
                *left = was;
            }
            if self.started && driving && !c {
                *episode += dt_s;
                if *left {
                    self.driving_liftoff_s = self.driving_liftoff_s.max(*episode);
                }
            } else {
                // a hop: off the ground for a period of the wheel's bounce, not a contact's
                // flicker of a sample or two, and not the start's drop onto it
                if *left && *episode >= HOP_S {
                    self.driving_liftoffs += 1;
                }
                *episode = 0.0;
            }
        }
        self.started = true;
        for (slot, c) in self.in_contact.iter_mut().zip(contact) {
            *slot = c;
        }
        self.torque_limited = limited;
        out
    }

    /// Each wheel's lift-off and touch-down, and its time in the air.
    fn track_wheels(&mut self, s: &Sample, contact: &[bool], dt_s: f64, out: &mut Vec<Event>) {
        for (i, leg) in LegId::ALL.iter().enumerate() {
            let name = leg_name(*leg);
            match (self.in_contact[i], contact[i]) {
                (true, false) => {
                    self.liftoffs[i] += 1;
                    out.push(Event {
                        t_s: s.t_s,
                        level: 3,
                        message: format!(
                            "lift-off: {name} wheel left the ground at x = {:.3} m",
                            s.wheel_centre_m[i].x
                        ),
                    });
                }
                (false, true) => out.push(Event {
                    t_s: s.t_s,
                    level: 2,
                    message: format!(
                        "touch-down: {name} wheel back on the ground after {:.3} s in the air",
                        self.airborne_s[i]
                    ),
                }),
                _ => {}
            }
            if !contact[i] {
                self.airborne_s[i] += dt_s;
                let e = &mut self.episode_s[i];
                e.0 += dt_s;
                e.1 = e.1.max(e.0);
            } else {
                self.episode_s[i].0 = 0.0;
            }
        }
    }

    /// The motors newly at their torque limit (`limited`: this sample's mask).
    fn track_saturation(&mut self, t_s: f64, limited: u16, out: &mut Vec<Event>) {
        let rising = limited & !self.torque_limited;
        if rising != 0 {
            self.saturations += 1;
            let names: Vec<String> = (0..JOINTS)
                .filter(|k| rising & (1 << k) != 0)
                .map(joint_name)
                .collect();
            out.push(Event {
                t_s,
                level: 3,
                message: format!("torque limit reached: {}", names.join(", ")),
            });
        }
    }

    /// The scheduled events that began or ended.
    fn track_scheduled(&mut self, s: &Sample, out: &mut Vec<Event>) {
        let (began, ended) = (
            s.active_events & !self.active_events,
            self.active_events & !s.active_events,
        );
        for (i, what) in self.scheduled.iter().enumerate().take(64) {
            let (b, e) = (began & (1 << i) != 0, ended & (1 << i) != 0);
            if b || e {
                out.push(Event {
                    t_s: s.t_s,
                    level: if b { 3 } else { 2 },
                    message: format!("event {i} {}: {what}", if b { "begins" } else { "ends" }),
                });
            }
        }
        self.active_events = s.active_events;
    }

    /// A change of the supervisor's state.
    fn track_supervisor(&mut self, s: &Sample, out: &mut Vec<Event>) {
        if let Some(r) = s.supervisor {
            let last = self.supervisor.last().map(|c| c.state);
            if last != Some(r.state.name()) {
                let fault = r.fault.map(|f| format!("{f:?}"));
                out.push(Event {
                    t_s: s.t_s,
                    level: if fault.is_some() { 4 } else { 2 },
                    message: match &fault {
                        Some(f) => format!("supervisor: {} ({f})", r.state.name()),
                        None => format!("supervisor: {}", r.state.name()),
                    },
                });
                self.supervisor.push(SupervisorChange {
                    t_s: s.t_s,
                    state: r.state.name(),
                    fault,
                });
            }
        }
    }

    /// The stretches the body is sunk far below its set stand height while driving (standing
    /// up it rises from below).
    fn track_stand_height(&mut self, s: &Sample) {
        let driving = driving(s);
        let sp = &s.setpoint;
        let set = match sp.height_reference {
            wlv_ctrl::HeightReference::Ground => f64::from(sp.height_m),
            wlv_ctrl::HeightReference::World => f64::from(sp.height_m) - self.wheel_radius_m,
        };
        if !driving || set <= 0.0 {
            self.sunk_since = None;
            return;
        }
        let wheels = s.wheel_centre_m.iter().map(|w| w.z).sum::<f64>() / 4.0;
        let fraction = (s.position_m.z - wheels) / set;
        let lowest = self.lowest_stand_fraction.get_or_insert(fraction);
        *lowest = lowest.min(fraction);
        if fraction < self.min_stand_fraction {
            let since = *self.sunk_since.get_or_insert(s.t_s);
            self.sunk_longest_s = self.sunk_longest_s.max(s.t_s - since);
        } else {
            self.sunk_since = None;
        }
    }

    /// The links and the body newly touching the ground, and the largest force on them.
    fn track_ground_touches(&mut self, s: &Sample, out: &mut Vec<Event>) {
        self.peak_body_ground_force_n = self.peak_body_ground_force_n.max(s.body_ground_force_n);
        let links_now = s.links_touching & !self.links_touching;
        for (i, leg) in LegId::ALL.iter().enumerate() {
            for (j, link) in ["thigh", "calf"].into_iter().enumerate() {
                if links_now & (1 << (2 * i + j)) != 0 {
                    out.push(Event {
                        t_s: s.t_s,
                        level: 3,
                        message: format!("{} {link} touches the ground", leg_name(*leg)),
                    });
                }
            }
        }
        self.links_touching = s.links_touching;
        // the body alone: the force beyond what the links take
        let body = s.body_ground_force_n > 0.0 && s.links_touching == 0;
        if body && !self.body_touching {
            out.push(Event {
                t_s: s.t_s,
                level: 3,
                message: format!(
                    "the body touches the ground ({:.0} N)",
                    s.body_ground_force_n
                ),
            });
        }
        self.body_touching = body;
    }
}

/// Whether the legs drive the body: no supervisor, or one driving (standing up, sitting down,
/// passive, damping or a fault may rest the body on the ground).
pub fn driving(s: &Sample) -> bool {
    s.supervisor
        .is_none_or(|r| r.state == wlv_ctrl::SupervisorState::Drive)
}
