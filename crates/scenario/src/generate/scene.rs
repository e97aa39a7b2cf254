//! One scene drawn from a [`Generate`]: its road, ego and objects as scenario text.
//!
//! Valid by construction: the road is parallel lanes (and at a junction a crossing road) of
//! one layout, so every route is one lane (or the ego's right turn off it) and every lane
//! change goes to the lane beside; vehicles of one lane drive one speed plan, so none runs
//! into the one ahead, and are placed at least a longest body plus a gap apart; a vehicle that
//! must stop is placed where it can; a cut-in, a double-parked van and a turning ego clear
//! the stretch and the time they need. The tests draw 1,000 scenes and check each reads,
//! plans and runs.

use super::Generate;
use crate::draw;
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;
use std::fmt::Write;

/// Length of the ego's road along its centre line, metres: the ego covers at most 25 m/s x 20 s.
const ROAD_M: f64 = 600.0;
/// Where the ego starts along its lane, metres.
const EGO_S: f64 = 60.0;
/// The world time of a default episode, seconds (10 s of frames and 10 s ahead): what the
/// placements that must stay clear for a whole episode (a cut-in's, the ego's lane change's)
/// are checked over.
const WORLD_S: f64 = 20.0;
/// Traffic the ego's way is placed from this far behind the ego to [`AHEAD_M`] ahead, metres.
const BEHIND_M: f64 = 50.0;
/// See [`BEHIND_M`].
const AHEAD_M: f64 = 170.0;
/// Oncoming traffic is placed up to this far ahead of the ego, metres: it meets the ego
/// within the episode.
const ONCOMING_AHEAD_M: f64 = 350.0;
/// The longest light vehicle body (a pickup: the outline library's mean 5.70 m plus its two
/// standard deviations of 0.30 m, where its draws are truncated), metres.
const LIGHT_MAX_M: f64 = 6.3;
/// The longest heavy one (a bus: 10.5 + 2 x 1.2 m).
const HEAVY_MAX_M: f64 = 12.9;
/// The bumper gap in a standing queue, metres (jam spacing of about 7.5 m a car, less its
/// length).
const QUEUE_GAP_M: f64 = 2.0;
/// A parallel parking stall, metres (22 ft, the interior stall of common municipal codes);
/// parked bodies are at most a van's 6.1 m.
const STALL_M: f64 = 6.7;
/// Widths of the parking lane (kerb to lane line), the bike lane and the sidewalk, metres.
const PARKING_WIDTH_M: f64 = 2.5;
const BIKE_WIDTH_M: f64 = 1.5;
const SIDEWALK_WIDTH_M: f64 = 2.0;
/// Braking that a vehicle placed before a stop line must be able to do, m/s^2 (below the
/// default 3.5 limit, so the plan always has room).
const PLACED_BRAKING: f64 = 2.5;
/// How far the crossing road's lanes reach either side of the ego's road, metres.
const CROSS_REACH_M: f64 = 150.0;
/// Half the crosswalk's width, metres (a 2.5 m crosswalk).
const CROSSWALK_HALF_M: f64 = 1.25;
/// Half the longest pedestrian (the outline library's 0.73 m plus two standard deviations of
/// 0.22 m, rounded up), metres: what a body keeps clear of where pedestrians walk.
const PEDESTRIAN_HALF_M: f64 = 0.6;
/// The longest cyclist (1.70 + 2 x 0.12 m, rounded up), metres.
const CYCLIST_MAX_M: f64 = 2.0;
/// Room a pedestrian needs to come to rest before a line it is placed short of, metres: from
/// 1.6 m/s at the default jerk limit of 2.5 m/s^3 it brakes over about 1.3 m, plus half its
/// body.
const PEDESTRIAN_STOP_M: f64 = 3.0;
/// Moving traffic's body mix (weights), rounded from the vehicle-kilometres on urban roads
/// by class in FHWA's Highway Statistics (table VM-1): light-duty short wheelbase about 70%
/// (sedans and SUVs), long wheelbase about 22% (pickups and vans), trucks about 6%, buses
/// about 1%. Heavy bodies drive only on the outermost lane of each side.
const MIX: [(&str, f64, bool); 6] = [
    ("sedan", 0.45, false),
    ("suv", 0.25, false),
    ("van", 0.08, false),
    ("pickup", 0.14, false),
    ("truck", 0.06, true),
    ("bus", 0.02, true),
];

/// The draws of one scene, from the episode's own stream.
pub(super) struct Draws(pub(super) ChaCha8Rng);

impl Draws {
    fn unit(&mut self) -> f64 {
        draw::unit(&mut self.0)
    }
    fn range(&mut self, [lo, hi]: [f64; 2]) -> f64 {
        (lo + self.unit() * (hi - lo)).min(hi)
    }
    fn count(&mut self, [lo, hi]: [u32; 2]) -> u32 {
        lo + ((self.unit() * f64::from(hi - lo + 1)) as u32).min(hi - lo)
    }
    fn chance(&mut self, p: f64) -> bool {
        self.unit() < p
    }
    /// An exponential draw of mean `mean`.
    fn exponential(&mut self, mean: f64) -> f64 {
        -mean * (1.0 - self.unit()).ln()
    }
    /// A body type from [`MIX`], heavy ones only when `heavy` is allowed.
    fn body(&mut self, heavy: bool) -> (&'static str, bool) {
        let total: f64 = MIX.iter().filter(|m| heavy || !m.2).map(|m| m.1).sum();
        let mut u = self.unit() * total;
        for (name, w, is_heavy) in MIX.iter().filter(|m| heavy || !m.2) {
            if u < *w {
                return (name, *is_heavy);
            }
            u -= w;
        }
        ("sedan", false)
    }
}

/// A piece of the ego's road's centre line.
#[derive(Clone, Copy)]
enum Piece {
    Line(f64),
    /// Radius along the centre line, signed angle (positive: left).
    Arc(f64, f64),
}

/// The road: its centre line, and the lanes' offsets from it.
struct Layout {
    pieces: Vec<Piece>,
    /// A crossing road at this distance along the centre line, with the lane width of the
    /// crossing road's two lanes.
    junction: Option<f64>,
    /// Whether the crossing road is a side road on the ego's right only (a T junction).
    tee: bool,
}

impl Layout {
    /// The radius a lane at `offset` (left positive) has on an arc of centre radius `radius`
    /// turning by `angle`.
    fn radius(radius: f64, angle: f64, offset: f64) -> f64 {
        radius - angle.signum() * offset
    }

    /// The end pose of the lane at `offset` driven forward.
    fn end(&self, offset: f64) -> (f64, f64, f64) {
        let (mut x, mut y, mut h) = (0.0, offset, 0.0f64);
        for piece in &self.pieces {
            match *piece {
                Piece::Line(l) => (x, y) = (x + l * h.cos(), y + l * h.sin()),
                Piece::Arc(radius, angle) => {
                    let (s, r) = (angle.signum(), Layout::radius(radius, angle, offset));
                    let (cx, cy) = (x - s * r * h.sin(), y + s * r * h.cos());
                    h += angle;
                    (x, y) = (cx + s * r * h.sin(), cy - s * r * h.cos());
                }
            }
        }
        (x, y, h)
    }

