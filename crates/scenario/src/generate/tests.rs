use super::*;
use crate::{ScenarioFile, Source};

/// A file that generates its scenes with `generate` (TOML lines of the table) and the given
/// episodes.
fn file(generate: &str, episodes: u64) -> ScenarioFile {
    let text = format!(
        "name = \"gen\"\nseed = 3\nepisodes = {episodes}\n[timing]\nduration = 10.0\n[generate]\n{generate}\n"
    );
    ScenarioFile::from_source(Source::new("gen.toml", text)).unwrap()
}

fn scenes(file: &ScenarioFile, n: u64) -> Vec<crate::Scenario> {
    (0..n).map(|e| file.resolve(crate::Draw::Episode { seed: 3, episode: e }).unwrap()).collect()
}

#[test]
fn a_thousand_scenes_read_and_check() {
    // Every scene of the defaults reads as a scenario and passes its checks (resolve runs the
    // validator), with its ids unique and its ego on one of the ego's lanes.
    let f = file("", 1000);
    for (e, s) in scenes(&f, 1000).iter().enumerate() {
        let mut ids: Vec<&str> = s.objects.iter().map(|o| o.id.as_str()).collect();
        ids.sort_unstable();
        let len = ids.len();
        ids.dedup();
        assert_eq!(ids.len(), len, "episode {e}: duplicate ids");
        let route = &s.ego.drive().unwrap().route;
        let turns = route == &["f0", "turn-r", "exit-r"];
        assert!(turns || (route.len() == 1 && route[0].starts_with('f')), "episode {e}: {route:?}");
    }
}

#[test]
fn the_same_seed_and_episode_give_the_same_scene() {
    let g = read(&Source::new("g.toml", "[generate]\n")).unwrap().unwrap();
    assert_eq!(scene::scene(&g, 5, 7), scene::scene(&g, 5, 7));
    assert_ne!(scene::scene(&g, 5, 7), scene::scene(&g, 5, 8));
    assert_ne!(scene::scene(&g, 5, 7), scene::scene(&g, 6, 7));
}

/// Whether `p` is within 4 standard errors of the share `k / n`.
fn near_share(k: usize, n: usize, p: f64) -> bool {
    let share = k as f64 / n as f64;
    (share - p).abs() <= 4.0 * (p * (1.0 - p) / n as f64).sqrt()
}

#[test]
fn the_documented_distributions_come_out() {
    // 600 scenes of the defaults: each layout a third (a junction has the crossing lanes, a
    // curve an arc), 1 to 3 lanes each a third, a kerb with parking 70% of the time.
    let f = file("", 600);
    let all = scenes(&f, 600);
    let n = all.len();
    let has = |s: &crate::Scenario, id: &str| s.road.lanes.iter().any(|l| l.id == id);
    let arc = |s: &crate::Scenario| {
        s.road.lanes[0].segments.iter().any(|seg| matches!(seg, crate::Segment::Arc(_)))
    };
    let junctions = all.iter().filter(|s| has(s, "x-n")).count();
    let curves = all.iter().filter(|s| arc(s)).count();
    assert!(near_share(junctions, n, 1.0 / 3.0), "{junctions} of {n}");
    assert!(near_share(curves, n, 1.0 / 3.0), "{curves} of {n}");
    for lanes in 1..=3 {
        let k = all
            .iter()
            .filter(|s| has(s, &format!("f{}", lanes - 1)) && !has(s, &format!("f{lanes}")))
            .count();
        assert!(near_share(k, n, 1.0 / 3.0), "{lanes} lanes: {k} of {n}");
    }
    let kerbs =
        all.iter().map(|s| usize::from(has(s, "park-r")) + usize::from(has(s, "park-l"))).sum();
    assert!(near_share(kerbs, 2 * n, 0.7), "{kerbs} of {}", 2 * n);
}

