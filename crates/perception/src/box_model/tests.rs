//! Each error component against its closed form, from many seeded draws.

use super::*;
use crate::track::Tracks;
use egolab_scenario::draw::stream;

fn params() -> DetectorParams {
    let mut p = DetectorParams { points_full: 1.0, ..DetectorParams::default() };
    p.score.noise_sd = 0.0;
    p
}

fn object(gt: &Box2, points: &[Vec2]) -> ObjectView<'static> {
    let points: &'static [Vec2] = Box::leak(points.to_vec().into_boxed_slice());
    ObjectView { track: 1, pose: gt.pose(), gt_box: *gt, outline: &[], points, class: None }
}

/// `n` detections of `gt` from the origin, each with fresh draws (no persistence).
fn detect_many(
    gt: &Box2,
    points: usize,
    p: &DetectorParams,
    n: usize,
    seed: u64,
) -> Vec<Option<Detected>> {
    let view = object(gt, &vec![Vec2::ZERO; points]);
    let mut rng = stream(seed, 0, "frame");
    (0..n)
        .map(|k| {
            let frame = Draws::frame_draws(&mut rng);
            let object = ObjectDraws::new(&mut stream(seed, k as u64, "object"));
            noisy_box(&view, Vec2::ZERO, p, &Draws { frame, persistent: [0.0; 5], object })
        })
        .collect()
}

fn sd(xs: &[f64]) -> f64 {
    let mean = xs.iter().sum::<f64>() / xs.len() as f64;
    (xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / xs.len() as f64).sqrt()
}

#[test]
fn without_noise_the_box_is_the_annotation_with_the_base_score() {
    let gt = Box2::new(Vec2::new(10.0, 2.0), 4.5, 1.9, 0.3).unwrap();
    let got = detect_many(&gt, 50, &params(), 1, 1)[0].unwrap();
    assert_eq!(got.scored.bbox, gt);
    assert_eq!(got.scored.score, 0.95);
    assert_eq!(got.kept, (1.0, 1.0));
}

#[test]
fn the_bias_makes_boxes_larger_on_average() {
    let mut p = params();
    (p.bbox.length_bias, p.bbox.length_sd) = (0.2, 0.1);
    let gt = Box2::new(Vec2::new(10.0, 0.0), 4.5, 1.9, 0.0).unwrap();
    let lengths: Vec<f64> =
        detect_many(&gt, 50, &p, 2000, 2).iter().map(|d| d.unwrap().scored.bbox.length()).collect();
    let mean = lengths.iter().sum::<f64>() / 2000.0;
    // 4.5 + 0.2, within 4 standard errors (0.1 / sqrt(2000)).
    assert!((mean - 4.7).abs() < 4.0 * 0.1 / 2000f64.sqrt(), "{mean}");
}

#[test]
fn range_error_lies_along_the_line_of_sight() {
    let mut p = params();
    p.bbox.range_sd = 0.5;
    // The object is straight up the y axis from the sensor: only y moves.
    let gt = Box2::new(Vec2::new(0.0, 20.0), 4.5, 1.9, 0.0).unwrap();
    let got = detect_many(&gt, 50, &p, 1, 3)[0].unwrap().scored.bbox;
    assert!(got.center().x.abs() < 1e-12 && got.center().y != 20.0, "{got:?}");
}

#[test]
fn everything_is_missed_with_miss_probability_one() {
    let mut p = params();
    p.miss.base = 1.0;
    let gt = Box2::new(Vec2::new(5.0, 0.0), 4.5, 1.9, 0.0).unwrap();
    assert!(detect_many(&gt, 50, &p, 1, 4)[0].is_none());
}

#[test]
fn the_cross_range_error_is_angular_and_grows_with_range() {
    // across_sd 0.02 m, angular_sd 0.002 rad, no range growth: the cross-range standard
    // deviation is sqrt(0.02^2 + (r 0.002)^2): 0.0283 m at 10 m, 0.0825 m at 40 m. 4000
    // draws estimate an sd within about 1.1% (1 / sqrt(2 n)); 5% is four times that.
    let mut p = params();
    (p.bbox.across_sd, p.bbox.angular_sd) = (0.02, 0.002);
    for range in [10.0, 40.0] {
        let gt = Box2::new(Vec2::new(range, 0.0), 4.5, 1.9, 0.0).unwrap();
        let ys: Vec<f64> = detect_many(&gt, 50, &p, 4000, 5)
            .iter()
            .map(|d| d.unwrap().scored.bbox.center().y)
            .collect();
        let want = 0.02f64.hypot(range * 0.002);
        assert!((sd(&ys) / want - 1.0).abs() < 0.05, "at {range} m: {} vs {want}", sd(&ys));
    }
}

