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

/// How many lanes the scene's ego side has: `f0`, `f1`, ... (`f0` outermost; a turn's `fK-on`
/// is not one).
fn side_lanes(s: &crate::Scenario) -> usize {
    s.road
        .lanes
        .iter()
        .filter(|l| l.id.starts_with('f') && l.id[1..].parse::<u32>().is_ok())
        .count()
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
        let turns = route.len() == 3 && (route[1] == "turn-r" || route[1] == "turn-l");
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
    // 600 scenes of the defaults: each layout a quarter (a junction, four-way or T, has the
    // crossing lanes, a T junction its side road's turn, a curve an arc), 1 to 3 lanes each a
    // third, a kerb with parking 70% of the time.
    let f = file("", 600);
    let all = scenes(&f, 600);
    let n = all.len();
    let has = |s: &crate::Scenario, id: &str| s.road.lanes.iter().any(|l| l.id == id);
    let arc = |s: &crate::Scenario| {
        s.road.lanes[0].segments.iter().any(|seg| matches!(seg, crate::Segment::Arc(_)))
    };
    let junctions = all.iter().filter(|s| has(s, "x-n")).count();
    let tees = all.iter().filter(|s| has(s, "x-turn")).count();
    let curves = all.iter().filter(|s| arc(s)).count();
    assert!(near_share(junctions, n, 0.5), "{junctions} of {n}");
    assert!(near_share(tees, n, 0.25), "{tees} of {n}");
    assert!(near_share(curves, n, 0.25), "{curves} of {n}");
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

/// Whether the mean of `xs` is within 4 standard errors of `mean`, for draws of standard
/// deviation `sd`.
fn near_mean(xs: &[f64], mean: f64, sd: f64) -> bool {
    let m = xs.iter().sum::<f64>() / xs.len() as f64;
    (m - mean).abs() <= 4.0 * sd / (xs.len() as f64).sqrt()
}

/// Whether `xs` look drawn uniformly from `[lo, hi]`: all inside, the mean near the middle
/// (standard deviation `(hi - lo) / sqrt(12)`).
fn uniform(xs: &[f64], [lo, hi]: [f64; 2]) -> bool {
    xs.iter().all(|x| (lo..=hi).contains(x))
        && near_mean(xs, (lo + hi) / 2.0, (hi - lo) / 12f64.sqrt())
}

/// Whether the counts `xs` look drawn uniformly from `lo..=hi` (variance `((hi - lo + 1)^2 -
/// 1) / 12`), summed over `k` independent draws.
fn uniform_counts(xs: &[f64], [lo, hi]: [f64; 2], k: f64) -> bool {
    let var = ((hi - lo + 1.0).powi(2) - 1.0) / 12.0;
    near_mean(xs, k * (lo + hi) / 2.0, (k * var).sqrt())
}

#[test]
fn every_other_documented_distribution_comes_out() {
    // 900 scenes of the defaults; each share within 4 standard errors of its probability
    // among the scenes it applies to, each range's draws inside it with their mean within 4
    // standard errors of its middle.
    let f = file("", 900);
    let all = scenes(&f, 900);
    let lane = |s: &crate::Scenario, id: &str| s.road.lanes.iter().find(|l| l.id == id).cloned();
    let ego = |s: &crate::Scenario| s.ego.drive().unwrap().clone();
    let ego_lane = |s: &crate::Scenario| ego(s).route[0][1..].parse::<usize>().unwrap();
    let cut_from = |s: &crate::Scenario| {
        s.objects.iter().find_map(|o| match &o.behaviour {
            crate::Behaviour::CutIn(d) => Some(d.route[0].clone()),
            _ => None,
        })
    };
    let junction = |s: &crate::Scenario| lane(s, "x-n").is_some();
    let red = |s: &crate::Scenario| !ego(s).stops.is_empty();
    let objects_on = |s: &crate::Scenario, lanes: &[&str]| {
        s.objects
            .iter()
            .filter(|o| match &o.behaviour {
                crate::Behaviour::Parked(p) => lanes.contains(&p.lane.as_str()),
                b => b.drive().is_some_and(|d| lanes.contains(&d.route[0].as_str())),
            })
            .count() as f64
    };
    let share = |of: &[&crate::Scenario], pick: &dyn Fn(&crate::Scenario) -> bool, p: f64| {
        let k = of.iter().filter(|s| pick(s)).count();
        assert!(near_share(k, of.len(), p), "{k} of {} against {p}", of.len());
    };
    let every: Vec<&crate::Scenario> = all.iter().collect();

    // Lane width [3.2, 3.6] m, ego speed [8, 14] m/s, a bike lane 30%, 1 or 2 oncoming lanes.
    assert!(uniform(&all.iter().map(|s| s.road.lanes[0].width).collect::<Vec<_>>(), [3.2, 3.6]));
    assert!(uniform(&all.iter().map(|s| ego(s).speed).collect::<Vec<_>>(), [8.0, 14.0]));
    share(&every, &|s| lane(s, "bike").is_some(), 0.3);
    share(&every, &|s| lane(s, "o1").is_some(), 0.5);

    // The curve's centre-line radius [80, 300] m (lane f0's radius plus its offset towards
    // the turn) and turn [0.3, 0.9] rad.
    let curves: Vec<(f64, f64)> = all
        .iter()
        .filter_map(|s| {
            let f0 = lane(s, "f0")?;
            f0.segments.iter().find_map(|seg| match seg {
                crate::Segment::Arc(a) => {
                    Some((a.radius + a.angle.signum() * f0.start.y, a.angle.abs()))
                }
                _ => None,
            })
        })
        .collect();
    assert!(uniform(&curves.iter().map(|c| c.0).collect::<Vec<_>>(), [80.0, 300.0]));
    assert!(uniform(&curves.iter().map(|c| c.1).collect::<Vec<_>>(), [0.3, 0.9]));

    // At a junction the red light 60%; at a green one a right turn 30% and, at a four-way
    // one, a left one 30%;
    // at a red one the first of a queue stands `wait`, [3, 8] s (every later one 2 s more).
    let junctions: Vec<&crate::Scenario> = all.iter().filter(|s| junction(s)).collect();
    share(&junctions, &|s| red(s), 0.6);
    let green: Vec<&crate::Scenario> = junctions.iter().copied().filter(|s| !red(s)).collect();
    share(&green, &|s| ego(s).route.get(1).is_some_and(|l| l == "turn-r"), 0.3);
    let four_way: Vec<&crate::Scenario> =
        green.iter().copied().filter(|s| lane(s, "x-turn").is_none()).collect();
    share(&four_way, &|s| ego(s).route.get(1).is_some_and(|l| l == "turn-l"), 0.3);
    let waits: Vec<f64> = junctions
        .iter()
        .filter(|s| red(s))
        .map(|s| {
            let own = ego(s);
            let stops = s.objects.iter().filter_map(|o| o.behaviour.drive()).chain([&own]);
            stops
                .flat_map(|d| d.stops.iter().filter_map(|st| st.wait))
                .fold(f64::INFINITY, f64::min)
        })
        .collect();
    assert!(uniform(&waits, [3.0, 8.0]));
    // At a green light without a left turn (whose arc may clear the line) every crossing
    // vehicle stands at its line: [1, 4] of them.
    let standing: Vec<f64> = green
        .iter()
        .filter(|s| ego(s).route.get(1).is_none_or(|l| l != "turn-l"))
        .map(|s| objects_on(s, &["x-n", "x-s"]))
        .collect();
    assert!(uniform_counts(&standing, [1.0, 4.0], 1.0));

    // Off junctions, with two or more lanes the ego's way: a cut-in 40%; without one, a
    // slowdown 50%, slowing to [0.2, 0.6] of the ego's speed; a van double-parked in f0 15%
    // where the ego is not in f0 and no cut-in comes from it.
    let open: Vec<&crate::Scenario> = all.iter().filter(|s| !junction(s)).collect();
    let multi: Vec<&crate::Scenario> =
        open.iter().copied().filter(|s| side_lanes(s) >= 2).collect();
    share(&multi, &|s| cut_from(s).is_some(), 0.4);
    let calm: Vec<&crate::Scenario> =
        open.iter().copied().filter(|s| cut_from(s).is_none()).collect();
    share(&calm, &|s| !ego(s).speed_changes.is_empty(), 0.5);
    let slow: Vec<f64> = calm
        .iter()
        .filter_map(|s| ego(s).speed_changes.first().map(|c| c.speed / ego(s).speed))
        .collect();
    assert!(uniform(&slow, [0.2, 0.6]));
    let vans: Vec<&crate::Scenario> = multi
        .iter()
        .copied()
        .filter(|s| ego_lane(s) != 0 && cut_from(s).is_none_or(|l| l != "f0"))
        .collect();
    share(&vans, &|s| s.objects.iter().any(|o| o.id.ends_with("double-parked")), 0.15);

    // Off junctions nothing is left out: [0, 3] pedestrians on each sidewalk, [0, 2] cyclists
    // where there is a bike lane.
    let walkers: Vec<f64> = open.iter().map(|s| objects_on(s, &["walk-r", "walk-l"])).collect();
    assert!(uniform_counts(&walkers, [0.0, 3.0], 2.0));
    let riders: Vec<f64> = open
        .iter()
        .filter(|s| lane(s, "bike").is_some())
        .map(|s| objects_on(s, &["bike"]))
        .collect();
    assert!(uniform_counts(&riders, [0.0, 2.0], 1.0));

    // Each other lane of the ego's side drives the ego's speed plus [-4, 4] m/s (never
    // below 3 m/s, which the defaults cannot reach): its first vehicle's speed.
    let spread: Vec<f64> = open
        .iter()
        .flat_map(|s| {
            let (v, own) = (ego(s).speed, ego(s).route[0].clone());
            (0..side_lanes(s)).map(|i| format!("f{i}")).filter(move |l| *l != own).filter_map(
                move |l| {
                    s.objects.iter().find_map(|o| match &o.behaviour {
                        crate::Behaviour::Follow(d) if d.route[0] == l => Some(d.speed - v),
                        _ => None,
                    })
                },
            )
        })
        .collect();
    assert!(uniform(&spread, [-4.0, 4.0]));

    // The ego's lane carries light bodies only, in the mix's proportions: sedan 0.45, SUV
    // 0.25, van 0.08 and pickup 0.14 of 0.92.
    let bodies: Vec<String> = all
        .iter()
        .flat_map(|s| {
            let own = ego(s).route[0].clone();
            s.objects
                .iter()
                .filter(move |o| o.behaviour.drive().is_some_and(|d| d.route[0] == own))
                .filter(|o| !matches!(o.behaviour, crate::Behaviour::CutIn(_)))
                .map(|o| format!("{:?}", o.vehicle.kind).to_lowercase())
        })
        .collect();
    for (body, w) in [("sedan", 0.45), ("suv", 0.25), ("van", 0.08), ("pickup", 0.14)] {
        let k = bodies.iter().filter(|b| *b == body).count();
        assert!(near_share(k, bodies.len(), w / 0.92), "{body}: {k} of {}", bodies.len());
    }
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
        "layouts = { straight = 1, curve = 0, junction = 0, t_junction = 0 }\nparking = 1.0\noccupancy = [0.8, 0.8]\ndouble_parked = 0.0",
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
        "layouts = { straight = 1, curve = 0, junction = 0, t_junction = 0 }\nlanes = [2, 2]\ncut_in = 0.0\nslowdown = 0.0\ndouble_parked = 0.0\nego_speed = [10, 10]\nego_lane_changes_per_km = 2.5",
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
        "layouts = { straight = 1, curve = 0, junction = 0, t_junction = 0 }\nlanes = [2, 2]\ncut_in = 0.0\nslowdown = 0.0\ndouble_parked = 0.0\nego_speed = [10, 10]",
        400,
    );
    let changes =
        scenes(&f, 400).iter().filter(|s| !s.ego.drive().unwrap().lane_changes.is_empty()).count();
    assert!(near_share(changes, 400, 0.045), "{changes} of 400");
}

