//! Generated scenes (issue 19): a scenario file may describe a distribution of urban scenes
//! instead of one, in a `[generate]` table, and every episode is a scene drawn from it by the
//! episode's seed: a road (straight, curved, or straight with a crossing road or a side road
//! and stop lines), lanes both ways with kerb parking, a bike lane and sidewalks, the ego in
//! one of its lanes, its route (straight on, changing lanes, or turning at the junction), and
//! the traffic around it (`scene.rs` builds it).
//!
//! The generated scene is scenario text, read and checked like any scenario: the file's other
//! tables (timing, lidar, labelling, perception, expectations) stay the file's, and only
//! `road`, `ego` and `objects` come from the generator, so a file with `[generate]` must not
//! give them itself. Every distribution's default and its source is in
//! `docs/scenario-format.md`, "Generated scenes".

mod scene;

use crate::error::{FieldProblem, Problem, ScenarioError};
use crate::source::Source;
use schemars::JsonSchema;
use serde::Deserialize;

/// The `[generate]` table: the distributions a scene is drawn from. Ranges are `[min, max]`,
/// drawn uniformly per episode; counts are whole numbers.
#[derive(Clone, Debug, Deserialize, JsonSchema, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Generate {
    /// Relative weights of the road layouts.
    #[serde(default)]
    pub layouts: Layouts,
    /// Lanes in the ego's direction (default [1, 3]).
    #[serde(default = "default_lanes")]
    pub lanes: [u32; 2],
    /// Lanes the other way (default [1, 2]).
    #[serde(default = "default_oncoming_lanes")]
    pub oncoming_lanes: [u32; 2],
    /// Lane width, metres (default [3.2, 3.6]: urban lanes are 3.0 to 3.6 m, AASHTO's "Green
    /// Book"; from 3.2 m a bus and a car with their mirrors fit side by side).
    #[serde(default = "default_lane_width")]
    pub lane_width: [f64; 2],
    /// The curve's radius along the road's centre line, metres (default [80, 300]).
    #[serde(default = "default_curve_radius")]
    pub curve_radius: [f64; 2],
    /// The curve's turn, radians, left or right at random (default [0.3, 0.9]).
    #[serde(default = "default_curve_angle")]
    pub curve_angle: [f64; 2],
    /// The ego's speed, m/s (default [8, 14]: 29 to 50 km/h, urban streets' limits).
    #[serde(default = "default_ego_speed")]
    pub ego_speed: [f64; 2],
    /// How much faster or slower than the ego each other lane drives, m/s (default [-4, 4]).
    #[serde(default = "default_lane_speed_spread")]
    pub lane_speed_spread: [f64; 2],
    /// Moving vehicles per kilometre and lane (default [8, 28]: from free flow to congested,
    /// the span of the Highway Capacity Manual's density levels of service B to E, 11 to 28
    /// passenger cars per km and lane).
    #[serde(default = "default_density")]
    pub density: [f64; 2],
    /// Probability that a kerb has a parking lane (default 0.7).
    #[serde(default = "default_parking")]
    pub parking: f64,
    /// Probability that the ego's side has a 1.5 m bike lane between its outermost lane and
    /// the kerb (default 0.3); without one, parked cars line the outermost lane, and an ego
    /// driving there passes them within a metre.
    #[serde(default = "default_bike_lane")]
    pub bike_lane: f64,
    /// Share of parking stalls taken (default [0.5, 0.95]: on-street occupancy, SFpark's
    /// target band of 60 to 80% and the "full" street above it).
    #[serde(default = "default_occupancy")]
    pub occupancy: [f64; 2],
    /// Probability of a vehicle double-parked (standing in the rightmost lane, a delivery
    /// van) when the ego's side has more than one lane (default 0.15).
    #[serde(default = "default_double_parked")]
    pub double_parked: f64,
    /// Probability of a cut-in into the ego's lane from the next lane, when there is one
    /// (default 0.4).
    #[serde(default = "default_cut_in")]
    pub cut_in: f64,
    /// Without a junction or a cut-in, probability of a slowdown down the ego's lane: the
    /// front vehicle slows, and each behind, the ego among them, a reaction time later
    /// (default 0.5).
    #[serde(default = "default_slowdown")]
    pub slowdown: f64,
    /// The slowdown's speed as a share of the ego's (default [0.2, 0.6]).
    #[serde(default = "default_slowdown_to")]
    pub slowdown_to: [f64; 2],
    /// The delay from one vehicle's slowing to the next one's, seconds (default [0.8, 1.6]:
    /// drivers' brake reaction times, about 1 to 1.5 s in Green's 2000 review "How long does
    /// it take to stop?"); capped so that no gap closes below 1 m.
    #[serde(default = "default_reaction")]
    pub reaction: [f64; 2],
    /// The ego's own lane changes per kilometre it drives (default 0.225: one every 4.44 km,
    /// the 8,667 lane changes over 38,542 km of 16 commuters' naturalistic driving that Lee,
    /// Olsen and Wierwille measured for NHTSA in 2004). A scene gives the ego one, into a lane
    /// beside its own, with probability this rate times the distance it covers in the 20 s of
    /// a default episode, where its side has two or more lanes and there is no junction,
    /// cut-in or slowdown.
    #[serde(default = "default_ego_lane_changes_per_km")]
    pub ego_lane_changes_per_km: f64,
    /// How long the ego's lane change takes, seconds (default [4.3, 8.3]: the same study's
    /// mean of 6.28 s for single lane changes, one standard deviation of 2.0 s either way).
    #[serde(default = "default_ego_lane_change_duration")]
    pub ego_lane_change_duration: [f64; 2],
    /// At a junction, probability that the ego's road has the red light: it and its
    /// oncoming traffic queue at the stop lines while the crossing road drives (default 0.6).
    #[serde(default = "default_red")]
    pub red: f64,
    /// At a junction with the green light, probability that the ego's route turns right
    /// there, from the outermost lane (default 0.3). An assumption: none of the sources at
    /// hand counts how often urban routes turn at a junction; a third of the ways on at a
    /// four-way junction is a right turn. Its followers slow behind it as behind any turning
    /// car, and no cyclist is where it crosses the bike lane when it does (open loop cannot
    /// yield: a right hook would be the script's, not the detector's).
    #[serde(default = "default_turn")]
    pub right_turn: f64,
    /// Likewise, probability that it turns left, from the innermost lane over the oncoming
    /// lanes (default 0.3, the same assumption); the oncoming traffic has a gap where it
    /// crosses. `right_turn` and `left_turn` together are at most 1.
    #[serde(default = "default_turn")]
    pub left_turn: f64,
    /// The radius of the ego's path through a right turn, metres (default [8, 12]: a kerb
    /// radius of 3 to 9 m, 10 to 15 ft being NACTO's Urban Street Design Guide's advice and
    /// older corners larger, plus the lane's centre's distance from the kerb). It drives the
    /// turn at the speed its lateral acceleration limit (`limits.lateral_acceleration`,
    /// 3 m/s^2 by default) allows there: 4.9 to 6 m/s, about 20 km/h.
    #[serde(default = "default_turn_radius")]
    pub turn_radius: [f64; 2],
    /// The radius of its path through a left turn, metres (default [12, 18]: the arc from the
    /// innermost lane to the crossing road's far lane crosses the junction's middle; a
    /// choice, at 3 m/s^2 6 to 7.3 m/s).
    #[serde(default = "default_left_turn_radius")]
    pub left_turn_radius: [f64; 2],
    /// How long the first vehicle of a queue stands, seconds (default [3, 8]).
    #[serde(default = "default_wait")]
    pub wait: [f64; 2],
    /// Crossing vehicles at a junction (default [1, 4]).
    #[serde(default = "default_crossing")]
    pub crossing: [u32; 2],
    /// Pedestrians on each sidewalk (default [0, 3]); at a red light some cross the ego's
    /// road on the crosswalk.
    #[serde(default = "default_pedestrians")]
    pub pedestrians: [u32; 2],
    /// Cyclists in the bike lane, when there is one (default [0, 2]).
    #[serde(default = "default_cyclists")]
    pub cyclists: [u32; 2],
}