    /// The length of the lane at `offset`.
    fn length(&self, offset: f64) -> f64 {
        self.pieces
            .iter()
            .map(|p| match *p {
                Piece::Line(l) => l,
                Piece::Arc(radius, angle) => Layout::radius(radius, angle, offset) * angle.abs(),
            })
            .sum()
    }

    /// The `[[road.lanes]]` entry of a lane at `offset`, forward (the ego's way) or back.
    fn lane(&self, id: &str, width: f64, offset: f64, forward: bool) -> String {
        let piece = |p: &Piece, sign: f64| match *p {
            Piece::Line(l) => line_text(l),
            Piece::Arc(radius, angle) => {
                arc_text(Layout::radius(radius, angle, offset), sign * angle)
            }
        };
        let (start, segments): ((f64, f64, f64), Vec<String>) = if forward {
            ((0.0, offset, 0.0), self.pieces.iter().map(|p| piece(p, 1.0)).collect())
        } else {
            let (x, y, h) = self.end(offset);
            ((x, y, h + PI), self.pieces.iter().rev().map(|p| piece(p, -1.0)).collect())
        };
        lane_text(id, start, width, &segments.join(", "), &[])
    }
}

/// A straight segment of `length` metres, as a TOML inline table.
fn line_text(length: f64) -> String {
    format!("{{ line = {length:?} }}")
}

/// An arc segment of `radius` turning by `angle` (positive: left), as a TOML inline table.
fn arc_text(radius: f64, angle: f64) -> String {
    format!("{{ arc = {{ radius = {radius:?}, angle = {angle:?} }} }}")
}

/// A `[[road.lanes]]` entry: its id, start pose `(x, y, heading)`, width, segments (TOML
/// inline tables, comma-separated) and successors.
fn lane_text(
    id: &str,
    (x, y, heading): (f64, f64, f64),
    width: f64,
    segments: &str,
    successors: &[&str],
) -> String {
    let successors = if successors.is_empty() {
        String::new()
    } else {
        format!("successors = {successors:?}\n")
    };
    format!(
        "[[road.lanes]]\nid = \"{id}\"\nstart = {{ x = {x:?}, y = {y:?}, heading = {heading:?} }}\nwidth = {width:?}\nsegments = [{segments}]\n{successors}\n"
    )
}

/// The distance from one moving vehicle to the next of its lane at `density` vehicles per
/// km: a floor of the longest body, a queue gap and 4 m, plus an exponential (free-flowing
/// traffic's headways are close to exponential above a minimum), so that the mean spacing is
/// 1000 / `density` m wherever that is above the floor.
pub(super) fn spacing(d: &mut Draws, density: f64, longest: f64) -> f64 {
    let least = longest + QUEUE_GAP_M + 4.0;
    least + d.exponential((1000.0 / density.max(1.0) - least).max(1.0))
}

/// `, stops = [...]` of a vehicle standing at `stop` (its front) for `wait` seconds.
fn stop_text((stop, wait): (f64, f64)) -> String {
    format!(", stops = [{{ s = {stop:?}, wait = {wait:?} }}]")
}

/// What a red light makes of one lane: `waiting`, (where each starts along the lane, its
/// longest body), queue at `line` nearest first, each front 2 m behind the longest rear the
/// one ahead could have, the first standing `wait` and each later one 2 s more (the
/// saturation headway). Each gets its stop (front, wait), or `None` when it cannot brake there
/// at [`PLACED_BRAKING`] from speed `v` (it is left out, and the queue closes up behind it).
fn queue(waiting: &[(f64, f64)], line: f64, v: f64, wait: f64) -> Vec<Option<(f64, f64)>> {
    let mut order: Vec<usize> = (0..waiting.len()).collect();
    order.sort_by(|a, b| waiting[*b].0.total_cmp(&waiting[*a].0));
    let mut out = vec![None; waiting.len()];
    let (mut slot, mut stop) = (0, line);
    for k in order {
        let (s, longest) = waiting[k];
        if stop - (s + longest / 2.0) >= v * v / (2.0 * PLACED_BRAKING) + 2.0 {
            out[k] = Some((stop, wait + 2.0 * f64::from(slot)));
            slot += 1;
            stop -= longest + QUEUE_GAP_M;
        }
    }
    out
}

/// Writes one lane's movers (behaviour `kind`, speed `v`) to `objects`; with a red `line`
/// those before it queue there ([`queue`]), the ego too when it starts at `ego` on this lane.
/// Returns the ego's stop.
fn write_lane(
    objects: &mut String,
    id: &dyn Fn(String) -> String,
    (lane, route, kind): (&str, &str, &str),
    movers: &[Mover],
    v: f64,
    (line, wait): (Option<f64>, f64),
    ego: Option<f64>,
) -> Option<(f64, f64)> {
    let Some(line) = line else {
        for (k, mv) in movers.iter().enumerate() {
            write_mover(objects, &id(format!("{lane}-{k}")), (route, kind), mv, v, None);
        }
        return None;
    };
    // Who waits: the movers before the line, then the ego.
    let before: Vec<usize> = (0..movers.len()).filter(|&k| movers[k].s < line).collect();
    let mut waiting: Vec<(f64, f64)> =
        before.iter().map(|&k| (movers[k].s, longest(movers[k].heavy))).collect();
    waiting.extend(ego.map(|s| (s, LIGHT_MAX_M)));
    let stops = queue(&waiting, line, v, wait);
    for (k, mv) in movers.iter().enumerate() {
        match before.iter().position(|&b| b == k) {
            Some(w) if stops[w].is_none() => {}
            Some(w) => {
                write_mover(objects, &id(format!("{lane}-{k}")), (route, kind), mv, v, stops[w])
            }
            None => write_mover(objects, &id(format!("{lane}-{k}")), (route, kind), mv, v, None),
        }
    }
    ego.and_then(|_| stops[before.len()])
}

/// One mover's `[[objects]]` entry, on `route` (a TOML array of lane ids).
fn write_mover(
    objects: &mut String,
    id: &str,
    (route, kind): (&str, &str),
    mv: &Mover,
    v: f64,
    stop: Option<(f64, f64)>,
) {
    let stops = stop.map_or(String::new(), stop_text);
    let follows =
        mv.follows.map_or(String::new(), |r| format!("follows_ego = {{ reaction = {r:?} }}\n"));
    let _ = write!(
        objects,
        "[[objects]]\nid = \"{id}\"\nvehicle = {{ type = \"{}\" }}\n{follows}behaviour.{kind} = {{ route = {route}, s = {:?}, speed = {v:?}{stops}{} }}\n\n",
        mv.body, mv.s, mv.more
    );
}

/// The longest body a vehicle can have, metres: [`HEAVY_MAX_M`] or [`LIGHT_MAX_M`].
fn longest(heavy: bool) -> f64 {
    if heavy { HEAVY_MAX_M } else { LIGHT_MAX_M }
}