#[test]
fn the_ego_turns_at_the_rates_asked_for_at_the_speed_its_limit_allows() {
    // Junctions only, always green, a right turn asked for 40% of the time and a left one
    // 40%: 500 scenes, each share within 4 standard errors (0.088) of 0.4. A right turn goes
    // from the outermost lane f0 onto the arc turn-r (a quarter turn right, radius in the
    // default [8, 12] m) and south; a left one from the innermost lane onto turn-l (a quarter
    // left, [12, 18] m) and north. The turn's speed is sqrt(3 m/s^2 x radius) (4.9 to 7.3
    // m/s); the ego is down to it before the arc and holds it until past it: braking from 14
    // to 7.3 m/s takes at least 2 sqrt(6.7 / 2.5) = 3.3 s, so it slows at least 3 s before it
    // speeds up again.
    let f = file(
        "layouts = { straight = 0, curve = 0, junction = 1, t_junction = 0 }\nred = 0.0\nright_turn = 0.4\nleft_turn = 0.4",
        500,
    );
    let all = scenes(&f, 500);
    let (mut rights, mut lefts) = (0, 0);
    for (e, s) in all.iter().enumerate() {
        let drive = s.ego.drive().unwrap();
        if drive.route.len() == 1 {
            continue;
        }
        let innermost = side_lanes(s) - 1;
        let left = drive.route[1] == "turn-l";
        let (lane, arc, exit, radii, angle) = if left {
            (format!("f{innermost}"), "turn-l", "exit-l", 12.0..=18.0, std::f64::consts::FRAC_PI_2)
        } else {
            ("f0".to_owned(), "turn-r", "exit-r", 8.0..=12.0, -std::f64::consts::FRAC_PI_2)
        };
        if left {
            lefts += 1
        } else {
            rights += 1
        }
        assert_eq!(drive.route, [lane.as_str(), arc, exit], "episode {e}");
        let arc_lane = s.road.lanes.iter().find(|l| l.id == arc).unwrap();
        let crate::Segment::Arc(a) = arc_lane.segments[0] else { panic!("episode {e}: no arc") };
        assert!(radii.contains(&a.radius), "episode {e}: {}", a.radius);
        assert!((a.angle - angle).abs() < 1e-12, "episode {e}");
        let [slow, on] = &drive.speed_changes[..] else { panic!("episode {e}: {drive:?}") };
        assert!((slow.speed - (3.0 * a.radius).sqrt().min(drive.speed)).abs() < 1e-9);
        assert!(on.speed == drive.speed && on.at - slow.at >= 3.0, "episode {e}");
        // Its lane's vehicles go straight on, those behind it slowing after it.
        for o in &s.objects {
            if let Some(d) = o.behaviour.drive().filter(|d| d.route[0] == lane) {
                assert_eq!(d.route, [lane.clone(), format!("{lane}-on")], "episode {e}");
                if d.s < drive.s {
                    assert!(d.speed_changes[0].at > slow.at, "episode {e}: {}", o.id);
                }
            }
        }
    }
    assert!(near_share(rights, all.len(), 0.4), "{rights} right of {}", all.len());
    assert!(near_share(lefts, all.len(), 0.4), "{lefts} left of {}", all.len());
}

