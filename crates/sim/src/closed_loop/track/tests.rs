use super::*;

fn square(centre: Vec2, half: f64) -> Vec<Vec2> {
    [(1.0, 1.0), (-1.0, 1.0), (-1.0, -1.0), (1.0, -1.0)]
        .iter()
        .map(|&(a, b)| centre + Vec2::new(a * half, b * half))
        .collect()
}

fn car(centre: Vec2) -> Vec<Vec2> {
    [(2.25, 0.9), (-2.25, 0.9), (-2.25, -0.9), (2.25, -0.9)]
        .iter()
        .map(|&(a, b)| centre + Vec2::new(a, b))
        .collect()
}

/// The track whose centre is nearest `p`.
fn nearest(tracker: &MultiTracker, p: Vec2) -> &Track {
    tracker
        .tracks()
        .iter()
        .min_by(|a, b| (a.position() - p).length().total_cmp(&(b.position() - p).length()))
        .unwrap()
}

#[test]
fn a_constant_velocity_target_s_speed_is_within_0_15_m_s_by_the_sixth_frame() {
    // 10 m/s along x, measured exactly at 10 Hz, the default filter. Worked out with an
    // independent 2-state filter (the same equations, written again in Python): after the
    // 2nd, 3rd, 4th, 5th and 6th frames the speed is 6.668, 8.891, 9.526, 9.759 and 9.862 m/s.
    let mut tracker = MultiTracker::new(Config::default());
    let expected = [6.6676, 8.8905, 9.5259, 9.7587, 9.8623];
    for k in 0..6 {
        let t = k as f64 * 0.1;
        tracker.update(t, &[car(Vec2::new(10.0 * t, 0.0))]);
        let track = &tracker.tracks()[0];
        assert_eq!(tracker.tracks().len(), 1);
        if k >= 1 {
            assert!((track.velocity().x - expected[k - 1]).abs() < 1e-3, "{k}: {track:?}");
            assert!(track.velocity().y.abs() < 1e-12);
        }
        // Confirmed at the third frame, 0.2 s after the first.
        assert_eq!(track.is_confirmed(), k >= 2, "{k}");
    }
    // Within 0.5 m/s from the 4th frame, within 0.15 m/s from the 6th (0.5 s after the first).
    assert!((tracker.tracks()[0].velocity().x - 10.0).abs() < 0.15);
}

#[test]
fn opposing_targets_2_m_apart_and_crossing_ones_2_1_m_apart_keep_their_identities() {
    // Two cars at 10 m/s in opposite directions, centres 2 m apart across (their sides 0.2 m
    // apart), meeting at t = 1 s.
    let mut tracker = MultiTracker::new(Config::default());
    let mut ids = None;
    for k in 0..=20 {
        let t = k as f64 * 0.1;
        let (a, b) = (Vec2::new(10.0 * (t - 1.0), 0.0), Vec2::new(-10.0 * (t - 1.0), 2.0));
        tracker.update(t, &[car(a), car(b)]);
        assert_eq!(tracker.tracks().len(), 2, "{t}");
        let now = (nearest(&tracker, a).id, nearest(&tracker, b).id);
        assert_ne!(now.0, now.1);
        assert_eq!(*ids.get_or_insert(now), now, "{t}");
    }
    // Perpendicular: one along x through the origin at t = 1 s, the other along y through it
    // 0.3 s later; closest at t = 1.15 s, sqrt(2 x 1.5^2) = 2.12 m apart.
    let mut tracker = MultiTracker::new(Config::default());
    let mut ids = None;
    for k in 0..=25 {
        let t = k as f64 * 0.1;
        let (a, b) = (Vec2::new(10.0 * (t - 1.0), 0.0), Vec2::new(0.0, 10.0 * (t - 1.3)));
        tracker.update(t, &[square(a, 0.5), square(b, 0.5)]);
        let now = (nearest(&tracker, a).id, nearest(&tracker, b).id);
        assert_ne!(now.0, now.1);
        assert_eq!(*ids.get_or_insert(now), now, "{t}");
        assert_eq!(tracker.tracks().len(), 2, "{t}");
    }
}

