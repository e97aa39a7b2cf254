//! The part of a detector's errors that persists per object: a network sees nearly the same
//! points of a car from one frame to the next and is wrong about it in nearly the same way,
//! so real detection errors are correlated over time per object. Each object carries an
//! Ornstein-Uhlenbeck process per error component, advanced exactly over the time since it
//! was last perceived (a gap of several frames decorrelates it as much as those frames would).

use std::collections::BTreeMap;

/// How many error components persist: centre along and across the line of sight, heading,
/// length, width.
pub const COMPONENTS: usize = 5;

/// Each perceived object's persistent errors, by its track key (the road user, which stays
/// the same across frames). Frames must be perceived in time order.
#[derive(Clone, Debug, Default)]
pub struct Tracks {
    processes: BTreeMap<usize, Process>,
}

#[derive(Clone, Copy, Debug)]
struct Process {
    t_s: f64,
    state: [f64; COMPONENTS],
}

impl Tracks {
    /// The unit-variance persistent draws of object `key` at `t_s`: a fresh stationary start
    /// the first time (`fresh` itself), else the process advanced from its last time with
    /// correlation time `tau_s`, `x' = rho x + sqrt(1 - rho^2) fresh`, `rho = exp(-dt /
    /// tau)`, which keeps each component standard normal.
    pub fn advance(
        &mut self,
        key: usize,
        t_s: f64,
        tau_s: f64,
        fresh: [f64; COMPONENTS],
    ) -> [f64; COMPONENTS] {
        let state = match self.processes.get(&key) {
            None => fresh,
            Some(before) => {
                let rho = (-(t_s - before.t_s).max(0.0) / tau_s).exp();
                let innovation = (1.0 - rho * rho).sqrt();
                std::array::from_fn(|k| rho * before.state[k] + innovation * fresh[k])
            }
        };
        self.processes.insert(key, Process { t_s, state });
        state
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use egolab_scenario::draw;

    #[test]
    fn the_process_is_standard_normal_with_lag_one_autocorrelation_exp_minus_dt_over_tau() {
        // dt = 0.1 s, tau = 0.5 s: rho = exp(-0.2) = 0.8187. 20,000 steps of one component:
        // the variance's standard error is about sqrt(2 / n_eff) with n_eff = n (1 - rho^2)
        // / (1 + rho^2) = 2,040, so 0.031; the lag-1 correlation's about 0.01.
        let mut tracks = Tracks::default();
        let mut rng = draw::stream(3, 0, "track-test");
        let xs: Vec<f64> = (0..20_000)
            .map(|k| {
                let fresh = std::array::from_fn(|_| draw::standard_normal(&mut rng));
                tracks.advance(7, k as f64 * 0.1, 0.5, fresh)[0]
            })
            .collect();
        let n = xs.len() as f64;
        let mean = xs.iter().sum::<f64>() / n;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n;
        let lag1 =
            xs.windows(2).map(|w| (w[0] - mean) * (w[1] - mean)).sum::<f64>() / (n - 1.0) / var;
        assert!((var - 1.0).abs() < 0.12, "variance {var}");
        assert!((lag1 - (-0.2f64).exp()).abs() < 0.04, "lag-1 {lag1}");
    }

    #[test]
    fn a_long_gap_forgets_and_objects_do_not_share_a_process() {
        let mut tracks = Tracks::default();
        let first = tracks.advance(1, 0.0, 1.0, [1.0; COMPONENTS]);
        assert_eq!(first, [1.0; COMPONENTS]);
        // Another object starts from its own draw, untouched by object 1's state.
        assert_eq!(tracks.advance(2, 0.1, 1.0, [-2.0; COMPONENTS]), [-2.0; COMPONENTS]);
        // After 100 tau, rho = exp(-100): the state is the fresh draw to 1e-40.
        let later = tracks.advance(1, 100.0, 1.0, [0.5; COMPONENTS]);
        assert!((later[0] - 0.5).abs() < 1e-12, "{later:?}");
    }
}