/// Relative weights of the road layouts (each default 1).
#[derive(Clone, Copy, Debug, Deserialize, JsonSchema, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Layouts {
    /// A straight road.
    #[serde(default = "one")]
    pub straight: f64,
    /// A road that bends left or right after a straight stretch.
    #[serde(default = "one")]
    pub curve: f64,
    /// A straight road with a crossing road ahead of the ego: stop lines and a crosswalk.
    #[serde(default = "one")]
    pub junction: f64,
    /// A straight road with a side road on the ego's right ahead of it (a T junction): stop
    /// lines and a crosswalk; the side road's traffic turns right onto the ego's road.
    #[serde(default = "one")]
    pub t_junction: f64,
}

impl Default for Layouts {
    fn default() -> Layouts {
        Layouts { straight: 1.0, curve: 1.0, junction: 1.0, t_junction: 1.0 }
    }
}

fn one() -> f64 {
    1.0
}
fn default_lanes() -> [u32; 2] {
    [1, 3]
}
fn default_oncoming_lanes() -> [u32; 2] {
    [1, 2]
}
fn default_lane_width() -> [f64; 2] {
    [3.2, 3.6]
}
fn default_curve_radius() -> [f64; 2] {
    [80.0, 300.0]
}
fn default_curve_angle() -> [f64; 2] {
    [0.3, 0.9]
}
fn default_ego_speed() -> [f64; 2] {
    [8.0, 14.0]
}
fn default_lane_speed_spread() -> [f64; 2] {
    [-4.0, 4.0]
}
fn default_density() -> [f64; 2] {
    [8.0, 28.0]
}
fn default_parking() -> f64 {
    0.7
}
fn default_bike_lane() -> f64 {
    0.3
}
fn default_occupancy() -> [f64; 2] {
    [0.5, 0.95]
}
fn default_double_parked() -> f64 {
    0.15
}
fn default_cut_in() -> f64 {
    0.4
}
fn default_slowdown() -> f64 {
    0.5
}
fn default_slowdown_to() -> [f64; 2] {
    [0.2, 0.6]
}
fn default_reaction() -> [f64; 2] {
    [0.8, 1.6]
}
fn default_ego_lane_changes_per_km() -> f64 {
    0.225
}
fn default_ego_lane_change_duration() -> [f64; 2] {
    [4.3, 8.3]
}
fn default_red() -> f64 {
    0.6
}
fn default_turn() -> f64 {
    0.3
}
fn default_turn_radius() -> [f64; 2] {
    [8.0, 12.0]
}
fn default_left_turn_radius() -> [f64; 2] {
    [12.0, 18.0]
}
fn default_wait() -> [f64; 2] {
    [3.0, 8.0]
}
fn default_crossing() -> [u32; 2] {
    [1, 4]
}
fn default_pedestrians() -> [u32; 2] {
    [0, 3]
}
fn default_cyclists() -> [u32; 2] {
    [0, 2]
}