#[test]
fn an_objects_errors_persist_with_lag_one_autocorrelation_share_times_exp_minus_dt_over_tau() {
    // share 0.6, tau 1 s, frames 0.1 s apart: lag-1 autocorrelation 0.6 exp(-0.1) = 0.543 of
    // the along-range error. 6000 frames: standard error about 0.015.
    let mut p = params();
    p.bbox.range_sd = 0.1;
    (p.track.share, p.track.tau) = (0.6, 1.0);
    let gt = Box2::new(Vec2::new(20.0, 0.0), 4.5, 1.9, 0.0).unwrap();
    let view = object(&gt, &[Vec2::ZERO; 50]);
    let mut tracks = Tracks::default();
    let mut rng = stream(6, 0, "frame");
    let xs: Vec<f64> = (0..6000)
        .map(|k| {
            let frame = Draws::frame_draws(&mut rng);
            let object = ObjectDraws::new(&mut stream(6, k, "object"));
            let persistent = tracks.advance(1, k as f64 * 0.1, p.track.tau, object.track);
            let d = noisy_box(&view, Vec2::ZERO, &p, &Draws { frame, persistent, object });
            d.unwrap().scored.bbox.center().x - 20.0
        })
        .collect();
    let n = xs.len() as f64;
    let mean = xs.iter().sum::<f64>() / n;
    let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n;
    let lag1 = xs.windows(2).map(|w| (w[0] - mean) * (w[1] - mean)).sum::<f64>() / (n - 1.0) / var;
    let want = 0.6 * (-0.1f64).exp();
    assert!((lag1 - want).abs() < 0.05, "lag-1 {lag1} vs {want}");
    // The variance stays range_sd^2 whatever the share.
    assert!((var.sqrt() / 0.1 - 1.0).abs() < 0.08, "sd {}", var.sqrt());
}

#[test]
fn headings_flip_by_pi_at_the_flip_rate_and_have_a_heavy_tail() {
    // flip 0.1; tail 0.05 of sd 0.5 rad over a core of 0.01 rad. Of 5000 detections the
    // flipped share is 0.1 +- 0.0042 (binomial sd); errors beyond 0.1 rad (ten core sds)
    // come from the tail alone: 0.05 x P(|N(0, 0.5)| > 0.1) = 0.05 x 0.8415 = 0.0421 +- 0.0028.
    let mut p = params();
    (p.bbox.heading_sd, p.bbox.heading_tail, p.bbox.heading_tail_sd, p.bbox.flip) =
        (0.01, 0.05, 0.5, 0.1);
    let gt = Box2::new(Vec2::new(15.0, 0.0), 4.5, 1.9, 0.0).unwrap();
    let errors: Vec<f64> =
        detect_many(&gt, 50, &p, 5000, 7).iter().map(|d| d.unwrap().scored.bbox.theta()).collect();
    let flipped = errors.iter().filter(|e| e.cos() < 0.0 && (e.abs() - PI).abs() < 1.0).count();
    assert!((flipped as f64 / 5000.0 - 0.1).abs() < 4.0 * 0.0042, "{flipped}");
    let wrapped = |e: f64| (e - PI * (e / PI).round()).abs();
    let tail = errors.iter().filter(|&&e| wrapped(e) > 0.1).count() as f64 / 5000.0;
    assert!((tail - 0.0421).abs() < 4.0 * 0.0028, "{tail}");
}

#[test]
fn only_near_square_objects_turn_a_quarter() {
    // quarter_turn 0.3: a 1 x 0.9 m object (aspect 1.11 <= 1.25) turns by +-pi/2 in 30% of
    // 4000 detections (sd 0.0072), half each way; a 4.5 x 1.9 m car never does.
    let mut p = params();
    p.bbox.quarter_turn = 0.3;
    let square = Box2::new(Vec2::new(8.0, 3.0), 1.0, 0.9, 0.2).unwrap();
    let turns: Vec<f64> = detect_many(&square, 50, &p, 4000, 8)
        .iter()
        .map(|d| d.unwrap().scored.bbox.theta() - 0.2)
        .collect();
    let left = turns.iter().filter(|t| (*t - FRAC_PI_2).abs() < 1e-9).count() as f64;
    let right = turns.iter().filter(|t| (*t + FRAC_PI_2).abs() < 1e-9).count() as f64;
    assert!(((left + right) / 4000.0 - 0.3).abs() < 4.0 * 0.0072, "{left} {right}");
    assert!((left - right).abs() / (left + right) < 0.1, "{left} {right}");
    let car = Box2::new(Vec2::new(8.0, 3.0), 4.5, 1.9, 0.2).unwrap();
    assert!(
        detect_many(&car, 50, &p, 500, 8).iter().all(|d| d.unwrap().scored.bbox.theta() == 0.2)
    );
}

