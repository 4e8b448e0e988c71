//! The kart's motion: a fixed speed, steering that sets the turn rate through a little inertia,
//! physics at [`PHYSICS_HZ`], steering decisions at [`CONTROL_HZ`]. There are no walls: leaving
//! the road is a fall, after which the kart is put back on the centre line at the nearest
//! point, facing along it.

use crate::track::Track;

/// Physics steps a second.
pub const PHYSICS_HZ: f64 = 30.0;
/// Steering decisions a second (the paper's 5 Hz).
pub const CONTROL_HZ: f64 = 5.0;
/// Physics steps per steering decision.
pub const STEPS_PER_DECISION: usize = (PHYSICS_HZ / CONTROL_HZ) as usize;

/// How the kart moves.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dynamics {
    /// Metres per second, constant.
    pub speed: f64,
    /// Turn rate at full steering, radians per second.
    pub max_turn_rate: f64,
    /// Time constant of the steering's response, seconds.
    pub lag: f64,
}

impl Default for Dynamics {
    fn default() -> Self {
        // 18 m/s with a tightest turn of 8 m radius.
        Dynamics {
            speed: 18.0,
            max_turn_rate: 18.0 / 8.0,
            lag: 0.15,
        }
    }
}

/// Everything that changes while the kart drives.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Kart {
    /// Position, metres.
    pub x: f64,
    /// Position, metres.
    pub y: f64,
    /// Heading, radians from the x axis.
    pub heading: f64,
    /// Turn rate, radians a second.
    pub turn_rate: f64,
    /// The steering held until the next decision, in [-1, 1].
    pub steering: f64,
    /// Nearest centre-line sample.
    pub sample: usize,
    /// Distance driven along the centre line since the start (falls do not move it back).
    pub progress: f64,
    /// Falls off the track so far.
    pub falls: u32,
    /// Physics steps so far.
    pub steps: u64,
}

/// Samples searched either side of the last nearest one (the kart moves 0.6 m a step).
const SEARCH_WINDOW: usize = 40;

impl Kart {
    /// A kart at the start of `track`, facing along it.
    pub fn at_start(track: &Track) -> Kart {
        let s = track.samples()[0];
        Kart {
            x: s.x,
            y: s.y,
            heading: s.heading,
            turn_rate: 0.0,
            steering: 0.0,
            sample: 0,
            progress: 0.0,
            falls: 0,
            steps: 0,
        }
    }

    /// A kart at sample `k` of `track`, `lateral` metres left of the centre line, its heading
    /// `heading_error` radians off the track's (progress counts from here).
    pub fn at_sample(track: &Track, k: usize, lateral: f64, heading_error: f64) -> Kart {
        let k = k % track.samples().len();
        let s = track.samples()[k];
        let half = s.width / 2.0;
        let lateral = lateral.clamp(-0.9 * half, 0.9 * half);
        // Left of the direction of travel is +90 degrees.
        let (nx, ny) = (-s.heading.sin(), s.heading.cos());
        Kart {
            x: s.x + lateral * nx,
            y: s.y + lateral * ny,
            heading: s.heading + heading_error,
            sample: k,
            ..Kart::at_start(track)
        }
    }

    /// Completed laps.
    pub fn laps(&self, track: &Track) -> u32 {
        (self.progress / track.length()).floor() as u32
    }

    /// Signed distance from the centre line, positive to the left.
    pub fn offset(&self, track: &Track) -> f64 {
        track.lateral(self.sample, self.x, self.y)
    }

    /// One physics step. Returns whether the kart fell (and was put back).
    pub fn step(&mut self, track: &Track, dynamics: &Dynamics) -> bool {
        let dt = 1.0 / PHYSICS_HZ;
        let target = self.steering.clamp(-1.0, 1.0) * dynamics.max_turn_rate;
        self.turn_rate += (target - self.turn_rate) * (1.0 - (-dt / dynamics.lag).exp());
        self.heading += self.turn_rate * dt;
        self.x += dynamics.speed * self.heading.cos() * dt;
        self.y += dynamics.speed * self.heading.sin() * dt;
        self.steps += 1;
        let previous = self.sample;
        self.sample = track.nearest(self.x, self.y, Some(previous), SEARCH_WINDOW);
        let n = track.samples().len() as i64;
        let moved = (self.sample as i64 - previous as i64 + n / 2).rem_euclid(n) - n / 2;
        self.progress = (self.progress + moved as f64 * track.length() / n as f64).max(0.0);
        let half_width = track.samples()[self.sample].width / 2.0;
        if self.offset(track).abs() > half_width {
            let s = track.samples()[self.sample];
            (self.x, self.y, self.heading, self.turn_rate) = (s.x, s.y, s.heading, 0.0);
            self.falls += 1;
            return true;
        }
        false
    }