/// One moving vehicle of a lane, before it is written.
struct Mover {
    s: f64,
    body: &'static str,
    heavy: bool,
    /// More of its drive (`, speed_changes = [...]`), or empty.
    more: String,
    /// In closed loop it follows the ego (`follows_ego`) with this reaction time, seconds.
    follows: Option<f64>,
}

impl Mover {
    /// Half its longest body, metres.
    fn half(&self) -> f64 {
        longest(self.heavy) / 2.0
    }

    /// Whether, at a red light, it is before its `line` or wholly past `beyond` (along its
    /// lane): not between the line and a stretch it must keep off.
    fn clear_past(&self, line: f64, beyond: f64) -> bool {
        self.s < line || self.s - self.half() > beyond
    }
}

/// A slowdown passed down a lane: the ego (at [`EGO_S`]) and each of `movers` before `front`
/// along the lane, front first, slow from `v` to `slow` and back `hold` s later, the first at
/// `start` and each next one `delay` s after the one ahead (a reaction time; the ego is one
/// of them), so every gap shrinks by (`v` - `slow`) x `delay` and comes back. The delay is
/// capped so that no gap closes below 1 m (each bumper gap taken as the centres' distance
/// less the longest light body: the ego's lane carries no heavy one). Sets the movers' speed
/// changes and returns the ego's.
fn pass_down(
    movers: &mut [Mover],
    front: f64,
    (v, slow): (f64, f64),
    (start, hold, delay): (f64, f64, f64),
) -> String {
    let mut order: Vec<Option<usize>> =
        (0..movers.len()).filter(|&k| movers[k].s < front).map(Some).collect();
    order.push(None);
    let at = |who: &Option<usize>| who.map_or(EGO_S, |k| movers[k].s);
    order.sort_by(|a, b| at(b).total_cmp(&at(a)));
    let least_gap =
        order.windows(2).map(|w| at(&w[0]) - at(&w[1]) - LIGHT_MAX_M).fold(f64::INFINITY, f64::min);
    let delay = delay.min((least_gap - 1.0) / (v - slow).max(1e-9)).max(0.0);
    let mut ego = String::new();
    for (rank, who) in order.into_iter().enumerate() {
        let t = start + delay * rank as f64;
        let more = format!(
            ", speed_changes = [{{ at = {t:?}, speed = {slow:?} }}, {{ at = {:?}, speed = {v:?} }}]",
            t + hold
        );
        match who {
            Some(k) => movers[k].more = more,
            None => ego = more,
        }
    }
    ego
}

/// How far before a turn's arc the ego is down to the turn's speed, metres.
const TURN_READY_M: f64 = 6.0;
/// The exit lane's length beyond a right turn, metres: more than the ego covers in an
/// episode.
const EXIT_M: f64 = 400.0;
/// How near a pedestrian may stand to the rear axle's path through a turn, metres: half a
/// car with its mirrors (1.1 m), what its front sweeps outside the path and its rear cuts
/// inside it on an 8 m radius (0.8 m), half a pedestrian (0.6 m) and 0.5 m.
const TURN_CLEAR_M: f64 = 3.0;

/// The ego's turn at the junction: off its lane `lane` (at lateral offset `y`) at `start`
/// along it, a quarter turn of `radius` to the right (onto the crossing road's southbound
/// lane) or the left (over the oncoming lanes onto its northbound one), that lane at `exit_x`.
struct Turn {
    lane: usize,
    left: bool,
    radius: f64,
    start: f64,
    exit_x: f64,
    y: f64,
}

/// How fast a car takes a turn of `radius`: at the default lateral acceleration limit (the
/// generated scenes' vehicles keep the default limits).
fn turn_speed(radius: f64) -> f64 {
    (crate::Limits::default().lateral_acceleration * radius).sqrt()
}

/// How long a longest light body driving `speed` takes from the start of a quarter turn of
/// `radius` until its rear is past the arc's end, seconds.
fn quarter_turn_time(radius: f64, speed: f64) -> f64 {
    (PI / 2.0 * radius + LIGHT_MAX_M) / speed
}

/// Whether a body `half` long either side of its centre, at `x` along the road at t = 0 and
/// moving at `v` (signed), is within the stretch `[lo, hi]` at some time from 2 s before a
/// turner reaches its arc (`at`) to 2 s after it is through (`out`): what a turn that cannot
/// yield must find clear.
fn in_the_way(x: f64, v: f64, half: f64, (at, out): (f64, f64), (lo, hi): (f64, f64)) -> bool {
    let (a, b) = (x + v * (at - 2.0).max(0.0), x + v * (out + 2.0));
    a.min(b) - half <= hi && a.max(b) + half >= lo
}

/// When and how fast the ego drives a turn, its times in seconds.
struct TurnPlan {
    /// The turn's speed, m/s.
    speed: f64,
    /// When it starts to slow.
    brake: f64,
    /// When its centre reaches the arc.
    at: f64,
    /// When its longest body is past the arc's end, and it speeds up again.
    out: f64,
}

impl Turn {
    /// +1 turning left, -1 right.
    fn sign(&self) -> f64 {
        if self.left { 1.0 } else { -1.0 }
    }

    /// `turn-l` or `turn-r`, and `exit-l` or `exit-r`.
    fn names(&self) -> (&'static str, &'static str) {
        if self.left { ("turn-l", "exit-l") } else { ("turn-r", "exit-r") }
    }

    /// The ego's route: its lane, the arc, the exit.
    fn route(&self) -> String {
        let (arc, exit) = self.names();
        format!("[\"f{}\", \"{arc}\", \"{exit}\"]", self.lane)
    }

    /// The lanes of the turn, in place of the ego's lane `fK`: `fK` up to the arc, `fK-on`
    /// straight on from there, the arc and the exit north or south from its end.
    fn lanes(&self, w: f64) -> String {
        let (arc_id, exit_id) = self.names();
        let (lane, on) = (format!("f{}", self.lane), format!("f{}-on", self.lane));
        let arc = arc_text(self.radius, self.sign() * PI / 2.0);
        let start = (self.start, self.y, 0.0);
        let mut out =
            lane_text(&lane, (0.0, self.y, 0.0), w, &line_text(self.start), &[&on, arc_id]);
        out += &lane_text(&on, start, w, &line_text(ROAD_M - self.start), &[]);
        out += &lane_text(arc_id, start, w, &arc, &[exit_id]);
        let exit = (self.exit_x, self.y + self.sign() * self.radius, self.sign() * PI / 2.0);
        out += &lane_text(exit_id, exit, w, &line_text(EXIT_M), &[]);
        out
    }

    /// The ego's plan from [`EGO_S`] at `v`: the turn at the speed its lateral acceleration
    /// limit allows on the arc, reached [`TURN_READY_M`] before it. Ruckig's time-optimal
    /// change of speed between two rests of acceleration takes `dv / a + a / j` (or
    /// `2 sqrt(dv / j)` when it never reaches the braking limit `a`) and is point-symmetric,
    /// so that its mean speed is the two speeds' mean.
    fn plan(&self, v: f64) -> TurnPlan {
        let limits = crate::Limits::default();
        let speed = turn_speed(self.radius).min(v);
        let (dv, a, j) = (v - speed, limits.deceleration, limits.jerk);
        let change = if dv >= a * a / j { dv / a + a / j } else { 2.0 * (dv / j).sqrt() };
        let braking = (v + speed) / 2.0 * change;
        let brake = ((self.start - TURN_READY_M - EGO_S - braking) / v).max(0.0);
        let at = brake + change + TURN_READY_M / speed;
        let out = at + quarter_turn_time(self.radius, speed);
        TurnPlan { speed, brake, at, out }
    }