#[test]
fn truncation_makes_unseen_boxes_too_small_on_the_far_side() {
    // truncation 0.2, no points (seen 0): length 4.5 (1 - 0.2 u) + 0.05 bias is below 4.5
    // iff u > 0.05 / 0.9: a share 1 - 0.0556 = 0.944 of boxes is too short (sd 0.0036 of
    // 4000). The near end (x = 10 - 2.25, facing the sensor at the origin) stays where it is.
    let mut p = params();
    (p.bbox.truncation, p.bbox.length_bias) = (0.2, 0.05);
    let gt = Box2::new(Vec2::new(10.0, 0.0), 4.5, 1.9, 0.0).unwrap();
    let detected = detect_many(&gt, 0, &p, 4000, 9);
    let short = detected.iter().filter(|d| d.unwrap().scored.bbox.length() < 4.5).count();
    assert!((short as f64 / 4000.0 - 0.9444).abs() < 4.0 * 0.0036, "{short}");
    for d in detected.iter().take(50) {
        let d = d.unwrap();
        let b = d.scored.bbox;
        let near_end = b.center().x - 0.5 * (b.length() - 0.05);
        assert!((near_end - 7.75).abs() < 1e-9, "{b:?}");
        assert!((b.length() - 0.05 - 4.5 * d.kept.0).abs() < 1e-9);
    }
    // Fully seen (points_full = 1, one point), nothing is cut.
    assert!(detect_many(&gt, 1, &p, 200, 9).iter().all(|d| d.unwrap().kept == (1.0, 1.0)));
}

#[test]
fn sparsity_misses_half_the_objects_at_points_half() {
    // points_half 10: 10 returns miss with probability 1 / (1 + 1) = 0.5; 40 with
    // 1 / (1 + 16) = 0.0588. 4000 draws each: sd 0.0079 and 0.0037.
    let mut p = params();
    p.miss.points_half = 10.0;
    let gt = Box2::new(Vec2::new(10.0, 0.0), 4.5, 1.9, 0.0).unwrap();
    for (points, want, sd) in [(10, 0.5, 0.0079), (40, 1.0 / 17.0, 0.0037)] {
        let missed = detect_many(&gt, points, &p, 4000, 10).iter().filter(|d| d.is_none()).count();
        assert!((missed as f64 / 4000.0 - want).abs() < 4.0 * sd, "{points}: {missed}");
    }
}

#[test]
fn long_vehicles_split_and_ghosts_appear_beside_at_their_rates() {
    // split 0.2 (a 12 m bus; a 4.5 m car never), ghost 0.1: of 4000 detections, 800 +- 25
    // splits and 400 +- 19 ghosts (binomial sds); a split box covers the rear 40%.
    let mut p = params();
    (p.false_positives.split, p.false_positives.ghost) = (0.2, 0.1);
    let bus = Box2::new(Vec2::new(20.0, 0.0), 12.0, 2.5, 0.0).unwrap();
    let car = Box2::new(Vec2::new(20.0, 0.0), 4.5, 1.9, 0.0).unwrap();
    let (mut splits, mut ghosts, mut car_splits) = (0, 0, 0);
    for k in 0..4000u64 {
        let draws = ObjectDraws::new(&mut stream(11, k, "object"));
        for fp in beside(&object(&bus, &[]), &bus, &p, &draws) {
            if fp.bbox.length() < 12.0 {
                splits += 1;
                let (x, length) = (fp.bbox.center().x, fp.bbox.length());
                assert!((x - 16.4).abs() < 1e-12 && (length - 4.8).abs() < 1e-12, "{fp:?}");
            } else {
                ghosts += 1;
                assert!((fp.bbox.center().y.abs() - 3.0).abs() < 1e-12, "{fp:?}");
            }
        }
        car_splits += beside(&object(&car, &[]), &car, &p, &draws)
            .iter()
            .filter(|fp| fp.bbox.length() < 4.5)
            .count();
    }
    assert!((splits as f64 - 800.0).abs() < 4.0 * 25.3, "{splits}");
    assert!((ghosts as f64 - 400.0).abs() < 4.0 * 19.0, "{ghosts}");
    assert_eq!(car_splits, 0);
}

#[test]
fn scale_multiplies_every_error_rate_but_not_the_biases() {
    // scale 2: range_sd 0.05 becomes 0.1 m (4000 draws: sd within 5%); a miss probability of
    // 0.1 becomes 0.2 (sd 0.0063); the 0.2 m length bias stays 0.2 m.
    let mut p = params();
    (p.scale, p.bbox.range_sd, p.miss.base, p.bbox.length_bias) = (2.0, 0.05, 0.1, 0.2);
    let gt = Box2::new(Vec2::new(12.0, 0.0), 4.5, 1.9, 0.0).unwrap();
    let detected = detect_many(&gt, 50, &p, 4000, 12);
    let missed = detected.iter().filter(|d| d.is_none()).count() as f64 / 4000.0;
    assert!((missed - 0.2).abs() < 4.0 * 0.0063, "{missed}");
    let found: Vec<Box2> = detected.iter().flatten().map(|d| d.scored.bbox).collect();
    let xs: Vec<f64> = found.iter().map(|b| b.center().x).collect();
    assert!((sd(&xs) / 0.1 - 1.0).abs() < 0.05, "{}", sd(&xs));
    assert!(found.iter().all(|b| (b.length() - 4.7).abs() < 1e-12));
}