#[test]
fn spacing_gives_the_density_asked_for() {
    // 20,000 spacings at 20 vehicles per km behind a light body: mean 1000 / 20 = 50 m; a
    // 12.3 m floor plus an exponential of mean 37.7 m has sd 37.7 m, so the sample mean is
    // within 4 x 37.7 / sqrt(20000) = 1.07 m. At 100 per km (below the floor) the floor rules:
    // 12.3 m plus an exponential of mean 1 m.
    let mut d = scene::Draws(crate::draw::stream(1, 0, "spacing"));
    let mean = |d: &mut scene::Draws, density: f64| {
        (0..20_000).map(|_| scene::spacing(d, density, 6.3)).sum::<f64>() / 20_000.0
    };
    let m = mean(&mut d, 20.0);
    assert!((m - 50.0).abs() < 1.07, "{m}");
    let m = mean(&mut d, 100.0);
    assert!((m - 13.3).abs() < 0.03, "{m}");
}

#[test]
fn occupancy_fills_the_stalls_asked_for() {
    // Straight roads, every kerb parked at 80%: a kerb's 41 stalls of 6.7 m over its 270 m
    // hold 0.8 x 41 = 32.8 cars on average (Binomial(41, 0.8): sd 2.56 a kerb, so the mean
    // over 300 scenes within 4 x 2.56 / sqrt(300) = 0.59).
    let f = file(
        "layouts = { straight = 1, curve = 0, junction = 0 }\nparking = 1.0\noccupancy = [0.8, 0.8]\ndouble_parked = 0.0",
        300,
    );
    let all = scenes(&f, 300);
    let parked: usize = all
        .iter()
        .map(|s| {
            s.objects
                .iter()
                .filter(
                    |o| matches!(&o.behaviour, crate::Behaviour::Parked(p) if p.lane == "park-r"),
                )
                .count()
        })
        .sum();
    let per_kerb = parked as f64 / all.len() as f64;
    assert!((per_kerb - 32.8).abs() < 0.59, "{per_kerb}");
}

#[test]
fn the_ego_changes_lanes_at_the_rate_asked_for() {
    // Straight two-lane roads, no cut-in, slowdown or double parking, the ego at 10 m/s: 2.5
    // lane changes per km over the 200 m it drives in 20 s make a lane change in half the
    // scenes (400 of them: within 4 standard errors, 0.1, of 0.5), each into the other lane,
    // 1 to 7 s in, taking 4.3 to 8.3 s.
    let f = file(
        "layouts = { straight = 1, curve = 0, junction = 0 }\nlanes = [2, 2]\ncut_in = 0.0\nslowdown = 0.0\ndouble_parked = 0.0\nego_speed = [10, 10]\nego_lane_changes_per_km = 2.5",
        400,
    );
    let all = scenes(&f, 400);
    let mut changes = 0;
    for (e, s) in all.iter().enumerate() {
        let drive = s.ego.drive().unwrap();
        let Some(change) = drive.lane_changes.first() else { continue };
        changes += 1;
        let other = if drive.route[0] == "f0" { "f1" } else { "f0" };
        assert_eq!(change.to, other, "episode {e}");
        let (at, duration) = (change.at, change.duration);
        assert!((1.0..=7.0).contains(&at) && (4.3..=8.3).contains(&duration), "episode {e}");
    }
    assert!(near_share(changes, all.len(), 0.5), "{changes} of {}", all.len());
    // The default rate gives one in a few per cent of such scenes: 0.225 per km over 200 m.
    let f = file(
        "layouts = { straight = 1, curve = 0, junction = 0 }\nlanes = [2, 2]\ncut_in = 0.0\nslowdown = 0.0\ndouble_parked = 0.0\nego_speed = [10, 10]",
        400,
    );
    let changes =
        scenes(&f, 400).iter().filter(|s| !s.ego.drive().unwrap().lane_changes.is_empty()).count();
    assert!(near_share(changes, 400, 0.045), "{changes} of 400");
}