    /// The least distance from `(x, y)` to the path through the turn: the arc, then the exit
    /// lane's line.
    fn distance(&self, (x, y): (f64, f64)) -> f64 {
        let beyond = self.sign() * (y - (self.y + self.sign() * self.radius)) >= 0.0;
        let exit = if beyond { (x - self.exit_x).abs() } else { f64::INFINITY };
        self.arc_distance((x, y)).min(exit)
    }

    /// The least distance from `(x, y)` to the arc (sampled at 1/128 of its quarter).
    fn arc_distance(&self, (x, y): (f64, f64)) -> f64 {
        let sign = self.sign();
        let (cx, cy) = (self.start, self.y + sign * self.radius);
        (0..=128)
            .map(|k| {
                let phi = PI / 2.0 * f64::from(k) / 128.0;
                let (px, py) = (cx + self.radius * phi.sin(), cy - sign * self.radius * phi.cos());
                (x - px).hypot(y - py)
            })
            .fold(f64::INFINITY, f64::min)
    }
}

/// At a T junction, the side road's right turn onto the ego's outermost lane: `x-in` north up
/// to the arc (at `x`, east of the side road's centre), `x-turn` a quarter right of `radius`,
/// and `x-on` east along lane f0 (at lateral offset `y`).
struct SideTurn {
    x: f64,
    y: f64,
    radius: f64,
}

impl SideTurn {
    /// Its three lanes.
    fn lanes(&self, w: f64) -> String {
        let (arc_y, joins) = (self.y - self.radius, self.joins());
        let approach = line_text(self.arc_s());
        let mut out =
            lane_text("x-in", (self.x, -CROSS_REACH_M, PI / 2.0), w, &approach, &["x-turn"]);
        let arc = arc_text(self.radius, -PI / 2.0);
        out += &lane_text("x-turn", (self.x, arc_y, PI / 2.0), w, &arc, &["x-on"]);
        out += &lane_text("x-on", (joins, self.y, 0.0), w, &line_text(ROAD_M - joins), &[]);
        out
    }

    /// Where along `x-in` its arc starts.
    fn arc_s(&self) -> f64 {
        CROSS_REACH_M + self.y - self.radius
    }

    /// Where it joins lane f0, along the ego's road.
    fn joins(&self) -> f64 {
        self.x + self.radius
    }
}