#[test]
fn a_target_missed_for_the_coasting_limit_keeps_its_track_and_one_frame_more_loses_it() {
    // Default coast 0.5 s: five frames missed at 10 Hz keep the track, six do not.
    for (missed, kept) in [(5, true), (6, false)] {
        let mut tracker = MultiTracker::new(Config::default());
        let position = |k: usize| Vec2::new(8.0 * k as f64 * 0.1, 3.0);
        for k in 0..10 {
            tracker.update(k as f64 * 0.1, &[car(position(k))]);
        }
        let id = tracker.tracks()[0].id;
        for k in 10..10 + missed {
            tracker.update(k as f64 * 0.1, &[]);
            // Coasting, it is predicted on; 0.6 s after its last shape it is gone.
            let gone = k - 9 > 5;
            assert_eq!(tracker.tracks().is_empty(), gone, "{k}");
            if let Some(track) = tracker.tracks().first() {
                assert!((track.position() - position(k)).length() < 0.2, "{k}");
            }
        }
        let back = 10 + missed;
        tracker.update(back as f64 * 0.1, &[car(position(back))]);
        assert_eq!(tracker.tracks().len(), 1);
        assert_eq!(tracker.tracks()[0].id == id, kept, "{missed} missed");
        assert_eq!(tracker.tracks()[0].is_confirmed(), kept, "{missed} missed");
    }
}

#[test]
fn clutter_never_becomes_a_confirmed_track() {
    // A true car, and each frame a false shape somewhere new (5 m or more from the last and
    // from the car): 50 frames, none confirmed but the car's.
    let mut tracker = MultiTracker::new(Config::default());
    for k in 0..50 {
        let t = k as f64 * 0.1;
        let clutter = Vec2::new(30.0 + 7.0 * (k % 7) as f64, -10.0 + 5.0 * (k % 5) as f64);
        tracker.update(t, &[car(Vec2::new(5.0 * t, 0.0)), square(clutter, 0.4)]);
        let confirmed: Vec<&Track> = tracker.confirmed().collect();
        assert_eq!(confirmed.len(), usize::from(k >= 2), "{k}");
        assert!(confirmed.iter().all(|c| c.position().y.abs() < 0.5), "{k}");
    }
    // The same false shape in every frame for 0.2 s (three frames at 10 Hz) is confirmed: the
    // tracker cannot tell a persistent false positive from an object.
    let mut tracker = MultiTracker::new(Config::default());
    for k in 0..3 {
        tracker.update(k as f64 * 0.1, &[square(Vec2::new(20.0, 0.0), 0.4)]);
        assert_eq!(tracker.confirmed().count(), usize::from(k == 2), "{k}");
    }
    // At 2 Hz the 0.2 s are over at the second frame: confirmation is in time, but never
    // from one frame.
    let mut tracker = MultiTracker::new(Config::default());
    tracker.update(0.0, &[square(Vec2::new(20.0, 0.0), 0.4)]);
    assert_eq!(tracker.confirmed().count(), 0);
    tracker.update(0.5, &[square(Vec2::new(20.0, 0.0), 0.4)]);
    assert_eq!(tracker.confirmed().count(), 1);
}

#[test]
fn the_track_s_shape_moves_to_the_newest_by_the_shape_weight() {
    // A standing 4 x 2 box, then seen as a 6 x 2 box with the same centre: the default
    // weight 0.5 makes it 5 x 2.
    let mut tracker = MultiTracker::new(Config::default());
    let rect = |length: f64| {
        [(1.0, 1.0), (-1.0, 1.0), (-1.0, -1.0), (1.0, -1.0)]
            .iter()
            .map(|&(a, b)| Vec2::new(a * length / 2.0, b))
            .collect::<Vec<_>>()
    };
    tracker.update(0.0, &[rect(4.0)]);
    tracker.update(0.1, &[rect(6.0)]);
    let shape = tracker.tracks()[0].shape();
    let xs = shape.iter().map(|p| p.x).fold(0.0, f64::max);
    let ys = shape.iter().map(|p| p.y).fold(0.0, f64::max);
    assert!((xs - 2.5).abs() < 1e-9 && (ys - 1.0).abs() < 1e-9, "{shape:?}");
}
