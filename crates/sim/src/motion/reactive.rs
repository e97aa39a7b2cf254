//! Reactive traffic's motion (closed loop): a road user that keeps to its script's path and
//! never gets ahead of its script, but may fall behind it.
//!
//! The script (a route's speed plan or a recording) is sampled at every step of the run; its
//! centre's path is those samples' polyline, parametrised by the distance driven along it.
//! Each replan either keeps the script or sets a constant acceleration from the road user's
//! state then; between replans the state follows that acceleration (speed floored at 0), and
//! wherever it would pass the script's own distance it is back on the script.

use super::{Motion, interpolate};
use egolab_geom::Pose2;

/// A road user of reactive traffic.
#[derive(Clone, Debug)]
pub struct Reactive {
    /// The script's pose at each step time (`None` where it is out of the world).
    script: Vec<(f64, Option<Pose2>)>,
    /// The distance the script's centre has driven by each step, metres.
    arc: Vec<f64>,
    dt: f64,
    /// The script's top speed, m/s.
    top: f64,
    /// Each replan that left the script, in time order; `None` went back to it.
    pieces: Vec<(f64, Option<Piece>)>,
}

/// A constant acceleration from a state: distance along the script's path and speed.
#[derive(Clone, Copy, Debug)]
struct Piece {
    s: f64,
    v: f64,
    a: f64,
}

impl Piece {
    /// Distance and speed `tau` seconds on, the speed floored at 0.
    fn at(&self, tau: f64) -> (f64, f64) {
        if self.a < 0.0 && self.v + self.a * tau < 0.0 {
            (self.s - self.v * self.v / (2.0 * self.a), 0.0)
        } else {
            (self.s + self.v * tau + self.a * tau * tau / 2.0, self.v + self.a * tau)
        }
    }
}

/// Where a reactive road user is along its script's path.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReactiveState {
    /// The distance its centre has driven along the script's path, metres.
    pub s: f64,
    /// Its speed, m/s.
    pub v: f64,
    /// Whether it is on its script.
    pub on_script: bool,
}

impl Reactive {
    /// `script` sampled every `dt` seconds for `steps` steps.
    pub fn new(script: &Motion, dt: f64, steps: u64) -> Reactive {
        let script: Vec<(f64, Option<Pose2>)> = (0..=steps)
            .map(|k| {
                let t = k as f64 * dt;
                (t, script.pose_at(t))
            })
            .collect();
        let mut arc = Vec::with_capacity(script.len());
        let mut driven = 0.0;
        let mut last: Option<Pose2> = None;
        for (_, pose) in &script {
            if let (Some(a), Some(b)) = (last, pose) {
                driven += (b.position - a.position).length();
            }
            last = pose.or(last);
            arc.push(driven);
        }
        let top = arc.windows(2).map(|w| (w[1] - w[0]) / dt).fold(0.0, f64::max);
        Reactive { script, arc, dt, top, pieces: Vec::new() }
    }

    /// The script's top speed, m/s.
    pub fn top_speed(&self) -> f64 {
        self.top
    }

    /// The step at or before `t`.
    fn step(&self, t: f64) -> usize {
        ((t / self.dt + 1e-9).floor().max(0.0) as usize).min(self.arc.len() - 1)
    }

    /// The script's distance at `t`, metres, and its speed over the step from `t`, m/s.
    pub fn script_state(&self, t: f64) -> (f64, f64) {
        let k = self.step(t);
        let next = (k + 1).min(self.arc.len() - 1);
        let speed = (self.arc[next] - self.arc[k]) / self.dt;
        (self.arc[k] + speed * (t - k as f64 * self.dt), speed)
    }

    /// Its state at `t`.
    pub fn state(&self, t: f64) -> ReactiveState {
        let (script_s, script_v) = self.script_state(t);
        let on = ReactiveState { s: script_s, v: script_v, on_script: true };
        let idx = self.pieces.partition_point(|(at, _)| *at <= t);
        let Some(&(at, Some(piece))) = idx.checked_sub(1).map(|i| &self.pieces[i]) else {
            return on;
        };
        let (s, v) = piece.at(t - at);
        if s >= script_s - 1e-9 { on } else { ReactiveState { s, v, on_script: false } }
    }

    /// From `t` on: `Some(a)` drives at acceleration `a` from its state at `t`, `None` keeps
    /// to its script (from wherever it is: behind it, it stays there until the last
    /// acceleration set brings it back).
    pub fn replan(&mut self, t: f64, accel: Option<f64>) {
        let state = self.state(t);
        self.pieces.retain(|(at, _)| *at < t);
        let piece = match accel {
            Some(a) => Some(Piece { s: state.s, v: state.v, a }),
            None if state.on_script => None,
            // Behind the script, "keep to it" is its speed: it catches up only by accelerating.
            None => Some(Piece { s: state.s, v: state.v, a: 0.0 }),
        };
        self.pieces.push((t, piece));
    }