impl Generate {
    /// What is wrong with the parameters, each at its field (`generate.lanes`, ...).
    fn problems(&self) -> Vec<FieldProblem> {
        let mut out = Vec::new();
        let mut fail = |field: &str, message: String| {
            out.push(FieldProblem::new(format!("generate.{field}"), message));
        };
        let l = self.layouts;
        let weights = [
            ("straight", l.straight),
            ("curve", l.curve),
            ("junction", l.junction),
            ("t_junction", l.t_junction),
        ];
        for (name, w) in weights {
            if !(w >= 0.0 && w.is_finite()) {
                fail(
                    &format!("layouts.{name}"),
                    format!("must be a weight of at least 0, not {w}"),
                );
            }
        }
        if l.straight + l.curve + l.junction + l.t_junction <= 0.0 {
            fail("layouts", "needs a layout of positive weight".to_owned());
        }
        let counts = [
            ("lanes", self.lanes, 1, 4),
            ("oncoming_lanes", self.oncoming_lanes, 0, 3),
            ("crossing", self.crossing, 0, 8),
            ("pedestrians", self.pedestrians, 0, 8),
            ("cyclists", self.cyclists, 0, 6),
        ];
        for (name, [lo, hi], min, max) in counts {
            if lo > hi || lo < min || hi > max {
                fail(
                    name,
                    format!(
                        "must be [min, max] with {min} <= min <= max <= {max}, not [{lo}, {hi}]"
                    ),
                );
            }
        }
        let ranges = [
            ("lane_width", self.lane_width, 3.2, 4.5),
            ("curve_radius", self.curve_radius, 40.0, 2000.0),
            ("curve_angle", self.curve_angle, 0.0, 1.6),
            ("ego_speed", self.ego_speed, 0.5, 25.0),
            ("lane_speed_spread", self.lane_speed_spread, -10.0, 10.0),
            ("density", self.density, 0.0, 60.0),
            ("occupancy", self.occupancy, 0.0, 1.0),
            ("wait", self.wait, 0.0, 30.0),
            ("turn_radius", self.turn_radius, 6.0, 30.0),
            ("left_turn_radius", self.left_turn_radius, 6.0, 40.0),
            ("slowdown_to", self.slowdown_to, 0.0, 1.0),
            ("reaction", self.reaction, 0.0, 5.0),
            ("ego_lane_change_duration", self.ego_lane_change_duration, 3.0, 15.0),
        ];
        for (name, [lo, hi], min, max) in ranges {
            if !(lo <= hi && lo >= min && hi <= max) {
                fail(
                    name,
                    format!(
                        "must be [min, max] with {min} <= min <= max <= {max}, not [{lo}, {hi}]"
                    ),
                );
            }
        }
        let rate = self.ego_lane_changes_per_km;
        if !(0.0..=10.0).contains(&rate) {
            fail(
                "ego_lane_changes_per_km",
                format!("must be a rate in [0, 10] per km, not {rate}"),
            );
        }
        let chances = [
            ("parking", self.parking),
            ("bike_lane", self.bike_lane),
            ("double_parked", self.double_parked),
            ("cut_in", self.cut_in),
            ("slowdown", self.slowdown),
            ("red", self.red),
            ("right_turn", self.right_turn),
            ("left_turn", self.left_turn),
        ];
        for (name, p) in chances {
            if !(0.0..=1.0).contains(&p) {
                fail(name, format!("must be a probability in [0, 1], not {p}"));
            }
        }
        if self.right_turn + self.left_turn > 1.0 {
            fail(
                "left_turn",
                format!(
                    "right_turn + left_turn is a probability, at most 1, not {} + {}",
                    self.right_turn, self.left_turn
                ),
            );
        }
        out
    }
}