    /// Holds `steering` for one decision period ([`STEPS_PER_DECISION`] physics steps).
    pub fn decide(&mut self, track: &Track, dynamics: &Dynamics, steering: f64) -> u32 {
        self.steering = if steering.is_finite() {
            steering.clamp(-1.0, 1.0)
        } else {
            0.0
        };
        (0..STEPS_PER_DECISION)
            .map(|_| u32::from(self.step(track, dynamics)))
            .sum()
    }
}

/// The expert: pure pursuit of the centre line with full state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PurePursuit {
    /// Metres ahead on the centre line to aim at.
    pub look_ahead: f64,
}

impl Default for PurePursuit {
    fn default() -> Self {
        PurePursuit { look_ahead: 10.0 }
    }
}

impl PurePursuit {
    /// Steering in [-1, 1] that turns the kart onto the arc through the look-ahead point.
    pub fn steer(&self, track: &Track, dynamics: &Dynamics, kart: &Kart) -> f64 {
        let target = track.ahead(kart.sample, self.look_ahead);
        let (dx, dy) = (target.x - kart.x, target.y - kart.y);
        let alpha = dy.atan2(dx) - kart.heading;
        let alpha =
            (alpha + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
        let distance = dx.hypot(dy).max(1.0);
        let curvature = 2.0 * alpha.sin() / distance;
        (dynamics.speed * curvature / dynamics.max_turn_rate).clamp(-1.0, 1.0)
    }
}

/// The longest reaction time a [`HumanLike`] driver may have, in decisions (0.8 s at 5 Hz).
pub const MAX_HUMAN_DELAY: usize = 4;

/// A human-like driver: the expert's steering on the kart as it was `delay` decisions ago
/// (reaction time), plus Gaussian noise of standard deviation `noise` (a hand that never holds
/// the wheel the same way twice). It keeps no state of its own: the caller gives it the kart it
/// sees and the noise's standard normal draw, so that the same episode and decision always get
/// the same steering, whoever asks and in whichever order.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HumanLike {
    /// The driver it imitates.
    pub expert: PurePursuit,
    /// Standard deviation of the noise added to each steering command.
    pub noise: f64,
    /// Decisions by which its view lags, at most [`MAX_HUMAN_DELAY`].
    pub delay: usize,
}

impl HumanLike {
    /// The steering for this decision, seeing the kart `seen` (the one `delay` decisions ago)
    /// with the standard normal draw `gauss`.
    pub fn steer(&self, track: &Track, dynamics: &Dynamics, seen: &Kart, gauss: f64) -> f64 {
        (self.expert.steer(track, dynamics, seen) + self.noise * gauss).clamp(-1.0, 1.0)
    }

    /// Drives `laps` laps from the start line, the noise drawn from `seed`: [`drive`] with
    /// this driver, who sees each kart `delay` decisions late.
    pub fn drive(&self, track: &Track, dynamics: &Dynamics, laps: u32, seed: u64) -> Kart {
        let mut rng = imitation::seed::rng(seed, &[]);
        let mut history: std::collections::VecDeque<Kart> = Default::default();
        drive(track, dynamics, laps, |kart| {
            history.push_front(*kart);
            history.truncate(self.delay + 1);
            let seen = history.back().copied().unwrap_or(*kart);
            self.steer(track, dynamics, &seen, imitation::seed::normal(&mut rng))
        })
    }
}

/// Decisions in which `laps` laps at full speed would be driven three times over: where a drive
/// gives up on finishing.
pub fn decision_limit(track: &Track, dynamics: &Dynamics, laps: u32) -> u64 {
    (3.0 * f64::from(laps) * track.length() / dynamics.speed * CONTROL_HZ).ceil() as u64
}

/// Drives `laps` laps with `steer` choosing the steering at every decision; returns the kart.
pub fn drive(
    track: &Track,
    dynamics: &Dynamics,
    laps: u32,
    mut steer: impl FnMut(&Kart) -> f64,
) -> Kart {
    let mut kart = Kart::at_start(track);
    // A lap at full speed takes length / speed seconds; allow three times that before giving up.
    let max_decisions = decision_limit(track, dynamics, laps) + 10;
    let mut decisions = 0;
    while kart.laps(track) < laps && decisions < max_decisions {
        let u = steer(&kart);
        kart.decide(track, dynamics, u);
        decisions += 1;
    }
    kart
}