    /// The pose of its centre at `t` (`None`: out of the world).
    pub fn pose_at(&self, t: f64) -> Option<Pose2> {
        let state = self.state(t);
        if state.on_script {
            let k = self.step(t);
            let p0 = self.script[k];
            return match self.script.get(k + 1) {
                Some(&(t1, Some(p1))) => interpolate(&[(p0.0, p0.1?), (t1, p1)], t),
                _ => p0.1,
            };
        }
        self.at_distance(state.s, t)
    }

    /// The script's path at distance `s`: between the two samples around it, by distance.
    /// `None` past where the script leaves the world once it has.
    fn at_distance(&self, s: f64, t: f64) -> Option<Pose2> {
        let k = self.arc.partition_point(|&a| a < s);
        let last_in = self.script.iter().rposition(|(_, p)| p.is_some())?;
        if k > last_in || (k == last_in && self.script[self.step(t)].1.is_none()) {
            return None;
        }
        let p1 = self.script[k].1?;
        let Some(p0) = k.checked_sub(1).and_then(|i| self.script[i].1) else {
            return Some(p1);
        };
        let span = self.arc[k] - self.arc[k - 1];
        let w = if span > 0.0 { (s - self.arc[k - 1]) / span } else { 1.0 };
        let turn = egolab_geom::wrap_angle(p1.theta - p0.theta);
        Some(Pose2 {
            position: p0.position + (p1.position - p0.position) * w,
            theta: p0.theta + turn * w,
        })
    }

    /// The script's path ahead of distance `s` up to `reach` metres on: each sample's
    /// distance and pose.
    pub fn path_ahead(&self, s: f64, reach: f64) -> impl Iterator<Item = (f64, Pose2)> + '_ {
        let from = self.arc.partition_point(|&a| a < s);
        self.arc[from..]
            .iter()
            .zip(&self.script[from..])
            .take_while(move |(a, _)| **a <= s + reach)
            .filter_map(|(&a, &(_, p))| Some((a, p?)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use egolab_geom::Vec2;

    /// A script at 10 m/s along x from x = 0 for 10 s.
    fn script() -> Reactive {
        let samples = vec![(0.0, Pose2::new(0.0, 0.0, 0.0)), (10.0, Pose2::new(100.0, 0.0, 0.0))];
        Reactive::new(&Motion::Samples(samples), 0.1, 120)
    }

    #[test]
    fn it_keeps_its_script_falls_behind_braking_and_rejoins_no_further_than_the_script() {
        let mut r = script();
        assert!((r.top_speed() - 10.0).abs() < 1e-9);
        assert_eq!(r.pose_at(2.0).unwrap().position, Vec2::new(20.0, 0.0));
        // Braking at 5 m/s^2 from t = 2 s (20 m, 10 m/s): stands at 30 m from t = 4 s on.
        r.replan(2.0, Some(-5.0));
        let at = |r: &Reactive, t: f64| r.pose_at(t).unwrap().position.x;
        assert!((at(&r, 3.0) - 27.5).abs() < 1e-9 && (at(&r, 6.0) - 30.0).abs() < 1e-9);
        assert!(!r.state(6.0).on_script && r.state(6.0).v == 0.0);
        // From t = 6 s at 2 m/s^2 it reaches the script's distance (10 t) when
        // 30 + (t - 6)^2 = 10 t: t - 6 = 5 + sqrt(55) = 12.4 s, past the script's end; so by
        // 10 s (46 m) it is still behind, and never ahead of the script.
        r.replan(6.0, Some(2.0));
        assert!((at(&r, 10.0) - 46.0).abs() < 1e-9, "{}", at(&r, 10.0));
        // Back to the script where it is: it keeps its speed, 8 m/s at 10 s.
        r.replan(10.0, None);
        assert!((r.state(10.5).v - 8.0).abs() < 1e-9);
        // Past the end of its recording the script has left the world, and so does it once
        // it reaches that end (100 m): at 8 m/s from 46 m at 10 s, at 16.75 s.
        assert!(r.pose_at(16.0).is_some() && r.pose_at(17.0).is_none());
    }

    #[test]
    fn accelerating_past_the_script_puts_it_on_the_script() {
        let mut r = script();
        r.replan(1.0, Some(3.0));
        assert!(r.state(2.0).on_script);
        assert_eq!(r.pose_at(2.0).unwrap().position, Vec2::new(20.0, 0.0));
    }
}