/// The file's `[generate]` table, if it has one, read and checked, every problem located in
/// `source`. A file with one must not also give `road` or `objects`, nor an `[ego]` with more
/// than [`EGO_KEPT`].
/// What of `[ego]` a generated file may give: the drawn ego's planner and tracker.
pub const EGO_KEPT: [&str; 2] = ["planner", "tracker"];

pub(crate) fn read(source: &Source) -> Result<Option<Generate>, ScenarioError> {
    #[derive(Deserialize)]
    struct File {
        generate: Option<Generate>,
        road: Option<toml::Value>,
        ego: Option<toml::Value>,
        objects: Option<toml::Value>,
    }
    // A file that is not TOML at all is the scenario reader's to report, as for any file.
    if source.text().parse::<toml::Table>().is_err() {
        return Ok(None);
    }
    let file: File = toml::from_str(source.text()).map_err(|err| {
        let offset = err.span().map_or(0, |span| span.start);
        ScenarioError::Invalid(vec![Problem {
            location: Some(source.location(offset)),
            field: "generate".to_owned(),
            message: err.message().to_owned(),
        }])
    })?;
    let Some(generate) = file.generate else { return Ok(None) };
    let mut problems = generate.problems();
    for (name, given) in [("road", file.road.is_some()), ("objects", file.objects.is_some())] {
        if given {
            problems.push(FieldProblem::new(
                name,
                format!("a file with [generate] draws its {name} per episode; remove `{name}`"),
            ));
        }
    }
    // The ego's vehicle and drive are drawn; how it plans and tracks is the file's to set.
    if let Some(ego) = &file.ego {
        let drawn = ego
            .as_table()
            .into_iter()
            .flat_map(|t| t.keys())
            .filter(|key| !EGO_KEPT.contains(&key.as_str()));
        for key in drawn {
            problems.push(FieldProblem::new(
                format!("ego.{key}"),
                "a file with [generate] draws its ego's vehicle and drive per episode; its [ego] \
                 may give only `planner` and `tracker`",
            ));
        }
    }
    if problems.is_empty() {
        Ok(Some(generate))
    } else {
        Err(ScenarioError::Invalid(source.problems_at(problems)))
    }
}

/// The scenario text of episode `episode` at `seed`: the file's own tables with the generated
/// road, ego and objects in place of `[generate]`.
pub(crate) fn scene_source(
    source: &Source,
    generate: &Generate,
    seed: u64,
    episode: u64,
) -> Source {
    let mut table: toml::Table =
        source.text().parse().expect("a file whose [generate] was read parses");
    table.remove("generate");
    let scene = scene::scene(generate, seed, episode);
    let text = match table.remove("ego") {
        // The file's `planner` and `tracker` join the drawn ego.
        Some(toml::Value::Table(kept)) => {
            let mut scene: toml::Table = scene.parse().expect("a generated scene parses");
            if let Some(toml::Value::Table(ego)) = scene.get_mut("ego") {
                ego.extend(kept);
            }
            table.extend(scene);
            toml::to_string(&table).expect("a parsed TOML table serialises")
        }
        _ => {
            let mut text = toml::to_string(&table).expect("a parsed TOML table serialises");
            text.push('\n');
            text.push_str(&scene);
            text
        }
    };
    Source::new(
        format!("{} (scene generated for seed {seed}, episode {episode})", source.name()),
        text,
    )
}

#[cfg(test)]
mod tests;