#[test]
fn a_t_junctions_side_road_turns_right_onto_the_egos_road_before_its_queues_start() {
    // T junctions only, always red for the ego's road: the side road's traffic turns right
    // onto lane f0 along x-in, x-turn (a quarter right, radius [8, 12] m) and x-on, at the
    // turn's speed sqrt(3 m/s^2 x radius) or f0's if slower, then at f0's speed; the side road
    // has no lane north of the ego's road, and no vehicle drives across it. Each is off its
    // arc (its centre a longest body past its end) within 2.5 s of the queues starting: at
    // most `wait` + 2.5 s, `wait` being the ego's road's first standing time.
    let f =
        file("layouts = { straight = 0, curve = 0, junction = 0, t_junction = 1 }\nred = 1.0", 200);
    let mut turners = 0;
    for (e, s) in scenes(&f, 200).iter().enumerate() {
        let lane = |id: &str| s.road.lanes.iter().find(|l| l.id == id).unwrap();
        let crate::Segment::Arc(arc) = lane("x-turn").segments[0] else { panic!("episode {e}") };
        assert!((8.0..=12.0).contains(&arc.radius) && arc.angle < 0.0, "episode {e}");
        assert!(lane("x-s").start.y < 0.0 && lane("x-n").start.y < 0.0, "episode {e}");
        let f0_speed = |lane: &str| {
            s.objects
                .iter()
                .find_map(|o| o.behaviour.drive().filter(|d| d.route[0] == lane).map(|d| d.speed))
        };
        let waits = s
            .ego
            .drive()
            .unwrap()
            .stops
            .iter()
            .filter_map(|st| st.wait)
            .fold(f64::INFINITY, f64::min);
        for o in &s.objects {
            let Some(d) = o.behaviour.drive() else { continue };
            assert!(
                d.route[0] != "x-n" && d.route[0] != "x-s",
                "episode {e}: {} drives across",
                o.id
            );
            if d.route[0] != "x-in" {
                continue;
            }
            turners += 1;
            assert_eq!(d.route, ["x-in", "x-turn", "x-on"], "episode {e}");
            let turn = (3.0 * arc.radius).sqrt();
            let [on] = &d.speed_changes[..] else { panic!("episode {e}: {d:?}") };
            assert!(d.speed <= turn + 1e-9 && on.speed >= d.speed, "episode {e}: {d:?}");
            if let Some(v) = f0_speed("f0") {
                assert!((on.speed - v).abs() < 1e-9, "episode {e}: {} against {v}", on.speed);
            }
            assert!(on.at <= waits + 2.5 + 1e-9, "episode {e}: through at {} after {waits}", on.at);
        }
    }
    assert!(turners > 50, "{turners} side-road turners in 200 scenes");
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
    let e = err("[generate]\nright_turn = 0.6\nleft_turn = 0.5\n");
    assert!(
        e.contains("g.toml:3:") && e.contains("generate.left_turn") && e.contains("at most 1"),
        "{e}"
    );
    let e = err("[generate]\nlane_widht = [3, 3.5]\n");
    assert!(e.contains("lane_widht"), "{e}");
    let e = err("[generate]\n[road]\nlanes = []\n");
    assert!(e.contains("road") && e.contains("remove"), "{e}");
}