/// The scene of `episode` at `seed`: `[road]`, `[ego]` and `[[objects]]` as scenario text.
pub(super) fn scene(g: &Generate, seed: u64, episode: u64) -> String {
    let mut d = Draws(draw::stream(seed, episode, "generate"));
    let weights = [g.layouts.straight, g.layouts.curve, g.layouts.junction, g.layouts.t_junction];
    let mut u = d.unit() * weights.iter().sum::<f64>();
    let layout_idx = weights
        .iter()
        .position(|w| {
            let hit = u < *w;
            u -= w;
            hit
        })
        .unwrap_or(weights.iter().rposition(|w| *w > 0.0).unwrap_or(0));
    let n = d.count(g.lanes) as usize;
    let m = d.count(g.oncoming_lanes) as usize;
    let w = d.range(g.lane_width);
    let v_ego = d.range(g.ego_speed);
    let layout = match layout_idx {
        1 => {
            let first = EGO_S + 20.0 + d.unit() * 80.0;
            let (radius, angle) = (d.range(g.curve_radius), d.range(g.curve_angle));
            let angle = if d.chance(0.5) { angle } else { -angle };
            let rest = ROAD_M - first - radius * angle.abs();
            Layout {
                pieces: vec![Piece::Line(first), Piece::Arc(radius, angle), Piece::Line(rest)],
                junction: None,
                tee: false,
            }
        }
        2 | 3 => Layout {
            pieces: vec![Piece::Line(ROAD_M)],
            junction: Some(EGO_S + 90.0 + d.unit() * 60.0),
            tee: layout_idx == 3,
        },
        _ => Layout { pieces: vec![Piece::Line(ROAD_M)], junction: None, tee: false },
    };
    let parking = [d.chance(g.parking), d.chance(g.parking)];
    let bike_lane = d.chance(g.bike_lane);
    let bike_width = if bike_lane { BIKE_WIDTH_M } else { 0.0 };
    let red = layout.junction.is_some() && d.chance(g.red);
    let wait = d.range(g.wait);
    let ego_lane = (d.unit() * n as f64) as usize % n;
    // At a green junction the ego may turn right, from the outermost lane onto the crossing
    // road's southbound lane (west of its centre), or left, from the innermost lane onto the
    // northbound one (east of it).
    let turn = match layout.junction {
        Some(xj) if !red => {
            let u = d.unit();
            let left = u >= g.right_turn;
            let radius = d.range(if left { g.left_turn_radius } else { g.turn_radius });
            let (lane, exit_x) = if left { (n - 1, xj + w / 2.0) } else { (0, xj - w / 2.0) };
            let y = -((n - lane) as f64 - 0.5) * w;
            // A T junction has no road to the left.
            (u < g.right_turn + g.left_turn && !(left && layout.tee)).then_some(Turn {
                lane,
                left,
                radius,
                start: exit_x - radius,
                exit_x,
                y,
            })
        }
        _ => None,
    };
    let ego_lane = turn.as_ref().map_or(ego_lane, |t| t.lane);
    let mut out = String::new();
    let mut objects = String::new();
    let id = |name: String| format!("e{episode}-{name}");

    // The road: the ego's side to the right of the centre line (lane f0 outermost), the
    // oncoming side to the left (o0 nearest the centre), then bike lane, parking and
    // sidewalk outwards on the right, parking and sidewalk on the left.
    let fwd_offset = |i: usize| -((n - i) as f64 - 0.5) * w;
    let back_offset = |j: usize| (j as f64 + 0.5) * w;
    let bike = -(n as f64 * w + BIKE_WIDTH_M / 2.0);
    let right_edge = n as f64 * w + bike_width;
    let park_r = -(right_edge + PARKING_WIDTH_M / 2.0);
    let walk_r =
        -(right_edge + if parking[0] { PARKING_WIDTH_M } else { 0.0 } + SIDEWALK_WIDTH_M / 2.0);
    let left_edge = m as f64 * w;
    let park_l = left_edge + PARKING_WIDTH_M / 2.0;
    let walk_l =
        left_edge + if parking[1] { PARKING_WIDTH_M } else { 0.0 } + SIDEWALK_WIDTH_M / 2.0;
    let outer_r = -walk_r + SIDEWALK_WIDTH_M / 2.0;
    let outer_l = walk_l + SIDEWALK_WIDTH_M / 2.0;
    for i in 0..n {
        match &turn {
            Some(turn) if i == turn.lane => out.push_str(&turn.lanes(w)),
            _ => out.push_str(&layout.lane(&format!("f{i}"), w, fwd_offset(i), true)),
        }
    }
    for j in 0..m {
        out.push_str(&layout.lane(&format!("o{j}"), w, back_offset(j), false));
    }
    if bike_lane {
        out.push_str(&layout.lane("bike", BIKE_WIDTH_M, bike, true));
    }
    if parking[0] {
        out.push_str(&layout.lane("park-r", PARKING_WIDTH_M, park_r, true));
    }
    if parking[1] {
        out.push_str(&layout.lane("park-l", PARKING_WIDTH_M, park_l, false));
    }
    out.push_str(&layout.lane("walk-r", SIDEWALK_WIDTH_M, walk_r, true));
    out.push_str(&layout.lane("walk-l", SIDEWALK_WIDTH_M, walk_l, false));
    // At a junction: the crossing road's two lanes (northbound east of the junction's centre,
    // southbound west of it), its stop lines 3 m outside the ego's road, and a crosswalk over
    // the ego's road between the ego's stop line and the crossing road.
    let cross_half = w;
    let (line_f, line_b) = match layout.junction {
        Some(xj) => (xj - cross_half - 3.0, ROAD_M - (xj + cross_half + 3.0)),
        None => (f64::INFINITY, f64::INFINITY),
    };
    // The crosswalk's centre along the ego's road, 1.5 m past the ego's stop line.
    let crosswalk = line_f + 1.5;
    // Where a body standing or moving past the line at a red light keeps off: the crosswalk,
    // on which pedestrians walk, widened by a pedestrian's half.
    let clear_of_crosswalk = crosswalk + CROSSWALK_HALF_M + PEDESTRIAN_HALF_M;
    // At a T junction the side road's lanes end at the ego's road, and its traffic turns right
    // onto lane f0 (`SideTurn`).
    let side_turn = layout.junction.filter(|_| layout.tee).map(|xj| SideTurn {
        x: xj + w / 2.0,
        y: fwd_offset(0),
        radius: d.range(g.turn_radius),
    });
    if let Some(xj) = layout.junction {
        let (north, south) = match &side_turn {
            Some(side) => {
                out.push_str(&side.lanes(w));
                let reach = line_text(CROSS_REACH_M - outer_r);
                ((-CROSS_REACH_M, reach.clone()), (-outer_r, reach))
            }
            None => {
                let reach = line_text(2.0 * CROSS_REACH_M);
                ((-CROSS_REACH_M, reach.clone()), (CROSS_REACH_M, reach))
            }
        };
        out.push_str(&lane_text("x-n", (xj + w / 2.0, north.0, PI / 2.0), w, &north.1, &[]));
        out.push_str(&lane_text("x-s", (xj - w / 2.0, south.0, -PI / 2.0), w, &south.1, &[]));
        let across = line_text(outer_r + outer_l);
        out.push_str(&lane_text("crosswalk", (crosswalk, -outer_r, PI / 2.0), 2.5, &across, &[]));
    }

    // The ego, and its lane: leads ahead and followers behind, at the ego's speed plan.
    let cut_in = layout.junction.is_none() && n >= 2 && d.chance(g.cut_in);
    let double_parked =
        layout.junction.is_none() && n >= 2 && ego_lane != 0 && d.chance(g.double_parked);
    let density = d.range(g.density);
    let spacing = |d: &mut Draws, longest: f64| spacing(d, density, longest);
    // Lane speeds: the ego's lane drives the ego's speed, the others their own.
    let speeds: Vec<f64> = (0..n)
        .map(
            |i| if i == ego_lane { v_ego } else { (v_ego + d.range(g.lane_speed_spread)).max(3.0) },
        )
        .collect();

    // Each lane of the ego's side, its movers from behind the ego to ahead of it.
    let mut lanes: Vec<Vec<Mover>> = Vec::new();
    for i in 0..n {
        // Heavy bodies on the outermost lane, unless the ego drives it or parked cars line it
        // (a bus's mirrors reach past its lane).
        let heavy = i == 0 && i != ego_lane && (bike_lane || !parking[0]);
        let mut movers = Vec::new();
        let mut s = EGO_S - BEHIND_M + d.unit() * 20.0;
        while s < EGO_S + AHEAD_M {
            let (body, is_heavy) = d.body(heavy);
            movers.push(Mover { s, body, heavy: is_heavy, more: String::new(), follows: None });
            s += spacing(&mut d, longest(is_heavy));
        }
        lanes.push(movers);
    }
    // The ego's own place: no mover within a body and a following gap of it.
    lanes[ego_lane].retain(|m| (m.s - EGO_S).abs() >= 12.0 + LIGHT_MAX_M);
    // At a red light the ego must be able to stop behind the queue ahead of it: keep only as
    // many of its lane's movers between it and the line as leave it room.
    if red {
        let need = EGO_S + LIGHT_MAX_M / 2.0 + v_ego * v_ego / (2.0 * PLACED_BRAKING) + 2.0;
        let room = ((line_f - need) / (LIGHT_MAX_M + QUEUE_GAP_M)).floor().max(0.0) as usize;
        let mut ahead: Vec<f64> =
            lanes[ego_lane].iter().map(|m| m.s).filter(|&s| s > EGO_S && s < line_f).collect();
        ahead.sort_by(|a, b| b.total_cmp(a));
        let keep: Vec<f64> = ahead.into_iter().take(room).collect();
        lanes[ego_lane].retain(|m| !(m.s > EGO_S && m.s < line_f) || keep.contains(&m.s));
        // Past the line, no body on the crosswalk where the pedestrians walk: those beyond it
        // drive away from it.
        for movers in &mut lanes {
            movers.retain(|m| m.clear_past(line_f, clear_of_crosswalk));
        }
    }

    // A cut-in from the lane beside the ego's, ahead of the ego when it starts to move over.
    let mut cut = None;
    if cut_in {
        let from = if ego_lane + 1 < n && (ego_lane == 0 || d.chance(0.5)) {
            ego_lane + 1
        } else {
            ego_lane - 1
        };
        let v_c = v_ego + 0.5 + d.unit() * 2.0;
        let t_c = 1.0 + d.unit() * 3.0;
        let duration = 3.0 + d.unit() * 1.5;
        let gap = 8.0 + d.unit() * 17.0;
        let s_c = EGO_S + gap - (v_c - v_ego) * t_c;
        let v_from = speeds[from];
        // Clear the lane it leaves while it is in it, and the ego's lane ahead of it for the
        // whole episode (it pulls away from the ego at most 2.5 m/s x 20 s).
        lanes[from].retain(|mv| {
            (0..=((t_c + duration) * 4.0) as usize).all(|k| {
                let t = k as f64 / 4.0;
                ((mv.s + v_from * t) - (s_c + v_c * t)).abs()
                    >= LIGHT_MAX_M + HEAVY_MAX_M / 2.0 + 4.0
            })
        });
        lanes[ego_lane].retain(|mv| mv.s < EGO_S || mv.s > s_c + 60.0 + LIGHT_MAX_M);
        cut = Some((from, s_c, v_c, t_c, duration));
    }
    // A double-parked van in lane f0, ahead of the ego: f0's movers only ahead of it.
    let mut van = None;
    if double_parked && cut.is_none_or(|(from, ..)| from != 0) {
        let s_v = EGO_S + 30.0 + d.unit() * 90.0;
        lanes[0].retain(|mv| mv.s > s_v + HEAVY_MAX_M);
        van = Some(s_v);
    }

    // A slowdown down the ego's lane (no junction, no cut-in): the lane's front vehicle slows
    // to `slow` at `start` for `hold` s, and each vehicle behind does the same `delay` later
    // than the one ahead (a reaction time; the ego is one of them), so every gap shrinks by
    // (v_ego - slow) x delay and comes back. The delay is capped so that no gap closes below
    // 1 m (each bumper gap taken as the centres' distance less the longest body).
    let mut ego_more = String::new();
    if layout.junction.is_none() && cut.is_none() && d.chance(g.slowdown) {
        let slow = v_ego * d.range(g.slowdown_to);
        let (start, hold, delay) =
            (1.0 + d.unit() * 7.0, 1.0 + d.unit() * 3.0, d.range(g.reaction));
        ego_more =
            pass_down(&mut lanes[ego_lane], f64::INFINITY, (v_ego, slow), (start, hold, delay));
    }
    // A right turn: the ego slows to the turn's speed to be at it 6 m before the arc, holds it
    // until its longest body is past the arc's end, and its followers slow behind it a
    // reaction time apart (as down a slowdown).
    let turn_window = turn.as_ref().map(|turn| {
        let plan = turn.plan(v_ego);
        ego_more = pass_down(
            &mut lanes[turn.lane],
            EGO_S,
            (v_ego, plan.speed),
            (plan.brake, plan.out - plan.brake, d.range(g.reaction)),
        );
        (plan.at, plan.out)
    });

    // The ego's own lane change (no junction, cut-in or slowdown; not into a lane with a
    // double-parked van): into the lane beside, at 1 to 7 s. The new lane's vehicles that
    // would come within a gap of 4 m of it from then to the episode's end are not there
    // (that lane drives one speed and the ego keeps its own, so the gap changes uniformly and
    // is least at an end of that time, unless they pass, which is refused too).
    let mut ego_change = String::new();
    let p_change = (g.ego_lane_changes_per_km * v_ego * WORLD_S / 1000.0).min(1.0);
    if layout.junction.is_none()
        && cut.is_none()
        && ego_more.is_empty()
        && n >= 2
        && d.chance(p_change)
    {
        let to = if ego_lane + 1 < n && (ego_lane == 0 || d.chance(0.5)) {
            ego_lane + 1
        } else {
            ego_lane - 1
        };
        let at = 1.0 + d.unit() * 6.0;
        let duration = d.range(g.ego_lane_change_duration);
        if !(to == 0 && van.is_some()) {
            let v_to = speeds[to];
            lanes[to].retain(|m| {
                let least = m.half() + LIGHT_MAX_M / 2.0 + 4.0;
                let gap = |t: f64| (m.s + v_to * t) - (EGO_S + v_ego * t);
                let (a, b) = (gap(at), gap(WORLD_S));
                a.signum() == b.signum() && a.abs().min(b.abs()) >= least
            });
            ego_change = format!(
                ", lane_changes = [{{ to = \"f{to}\", at = {at:?}, duration = {duration:?} }}]"
            );
        }
    }

    // The ego's nearest follower in its lane follows it in closed loop (`follows_ego`), a
    // driver's reaction time late, so that an ego braking where the script did not can be
    // run into from behind but is not run over by a driver who never looks (open loop keeps
    // its drive).
    let follower_reaction = d.range(g.reaction);
    if let Some(follower) =
        lanes[ego_lane].iter_mut().filter(|m| m.s < EGO_S).max_by(|a, b| a.s.total_cmp(&b.s))
    {
        follower.follows = Some(follower_reaction);
    }

    // Write the ego's side: at a red light every lane queues at its line.
    let line = red.then_some(line_f);
    let mut ego_stop = None;
    for (i, movers) in lanes.iter().enumerate() {
        let ego = (i == ego_lane).then_some(EGO_S);
        let route = match &turn {
            Some(turn) if i == turn.lane => format!("[\"f{i}\", \"f{i}-on\"]"),
            _ => format!("[\"f{i}\"]"),
        };
        let stop = write_lane(
            &mut objects,
            &id,
            (&format!("f{i}"), &route, "follow"),
            movers,
            speeds[i],
            (line, wait),
            ego,
        );
        ego_stop = ego_stop.or(stop);
    }
    let ego_stops = ego_stop.map_or(String::new(), stop_text);
    let ego_route = turn.as_ref().map_or(format!("[\"f{ego_lane}\"]"), Turn::route);
    let _ = write!(
        out,
        "[ego]\nvehicle = {{ type = \"sedan\" }}\ndrive = {{ route = {ego_route}, s = {EGO_S:?}, speed = {v_ego:?}{ego_stops}{ego_more}{ego_change} }}\n\n"
    );
    if let Some((from, s_c, v_c, t_c, duration)) = cut {
        let (body, _) = d.body(false);
        let _ = write!(
            objects,
            "[[objects]]\nid = \"{}\"\nvehicle = {{ type = \"{body}\" }}\nbehaviour.cut-in = {{ route = [\"f{from}\"], s = {s_c:?}, speed = {v_c:?}, lane_changes = [{{ to = \"f{ego_lane}\", at = {t_c:?}, duration = {duration:?} }}] }}\n\n",
            id("cut-in".into())
        );
    }
    if let Some(s_v) = van {
        let _ = write!(
            objects,
            "[[objects]]\nid = \"{}\"\nvehicle = {{ type = \"van\" }}\nbehaviour.parked = {{ lane = \"f0\", s = {s_v:?}, offset = {:?} }}\n\n",
            id("double-parked".into()),
            -(w / 2.0 - 1.5)
        );
    }

    // The oncoming side: each lane its own speed, queued at its line at a red light.
    for j in 0..m {
        let length = layout.length(back_offset(j));
        let v = d.range(g.ego_speed);
        // Heavy bodies on the outermost lane, unless parked cars line it (a bus's mirrors
        // reach past its lane).
        let heavy = j + 1 == m && !parking[1];
        // Along an oncoming lane, s runs from the far end: the ego's start is near its end.
        let (from, to) = (length - (EGO_S + ONCOMING_AHEAD_M), length - (EGO_S - BEHIND_M));
        let mut s = from.max(0.0) + d.unit() * 20.0;
        let mut movers = Vec::new();
        while s < to {
            let (body, is_heavy) = d.body(heavy);
            movers.push(Mover { s, body, heavy: is_heavy, more: String::new(), follows: None });
            s += spacing(&mut d, longest(is_heavy));
        }
        // An ego turning left crosses this lane: none is in the turn's stretch of it from 2 s
        // before the ego reaches the arc until 2 s after it is through (driving on at its
        // speed: the gap the ego turns through).
        if let (Some(t), Some(window)) = (turn.as_ref().filter(|t| t.left), turn_window) {
            let stretch = (t.start - 5.0, t.exit_x + 5.0);
            movers.retain(|mv| !in_the_way(length - mv.s, -v, mv.half(), window, stretch));
        }
        let line = red.then_some(line_b);
        if red {
            // Past their line, those between it and the crosswalk (on the ego's side of the
            // junction) would drive over it while the pedestrians walk: none is there.
            let crosswalk_s = length - crosswalk;
            movers.retain(|m| {
                m.clear_past(line_b, crosswalk_s + CROSSWALK_HALF_M + PEDESTRIAN_HALF_M)
            });
        }
        write_lane(
            &mut objects,
            &id,
            (&format!("o{j}"), &format!("[\"o{j}\"]"), "oncoming"),
            &movers,
            v,
            (line, wait),
            None,
        );
    }

    // Kerb parking: stalls along the stretch the ego sees, each taken with the occupancy, the
    // car within 0.46 m of the kerb (18 inches: California Vehicle Code 22502) and slightly
    // askew; none within 8 m of the crossing road or the crosswalk, nor beside the van.
    let occupancy = d.range(g.occupancy);
    for (side, (lane, present)) in
        [("park-r", parking[0]), ("park-l", parking[1])].into_iter().enumerate()
    {
        if !present {
            continue;
        }
        let offset_of = |x: f64| if side == 0 { x } else { layout.length(park_l) - x };
        let (lo, hi) = (EGO_S - 30.0, EGO_S + 240.0);
        let mut x = lo;
        let mut k = 0;
        while x < hi {
            let taken = d.chance(occupancy);
            let body = if d.chance(0.6) {
                "sedan"
            } else if d.chance(0.75) {
                "suv"
            } else {
                "van"
            };
            let (offset, heading) =
                (-0.25 + d.unit() * 0.41, 0.02 * draw::standard_normal(&mut d.0));
            let near_junction = layout
                .junction
                .is_some_and(|xj| (x - xj).abs() < cross_half + 3.0 + 2.5 + 8.0 + STALL_M);
            if taken && !near_junction {
                let _ = write!(
                    objects,
                    "[[objects]]\nid = \"{}\"\nvehicle = {{ type = \"{body}\" }}\nbehaviour.parked = {{ lane = \"{lane}\", s = {:?}, offset = {offset:?}, heading = {heading:?} }}\n\n",
                    id(format!("{lane}-{k}")),
                    offset_of(x)
                );
            }
            x += STALL_M;
            k += 1;
        }
    }

    // The crossing road: at a red light for the ego's road its traffic drives through (and
    // pedestrians cross the ego's road on the crosswalk); at a green light it stands at its
    // lines. At a T junction it all comes from the side road, and at the red light turns
    // right onto lane f0 at the turn's speed, speeding up to f0's once through: each is off
    // its arc within 2.5 s of the ego's road's queues starting (their first vehicle, from
    // rest at the default jerk and acceleration, takes about 3.8 s over the 1.5 lane widths
    // and 7 m from its line to the arc's second half, where the arc is in f0), and every f0
    // vehicle past the line is ahead of where it joins when it starts the turn; when each is
    // on its arc (from, to) is in `side_windows`.
    let mut side_windows: Vec<(f64, f64)> = Vec::new();
    if let Some(xj) = layout.junction {
        let crossing = d.count(g.crossing);
        let v = 8.0 + d.unit() * 4.0;
        // Its lanes' s at the ego's road's outer edge on the side they come from.
        let edge = [("x-n", CROSS_REACH_M - outer_r), ("x-s", CROSS_REACH_M - outer_l)];
        // Each lane's next vehicle starts behind the last: a body and 10 to 40 m further.
        let mut next = [edge[0].1 - 5.0, edge[1].1 - 5.0];
        // A side road's first turner may be up to halfway round its arc.
        if let (true, Some(turn)) = (red, &side_turn) {
            next[0] = turn.arc_s() + PI / 4.0 * turn.radius + LIGHT_MAX_M / 2.0;
        }
        for k in 0..crossing {
            let side = if layout.tee { 0 } else { (k % 2) as usize };
            let (lane, edge_s) = edge[side];
            let nth = f64::from(if layout.tee { k } else { k / 2 });
            let (body, _) = d.body(false);
            if let (true, Some(turn)) = (red, &side_turn) {
                let s = (next[0] - LIGHT_MAX_M / 2.0 - d.unit() * 30.0).max(0.0);
                let v_f0 = speeds[0];
                let v = turn_speed(turn.radius).min(v_f0);
                let t_in = (turn.arc_s() - s) / v;
                let t_out = t_in + quarter_turn_time(turn.radius, v);
                let ahead = lanes[0].iter().all(|m| {
                    m.s < line_f || m.s + v_f0 * t_in.max(0.0) - m.half() >= turn.joins() + 2.0
                });
                if t_out > wait + 2.5 || !ahead {
                    continue;
                }
                next[0] = s - LIGHT_MAX_M / 2.0 - 10.0;
                side_windows.push((t_in, t_out));
                let _ = write!(
                    objects,
                    "[[objects]]\nid = \"{}\"\nvehicle = {{ type = \"{body}\" }}\nbehaviour.crossing = {{ route = [\"x-in\", \"x-turn\", \"x-on\"], s = {s:?}, speed = {v:?}, speed_changes = [{{ at = {t_out:?}, speed = {v_f0:?} }}] }}\n\n",
                    id(format!("x-in-{k}")),
                );
            } else if red {
                let s = next[side] - LIGHT_MAX_M / 2.0 - d.unit() * 30.0;
                // It must be across the ego's road, its rear past the far edge, when the
                // queues on the ego's road start (`wait` from now); one that would not be is
                // not there (the light changed behind it).
                let far = edge_s + outer_r + outer_l;
                if far - (s.max(0.0) - LIGHT_MAX_M / 2.0) > v * wait {
                    continue;
                }
                next[side] = s - LIGHT_MAX_M / 2.0 - 10.0;
                let _ = write!(
                    objects,
                    "[[objects]]\nid = \"{}\"\nvehicle = {{ type = \"{body}\" }}\nbehaviour.crossing = {{ route = [\"{lane}\"], s = {:?}, speed = {v:?} }}\n\n",
                    id(format!("{lane}-{k}")),
                    s.max(0.0)
                );
            } else {
                let s = edge_s - 3.0 - LIGHT_MAX_M / 2.0 - nth * (LIGHT_MAX_M + QUEUE_GAP_M);
                // Off the arc of an ego turning left, which swings over the southbound lane
                // before it straightens north beside it: its centre line, front to rear, at
                // least half a car, half the ego and what the ego's front sweeps outside its
                // path (1.1 + 1.1 + 0.8 m) and 0.5 m from the arc.
                let (x, y) = if side == 0 {
                    (xj + w / 2.0, -CROSS_REACH_M + s)
                } else {
                    (xj - w / 2.0, CROSS_REACH_M - s)
                };
                let near_arc = turn.as_ref().is_some_and(|t| {
                    [-1.0, 0.0, 1.0]
                        .iter()
                        .any(|k| t.arc_distance((x, y + k * LIGHT_MAX_M / 2.0)) < 3.5)
                });
                if near_arc {
                    continue;
                }
                let _ = write!(
                    objects,
                    "[[objects]]\nid = \"{}\"\nvehicle = {{ type = \"{body}\" }}\nbehaviour.parked = {{ lane = \"{lane}\", s = {:?} }}\n\n",
                    id(format!("{lane}-{k}")),
                    s.max(0.0)
                );
            }
        }
        if red {
            // One walking speed for the group, 1.4 m apart (a pedestrian is at most 1.17 m
            // long), so none walks into another; placed so that the last is off the road, its
            // back on the far sidewalk, when the queues start `wait` from now (those already
            // across are not there).
            let v = 1.0 + d.unit() * 0.6;
            let across = outer_r + outer_l;
            let last = (across - SIDEWALK_WIDTH_M + PEDESTRIAN_HALF_M - v * wait).max(0.3);
            for k in 0..d.count(g.pedestrians) {
                let s = last + 1.4 * f64::from(k);
                if s > across - PEDESTRIAN_HALF_M {
                    break;
                }
                let _ = write!(
                    objects,
                    "[[objects]]\nid = \"{}\"\nvehicle = {{ type = \"pedestrian\" }}\nbehaviour.crossing = {{ route = [\"crosswalk\"], s = {s:?}, speed = {v:?} }}\n\n",
                    id(format!("crosswalk-{k}"))
                );
            }
        }
    }
    // Cyclists in the bike lane and pedestrians on the sidewalks: one speed a lane, spaced
    // apart, so none runs into another. At a junction the cyclists keep to the ego's light
    // (at a red one they queue at its line; past it, none is on the crosswalk), and the
    // pedestrians wait at the corner before the crosswalk and the crossing road, whatever the
    // light: they would walk into the crossing road's traffic or the crosswalk's walkers.
    let cyclists = if bike_lane { d.count(g.cyclists) } else { 0 };
    let v_bike = 3.5 + d.unit() * 2.5;
    let bikes: Vec<f64> =
        (0..cyclists).map(|k| EGO_S - 20.0 + 25.0 * f64::from(k) + d.unit() * 15.0).collect();
    let waiting: Vec<(f64, f64)> =
        bikes.iter().filter(|&&s| s < line_f).map(|&s| (s, CYCLIST_MAX_M)).collect();
    // The waiting are the first cyclists (they start 25 m apart, in order), so a cyclist's
    // index is its place among them.
    let bike_stops = if red { queue(&waiting, line_f, v_bike, wait) } else { Vec::new() };
    // Where and when a turn crosses the bike lane (an ego's right turn, a side road's turns
    // at a T junction): stretches of it, along it, and times; no cyclist is in one from 2 s
    // before the turner reaches its arc until 2 s after it is through (riding on at its speed).
    let mut hooks: Vec<((f64, f64), (f64, f64))> = Vec::new();
    if let (Some(t), Some(window)) = (turn.as_ref().filter(|t| !t.left), turn_window) {
        hooks.push(((t.start - CYCLIST_MAX_M - 3.0, t.exit_x + w / 2.0 + 3.0), window));
    }
    if let Some(side) = &side_turn {
        let stretch = (side.x - w / 2.0 - CYCLIST_MAX_M, side.joins() + 3.0);
        hooks.extend(side_windows.iter().map(|&window| (stretch, window)));
    }
    for (k, &s) in bikes.iter().enumerate() {
        if hooks.iter().any(|&(stretch, window)| in_the_way(s, v_bike, 0.0, window, stretch)) {
            continue;
        }
        let stop = match (red, bike_stops.get(k)) {
            (false, _) => None,
            (true, Some(None)) => continue,
            (true, Some(stop)) => *stop,
            (true, None) if s - CYCLIST_MAX_M / 2.0 > clear_of_crosswalk => None,
            (true, None) => continue,
        };
        let stops = stop.map_or(String::new(), stop_text);
        let _ = write!(
            objects,
            "[[objects]]\nid = \"{}\"\nvehicle = {{ type = \"cyclist\" }}\nbehaviour.follow = {{ route = [\"bike\"], s = {s:?}, speed = {v_bike:?}{stops} }}\n\n",
            id(format!("bike-{k}"))
        );
    }
    // The corner a pedestrian waits at: the stretch of the ego's road from the crosswalk's
    // near edge to the crossing road's far edge, widened by a pedestrian's half.
    let corner = layout.junction.map(|xj| {
        (crosswalk - CROSSWALK_HALF_M - PEDESTRIAN_HALF_M, xj + cross_half + PEDESTRIAN_HALF_M)
    });
    for (lane, offset, forward) in [("walk-r", walk_r, true), ("walk-l", walk_l, false)] {
        let count = d.count(g.pedestrians);
        let v = 1.0 + d.unit() * 0.6;
        let length = layout.length(offset);
        for k in 0..count {
            let x = EGO_S + 10.0 * f64::from(k) * 3.0 + d.unit() * 20.0;
            // Where along the road it stands (walk-l runs against the ego, from the far end).
            let (s, at) = if forward { (x, x) } else { (length - x - 40.0, x + 40.0) };
            // Its stop before the corner, if it walks towards it.
            let stop = match corner {
                Some((lo, _)) if forward && at + PEDESTRIAN_STOP_M <= lo => Some(lo),
                Some((_, hi)) if !forward && at - PEDESTRIAN_STOP_M >= hi => Some(length - hi),
                Some((lo, hi)) if at + PEDESTRIAN_HALF_M > lo && at - PEDESTRIAN_HALF_M < hi => {
                    continue;
                }
                Some((lo, hi)) if (forward && at < lo) || (!forward && at > hi) => continue,
                _ => None,
            };
            // Where it waits, off an ego's path through a turn; and past the corner of a T
            // junction whose side road turns onto the ego's road, beyond 3 m of where it joins
            // (it walks on away from the arc).
            let waits_at = stop.map_or(at, |s| if forward { s } else { length - s });
            if turn.as_ref().is_some_and(|t| t.distance((waits_at, offset)) < TURN_CLEAR_M) {
                continue;
            }
            let side_arc = side_turn.as_ref().filter(|_| !side_windows.is_empty());
            if forward
                && stop.is_none()
                && side_arc.is_some_and(|side| at < side.joins() + TURN_CLEAR_M)
            {
                continue;
            }
            let stops = stop.map_or(String::new(), |s| format!(", stops = [{{ s = {s:?} }}]"));
            let _ = write!(
                objects,
                "[[objects]]\nid = \"{}\"\nvehicle = {{ type = \"pedestrian\" }}\nbehaviour.follow = {{ route = [\"{lane}\"], s = {s:?}, speed = {v:?}{stops} }}\n\n",
                id(format!("{lane}-{k}"))
            );
        }
    }

    out.push_str(&objects);
    out
}