#[test]
fn the_ego_turns_right_at_the_rate_asked_for_at_the_speed_its_limit_allows() {
    // Junctions only, always green, a right turn asked for half the time: 400 scenes, within
    // 4 standard errors (0.1) of half of them turning, each from the outermost lane f0 onto
    // the arc turn-r (a quarter turn right, radius in the default [8, 12] m) and on south.
    // The turn's speed is sqrt(3 m/s^2 x radius), 4.9 to 6 m/s; the ego is down to it before
    // the arc and holds it until past it: braking from 14 m/s to 4.9 m/s takes 9.1 / 3.5 +
    // 3.5 / 2.5 = 4.0 s, so it brakes at least 4 s before it speeds up again.
    let f = file(
        "layouts = { straight = 0, curve = 0, junction = 1 }\nred = 0.0\nright_turn = 0.5",
        400,
    );
    let all = scenes(&f, 400);
    let mut turns = 0;
    for (e, s) in all.iter().enumerate() {
        let drive = s.ego.drive().unwrap();
        if drive.route.len() == 1 {
            continue;
        }
        turns += 1;
        assert_eq!(drive.route, ["f0", "turn-r", "exit-r"], "episode {e}");
        let arc = s.road.lanes.iter().find(|l| l.id == "turn-r").unwrap();
        let crate::Segment::Arc(arc) = arc.segments[0] else { panic!("episode {e}: no arc") };
        assert!((8.0..=12.0).contains(&arc.radius), "episode {e}: {}", arc.radius);
        assert!((arc.angle + std::f64::consts::FRAC_PI_2).abs() < 1e-12, "episode {e}");
        let [slow, on] = &drive.speed_changes[..] else { panic!("episode {e}: {drive:?}") };
        assert!((slow.speed - (3.0 * arc.radius).sqrt().min(drive.speed)).abs() < 1e-9);
        assert!(on.speed == drive.speed && on.at - slow.at >= 4.0, "episode {e}");
        // Its vehicles behind in f0 go straight on, slowing after it.
        for o in &s.objects {
            if let Some(d) = o.behaviour.drive().filter(|d| d.route[0] == "f0") {
                assert_eq!(d.route, ["f0", "f0-on"], "episode {e}");
                if d.s < drive.s {
                    assert!(d.speed_changes[0].at > slow.at, "episode {e}: {}", o.id);
                }
            }
        }
    }
    assert!(near_share(turns, all.len(), 0.5), "{turns} of {}", all.len());
}

#[test]
fn the_egos_nearest_follower_follows_it_in_closed_loop() {
    // In every scene with a vehicle behind the ego in its lane (its route's first lane: an
    // ego turning right leaves it, and its followers drive on), that nearest one, and no
    // other road user, carries `follows_ego`, a driver's reaction time (the `reaction` range,
    // [0.8, 1.6] s) late.
    let f = file("", 200);
    let mut followed = 0;
    for (e, s) in scenes(&f, 200).iter().enumerate() {
        let ego = s.ego.drive().unwrap();
        let behind = s
            .objects
            .iter()
            .filter(|o| {
                o.behaviour.drive().is_some_and(|d| d.route[0] == ego.route[0] && d.s < ego.s)
            })
            .max_by(|a, b| {
                a.behaviour.drive().unwrap().s.total_cmp(&b.behaviour.drive().unwrap().s)
            });
        let marked: Vec<_> = s.objects.iter().filter(|o| o.follows_ego.is_some()).collect();
        match behind {
            Some(nearest) => {
                assert_eq!(marked.len(), 1, "episode {e}");
                assert_eq!(marked[0].id, nearest.id, "episode {e}");
                let r = marked[0].follows_ego.unwrap().reaction;
                assert!((0.8..=1.6).contains(&r), "episode {e}: {r}");
                followed += 1;
            }
            None => assert!(marked.is_empty(), "episode {e}"),
        }
    }
    assert!(followed > 100, "{followed} of 200 scenes have a follower");
}

#[test]
fn a_bad_parameter_is_located_and_a_given_road_refused() {
    let err = |text: &str| {
        ScenarioFile::from_source(Source::new("g.toml", text)).unwrap_err().to_string()
    };
    let e = err("[generate]\nlanes = [3, 1]\n");
    assert!(e.contains("g.toml:2:") && e.contains("generate.lanes") && e.contains("[3, 1]"), "{e}");
    let e = err("[generate]\nred = 1.5\n");
    assert!(e.contains("generate.red") && e.contains("probability"), "{e}");
    let e = err("[generate]\nlane_widht = [3, 3.5]\n");
    assert!(e.contains("lane_widht"), "{e}");
    let e = err("[generate]\n[road]\nlanes = []\n");
    assert!(e.contains("road") && e.contains("remove"), "{e}");
}
