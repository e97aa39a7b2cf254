//! The tracker's own quality, by the CLEAR MOT metrics (Bernardin and Stiefelhagen 2008):
//! each frame the confirmed tracks are matched to the road users' true centres, each
//! user's last match kept while still within the threshold, the rest nearest pair first; misses, false tracks and identity switches are counted.
//!
//! # Choices
//! - The truth is every road user whose true centre is within `radius` of the ego's (the
//!   planner's lookahead): perfect perception shows all of them, so its misses are the
//!   tracker's own (confirmation and coasting); a detector's also count what it never saw.
//! - A confirmed track counts only within `radius` too: a false track when no user is within
//!   the threshold of it. Users and tracks up to the threshold beyond `radius` are matched
//!   (so that neither side of a pair straddling the edge counts as an error), not counted.
//! - The threshold is 2 m between centres, nuScenes' tracking threshold.
//! - Matching beyond the kept pairs is greedy, not optimal, as the tracker's association is.

use egolab_geom::Vec2;
use std::collections::BTreeMap;

/// Centres within this distance match, metres.
pub const MATCH_DISTANCE: f64 = 2.0;

/// CLEAR MOT counts, summed over frames (and episodes).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TrackingQuality {
    /// Road users in range, over all frames.
    pub truth: u64,
    /// Of those, matched to a track.
    pub matches: u64,
    /// Confirmed tracks in range, over all frames.
    pub tracks: u64,
    /// Tracks in range matched to no user.
    pub false_tracks: u64,
    /// Users matched to another track than at their last match.
    pub id_switches: u64,
    /// The matched pairs' centre distances, summed, metres.
    pub distance_sum: f64,
}

impl TrackingQuality {
    /// `self` plus `other`.
    pub fn add(&mut self, other: &TrackingQuality) {
        self.truth += other.truth;
        self.matches += other.matches;
        self.tracks += other.tracks;
        self.false_tracks += other.false_tracks;
        self.id_switches += other.id_switches;
        self.distance_sum += other.distance_sum;
    }

    /// MOTA: 1 - (misses + false tracks + identity switches) / users (`None` without users).
    pub fn mota(&self) -> Option<f64> {
        let errors = (self.truth - self.matches) + self.false_tracks + self.id_switches;
        (self.truth > 0).then(|| 1.0 - errors as f64 / self.truth as f64)
    }

    /// MOTP: the matched pairs' mean centre distance, metres.
    pub fn motp(&self) -> Option<f64> {
        (self.matches > 0).then(|| self.distance_sum / self.matches as f64)
    }

    /// The share of confirmed tracks that matched no user.
    pub fn false_track_rate(&self) -> Option<f64> {
        (self.tracks > 0).then(|| self.false_tracks as f64 / self.tracks as f64)
    }
}

/// One frame's truth: the ego's centre and every other user's true centre, by user index.
#[derive(Clone, Debug, PartialEq)]
pub struct TruthFrame {
    /// The ego's centre.
    pub ego: Vec2,
    /// The other users' centres.
    pub users: Vec<(usize, Vec2)>,
}

/// Score one frame: `tracks` (id, centre) the confirmed tracks, `last` each user's track at
/// its last match (updated), `radius` the range that counts.
pub fn score_frame(
    quality: &mut TrackingQuality,
    last: &mut BTreeMap<usize, u64>,
    truth: &TruthFrame,
    tracks: &[(u64, Vec2)],
    radius: f64,
) {
    let near = |p: Vec2, reach: f64| (p - truth.ego).length() <= reach;
    let users: Vec<(usize, Vec2)> =
        truth.users.iter().copied().filter(|&(_, p)| near(p, radius + MATCH_DISTANCE)).collect();
    let candidates: Vec<(u64, Vec2)> =
        tracks.iter().copied().filter(|&(_, p)| near(p, radius + MATCH_DISTANCE)).collect();
    let mut user_track: Vec<Option<usize>> = vec![None; users.len()];
    let mut track_taken = vec![false; candidates.len()];
    // Kept: a user's last track, if it is still within the threshold.
    for (ui, (user, p)) in users.iter().enumerate() {
        let Some(&id) = last.get(user) else { continue };
        if let Some(ti) =
            candidates.iter().position(|&(tid, q)| tid == id && (q - *p).length() <= MATCH_DISTANCE)
        {
            user_track[ui] = Some(ti);
            track_taken[ti] = true;
        }
    }
    let mut pairs: Vec<(f64, usize, usize)> = Vec::new();
    for (ui, (_, p)) in users.iter().enumerate().filter(|&(ui, _)| user_track[ui].is_none()) {
        for (ti, (_, q)) in candidates.iter().enumerate().filter(|&(ti, _)| !track_taken[ti]) {
            let d = (*q - *p).length();
            if d <= MATCH_DISTANCE {
                pairs.push((d, ui, ti));
            }
        }
    }
    pairs.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
    for (_, ui, ti) in pairs {
        if user_track[ui].is_none() && !track_taken[ti] {
            user_track[ui] = Some(ti);
            track_taken[ti] = true;
        }
    }
    for ((user, p), matched) in users.iter().zip(&user_track) {
        let switched = matched.is_some_and(|ti| {
            last.insert(*user, candidates[ti].0).is_some_and(|before| before != candidates[ti].0)
        });
        if !near(*p, radius) {
            continue;
        }
        quality.truth += 1;
        if let Some(ti) = *matched {
            quality.matches += 1;
            quality.distance_sum += (candidates[ti].1 - *p).length();
            quality.id_switches += u64::from(switched);
        }
    }
    for (ti, (_, q)) in candidates.iter().enumerate() {
        if near(*q, radius) {
            quality.tracks += 1;
            quality.false_tracks += u64::from(!track_taken[ti]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_swap_of_tracks_is_one_switch_each_and_a_stray_track_is_false() {
        // Two users 10 m apart, tracks 0 and 1 on them; then the tracks swap and a third
        // track stands 5 m from both. Frame 1: 2 users, 2 matches. Frame 2: 2 users, 2
        // matches, 2 switches, 3 tracks of which 1 false. MOTA = 1 - (0 + 1 + 2) / 4 = 0.25;
        // MOTP = (0.5 * 2 + 0.0 * 2) / 4 = 0.25 m.
        let mut q = TrackingQuality::default();
        let mut last = BTreeMap::new();
        let (a, b) = (Vec2::new(10.0, 0.0), Vec2::new(20.0, 0.0));
        let truth = TruthFrame { ego: Vec2::ZERO, users: vec![(1, a), (2, b)] };
        let off = Vec2::new(0.0, 0.5);
        score_frame(&mut q, &mut last, &truth, &[(0, a + off), (1, b + off)], 60.0);
        score_frame(&mut q, &mut last, &truth, &[(1, a), (0, b), (2, Vec2::new(15.0, 0.0))], 60.0);
        assert_eq!((q.truth, q.matches, q.id_switches, q.tracks, q.false_tracks), (4, 4, 2, 5, 1));
        assert!(
            (q.mota().unwrap() - 0.25).abs() < 1e-12 && (q.motp().unwrap() - 0.25).abs() < 1e-12
        );
        // A user beyond the radius is no one's miss.
        let far = TruthFrame { ego: Vec2::ZERO, users: vec![(3, Vec2::new(70.0, 0.0))] };
        score_frame(&mut q, &mut last, &far, &[], 60.0);
        assert_eq!(q.truth, 4);
    }
}
