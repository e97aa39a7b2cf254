//! Hostile input (issue 16): every defect the probe of `36d1b79` found, each input built here,
//! each now answered with exit 0 or 2 and a located message, never a panic (101), an abort
//! (134) or "a bug in egolab" (3). Every command runs under the bounds [`bounded`] states.

use crate::support::{root, scratch, text};
use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

/// Address space per command: 4 GiB (the probe's aborts asked for tens of GB to TB at once).
const MEMORY_BYTES: u64 = 4 << 30;
/// Wall time per command (a debug build on a shared 2-core machine; the probe's hangs ran for
/// minutes to years).
const SECONDS: u64 = 60;

/// Runs `egolab args` in `dir` under [`MEMORY_BYTES`] of address space (`prlimit`) and kills
/// it after [`SECONDS`], failing the test then.
pub(crate) fn bounded(dir: &Path, args: &[&str]) -> Output {
    let started = Instant::now();
    let mut child = Command::new("prlimit")
        .arg(format!("--as={MEMORY_BYTES}"))
        .arg("--")
        .arg(env!("CARGO_BIN_EXE_egolab"))
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("prlimit runs (util-linux)");
    while child.try_wait().unwrap().is_none() {
        if started.elapsed() > Duration::from_secs(SECONDS) {
            let _ = child.kill();
            panic!("egolab {args:?} did not finish within {SECONDS} s");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().unwrap()
}

/// The exit code and stderr of `egolab args`, asserting it is `code`.
fn expect_exit(dir: &Path, args: &[&str], code: i32) -> String {
    let out = bounded(dir, args);
    let (stdout, stderr) = text(&out);
    assert_eq!(
        out.status.code(),
        Some(code),
        "egolab {args:?}\nstdout: {stdout}\nstderr: {stderr}"
    );
    stderr
}

/// A one-lane scenario with `objects` (TOML array-of-tables text) and `extra` top-level text.
fn scenario(extra: &str, objects: &str) -> String {
    format!(
        "name = \"hostile\"\nepisodes = 1\n{extra}\n\
         [road]\nlanes = [{{ id = \"main\", start = {{ x = 0, y = 0 }}, width = 3.5, segments = [{{ line = 400 }}] }}]\n\
         [ego]\nvehicle = {{ type = \"sedan\" }}\ndrive = {{ route = [\"main\"], s = 10.0, speed = 10.0 }}\n\
         {objects}"
    )
}

fn lead(vehicle: &str) -> String {
    format!(
        "[[objects]]\nid = \"lead\"\nvehicle = {{ type = \"sedan\"{vehicle} }}\n\
         behaviour.follow = {{ route = [\"main\"], s = 40.0, speed = 10.0 }}\n"
    )
}

fn write(dir: &Path, name: &str, text: impl AsRef<[u8]>) -> String {
    std::fs::write(dir.join(name), text).unwrap();
    name.to_owned()
}

#[test]
fn vehicle_sizes_outside_the_geometrys_range_are_located_errors_not_panics() {
    let dir = scratch("hostile-sizes");
    for (vehicle, field) in [
        (", length = 1e16", "objects[0].vehicle.length: must be from 0.01 to 100 m, found 1e16"),
        (
            ", length = 1e-300, width = 1e-300",
            "objects[0].vehicle.length: must be from 0.01 to 100 m, found 1e-300",
        ),
    ] {
        let file = write(&dir, "s.toml", scenario("", &lead(vehicle)));
        for command in ["validate", "run"] {
            let args: &[&str] =
                if command == "run" { &["run", &file, "--out", "o"] } else { &["validate", &file] };
            let stderr = expect_exit(&dir, args, 2);
            assert!(stderr.contains(&format!("s.toml:11:38: {field}")), "{stderr}");
        }
    }
    // The smallest and largest sizes in range run.
    let file = write(&dir, "s.toml", scenario("", &lead(", length = 0.01, width = 0.01")));
    expect_exit(&dir, &["run", &file, "--out", "small"], 0);
    let big = lead(", length = 100, width = 100").replace("s = 40.0", "s = 200.0");
    let file = write(&dir, "s.toml", scenario("", &big));
    expect_exit(&dir, &["run", &file, "--out", "big"], 0);
}

#[test]
fn work_above_the_limits_is_refused_when_read_and_the_override_lifts_it() {
    let dir = scratch("hostile-work");
    let long_road = |extra: &str| {
        scenario(extra, &lead(""))
            .replace("segments = [{ line = 400 }]", "segments = [{ line = 1e7 }]")
    };
    for (text, field) in [
        // 10 s and the 10 s evaluation horizon in steps of 1e-9 s: 2e10 steps.
        (scenario("[timing]\ndt = 1e-9", &lead("")), "timing.dt: 20 s of world"),
        (long_road("[timing]\nduration = 1e9"), "timing.dt: 1.00000001e9 s of world"),
        (
            scenario("[lidar]\nresolution = 1e-9", &lead("")),
            "lidar.resolution: 1e-9 rad between rays",
        ),
        (
            scenario("", &lead("")).replace("episodes = 1", "episodes = 1000000000000"),
            "episodes: 1000000000000 episodes",
        ),
    ] {
        let file = write(&dir, "s.toml", &text);
        let stderr = expect_exit(&dir, &["validate", &file], 2);
        assert!(stderr.contains(field) && stderr.contains("--unlimited"), "{field}: {stderr}");
    }
    // 100,000 objects on top of one another: refused by count before any is built.
    let many: String = (0..100_000)
        .map(|i| format!("[[objects]]\nid = \"p{i}\"\nvehicle = {{ type = \"sedan\" }}\nbehaviour.parked = {{ lane = \"main\", s = 50.0 }}\n"))
        .collect();
    let file = write(&dir, "many.toml", scenario("", &many));
    let stderr = expect_exit(&dir, &["validate", &file], 2);
    assert!(stderr.contains("objects: 100000 objects, above the limit of 500"), "{stderr}");
    // The override lifts a work limit (2 pi / 5e-5 = 125,664 rays a scan, above 1e5), but
    // not a range.
    let file = write(&dir, "s.toml", scenario("[lidar]\nresolution = 5e-5", &lead("")));
    let stderr = expect_exit(&dir, &["validate", &file], 2);
    assert!(stderr.contains("1.257e5 rays a scan, above the limit of 1e5"), "{stderr}");
    let stderr = expect_exit(&dir, &["--unlimited", "validate", &file], 0);
    assert!(stderr.is_empty(), "{stderr}");
    let file = write(&dir, "s.toml", scenario("", &lead(", length = 1e16")));
    expect_exit(&dir, &["--unlimited", "validate", &file], 2);
}

#[test]
fn episodes_zero_in_a_file_is_refused_like_on_the_command_line() {
    let dir = scratch("hostile-episodes");
    let file =
        write(&dir, "s.toml", scenario("", &lead("")).replace("episodes = 1", "episodes = 0"));
    let stderr = expect_exit(&dir, &["run", &file, "--out", "o"], 2);
    assert!(stderr.contains("s.toml:2:12: episodes: must be at least 1, found 0"), "{stderr}");
    assert!(!dir.join("o").exists());
}

#[test]
fn many_problems_are_reported_in_linear_time_and_capped() {
    let dir = scratch("hostile-many-problems");
    // 10,000 objects' routes name lanes that do not exist (the probe: 570 s).
    let bad: String = (0..10_000)
        .map(|i| format!("[[objects]]\nid = \"o{i}\"\nvehicle = {{ type = \"sedan\" }}\nbehaviour.follow = {{ route = [\"nowhere{i}\"], s = 10.0, speed = 5.0 }}\n"))
        .collect();
    let file = write(&dir, "s.toml", scenario("", &bad));
    let started = Instant::now();
    let stderr = expect_exit(&dir, &["--unlimited", "validate", &file], 2);
    let took = started.elapsed();
    assert!(
        stderr.contains("objects[0].behaviour.follow.route[0]: no lane \"nowhere0\""),
        "{stderr}"
    );
    assert!(stderr.contains("... and 9800 more problems"), "{stderr}");
    assert_eq!(stderr.lines().filter(|l| l.contains(": no lane ")).count(), 200);
    // The 200th problem is object 199's, located at its own line: the scenario's 11 lines,
    // then 4 an object, the route on the fourth.
    assert!(stderr.contains(&format!("s.toml:{}:31: objects[199]", 11 + 4 * 199 + 1)), "{stderr}");
    eprintln!("10,000 problems reported in {took:?}");
}

#[test]
fn a_frames_file_with_empty_poses_or_numbers_out_of_range_is_refused() {
    let dir = scratch("hostile-frames");
    let frame = |gt: &str| {
        format!(
            r#"{{"format": "egolab.frames/1", "frames": [{{"id": "f", "ego": {{"length": 4, "width": 2, "poses": [{{"t": 0, "x": 0, "y": 0, "theta": 0}}]}}, "ground_truth": [{gt}]}}]}}"#
        )
    };
    let empty = write(
        &dir,
        "empty.json",
        frame(
            r#"{"id": "a", "box": {"x": 5, "y": 0, "length": 4, "width": 2, "theta": 0}, "poses": []}"#,
        ),
    );
    let stderr = expect_exit(&dir, &["eval", &empty], 2);
    assert!(stderr.contains("frame \"f\", ground truth \"a\", field poses: empty"), "{stderr}");
    // A 1e308 square and a subnormal diamond: refused by range, not called collinear.
    for (name, polygon, value) in [
        (
            "huge.json",
            "[[-1e308, -1e308], [1e308, -1e308], [1e308, 1e308], [-1e308, 1e308]]",
            "-1e308",
        ),
        ("tiny.json", "[[1e-310, 0], [0, 1e-310], [-1e-310, 0], [0, -1e-310]]", "1e-310"),
    ] {
        let gt = format!(
            r#"{{"id": "a", "box": {{"x": 5, "y": 0, "length": 4, "width": 2, "theta": 0}}, "boundary": {{"polygon": {polygon}}}}}"#
        );
        let file = write(&dir, name, frame(&gt));
        let stderr = expect_exit(&dir, &["eval", &file], 2);
        assert!(
            stderr.contains(&format!(
                "ground truth \"a\", field boundary.polygon[0]: {value} is outside the range egolab computes with exactly"
            )) && !stderr.contains("collinear"),
            "{stderr}"
        );
    }
}

#[test]
fn bytes_that_are_not_utf8_are_located_input_errors() {
    let dir = scratch("hostile-utf8");
    let mut bytes = scenario("", &lead("")).into_bytes();
    let at = bytes.iter().position(|&b| b == b'h').unwrap(); // "hostile" on line 1, column 9
    bytes[at] = 0xff;
    let file = write(&dir, "s.toml", &bytes);
    let stderr = expect_exit(&dir, &["validate", &file], 2);
    assert!(stderr.contains("s.toml:1:9: not UTF-8 text: byte 0xff at offset 8"), "{stderr}");
    let xml = write(&dir, "c.xml", b"<?xml version=\"1.0\"?>\n<commonRoad \xfe/>\n");
    let stderr = expect_exit(&dir, &["validate", &xml], 2);
    assert!(stderr.contains("c.xml:2:13") && stderr.contains("byte 0xfe"), "{stderr}");
    let good = write(&dir, "g.xml", commonroad("0.1", "", &[Obstacle::car(1, 0.0, 0.0, 40)]));
    let settings = write(&dir, "set.toml", b"seed = 1\n# caf\xe9\n");
    let stderr = expect_exit(&dir, &["run", &good, "--with", &settings, "--out", "o"], 2);
    assert!(stderr.contains("set.toml:2:6: not UTF-8 text: byte 0xe9"), "{stderr}");
    let baseline = write(&dir, "b.json", b"{\"format\": \"egolab.check/1\xc3\"}");
    let check = root().join("scenarios/fig1.toml");
    let args = ["check", check.to_str().unwrap(), "--baseline", &baseline, "--episodes", "1"];
    let stderr = expect_exit(&dir, &args, 2);
    // `{"format": "egolab.check/1` is 26 characters: the bad byte is the 27th.
    assert!(stderr.contains("b.json:1:27: not UTF-8 text: byte 0xc3 at offset 26"), "{stderr}");
}

#[test]
fn a_typo_in_a_settings_file_is_located_in_the_settings_file() {
    let dir = scratch("hostile-settings");
    let xml = write(&dir, "c.xml", commonroad("0.1", "", &[Obstacle::car(1, 0.0, 0.0, 40)]));
    let settings = write(&dir, "set.toml", "episodes = 1\nseed = 1\n[timing]\ndurashun = 3\n");
    let stderr = expect_exit(&dir, &["run", &xml, "--with", &settings, "--out", "o"], 2);
    assert!(
        stderr.contains("set.toml:4:12: timing.durashun: unknown field `durashun`"),
        "{stderr}"
    );
}

/// A recorded vehicle of a synthetic CommonRoad file: `steps` states along y = `y` from x =
/// `x` at 10 m/s.
struct Obstacle {
    id: u32,
    kind: &'static str,
    length: &'static str,
    states: Vec<(String, f64, f64)>,
    extra: &'static str,
}

impl Obstacle {
    fn car(id: u32, x: f64, y: f64, steps: u32) -> Obstacle {
        Obstacle {
            id,
            kind: "car",
            length: "4.5",
            states: (0..=steps).map(|k| (k.to_string(), x + k as f64, y)).collect(),
            extra: "",
        }
    }

    fn xml(&self) -> String {
        let state = |(t, x, y): &(String, f64, f64), tag: &str| {
            format!(
                "<{tag}><position><point><x>{x}</x><y>{y}</y></point></position><orientation><exact>0</exact></orientation><time><exact>{t}</exact></time><velocity><exact>10</exact></velocity>{}</{tag}>",
                self.extra
            )
        };
        let trajectory: String = self.states[1..].iter().map(|s| state(s, "state")).collect();
        format!(
            "<dynamicObstacle id=\"{}\"><type>{}</type><shape><rectangle><length>{}</length><width>1.8</width></rectangle></shape>{}<trajectory>{trajectory}</trajectory></dynamicObstacle>\n",
            self.id,
            self.kind,
            self.length,
            state(&self.states[0], "initialState")
        )
    }
}

/// A 2020a file: one straight lanelet 2 km long along x, the obstacles, and `more` elements.
fn commonroad(time_step: &str, more: &str, obstacles: &[Obstacle]) -> String {
    let bound = |y: f64| {
        format!("<point><x>-100</x><y>{y}</y></point><point><x>2000</x><y>{y}</y></point>")
    };
    let obstacles: String = obstacles.iter().map(Obstacle::xml).collect();
    format!(
        "<?xml version=\"1.0\"?>\n<commonRoad commonRoadVersion=\"2020a\" timeStepSize=\"{time_step}\" benchmarkID=\"h\">\n\
         <lanelet id=\"1\"><leftBound>{}</leftBound><rightBound>{}</rightBound></lanelet>\n{obstacles}{more}</commonRoad>\n",
        bound(2.0),
        bound(-2.0)
    )
}

#[test]
fn commonroad_files_that_ask_too_much_or_break_the_format_are_located_errors() {
    let dir = scratch("hostile-commonroad");
    let ego = || Obstacle::car(1, 0.0, 0.0, 40);
    let check = |name: &str, text: String, wanted: &str| {
        let file = write(&dir, name, text);
        let stderr = expect_exit(&dir, &["validate", &file], 2);
        assert!(stderr.contains(wanted), "{name}: {stderr}");
    };
    // A 1e16 m rectangle (the probe: a panic in validate).
    let mut huge = Obstacle::car(2, 20.0, 0.0, 40);
    huge.length = "1e16";
    check(
        "huge.xml",
        commonroad("0.1", "", &[ego(), huge]),
        "vehicle.length: must be from 0.01 to 100 m, found 1e16",
    );
    // A time step of 1e9 s: 4e10 s of world (the probe: an abort).
    check("step.xml", commonroad("1e9", "", &[ego()]), "timing.dt");
    // A trajectory whose time steps jump by 1e9.
    let mut jump = ego();
    jump.states.push(("1000000000".into(), 41.0, 0.0));
    check("jump.xml", commonroad("0.1", "", &[jump]), "above the limit");
    // An obstacle type CommonRoad does not have, and a number that does not read.
    let mut hovercraft = Obstacle::car(2, 20.0, 0.0, 40);
    hovercraft.kind = "hovercraft";
    check(
        "type.xml",
        commonroad("0.1", "", &[ego(), hovercraft]),
        "<type>: unknown obstacle type \"hovercraft\"",
    );
    let mut abc = Obstacle::car(2, 20.0, 0.0, 40);
    abc.extra = "<acceleration><exact>abc</exact></acceleration>";
    check(
        "abc.xml",
        commonroad("0.1", "", &[ego(), abc]),
        "<exact>: expected a finite number, found \"abc\"",
    );
    // 10,000 static obstacles stacked on one spot (the probe: an abort): refused by count.
    let stacked: String = (0..10_000)
        .map(|i| format!("<staticObstacle id=\"{}\"><type>parkedVehicle</type><shape><rectangle><length>4</length><width>2</width></rectangle></shape><initialState><position><point><x>30</x><y>0</y></point></position><orientation><exact>0</exact></orientation><time><exact>0</exact></time></initialState></staticObstacle>\n", 100 + i))
        .collect();
    check(
        "stacked.xml",
        commonroad("0.1", &stacked, &[ego()]),
        "10000 objects, above the limit of 500",
    );
    // 10,000 recorded vehicles off the road (the probe: over 60 s): refused by count.
    let many: Vec<Obstacle> = std::iter::once(ego())
        .chain((0..10_000).map(|i| Obstacle::car(2 + i, 0.0, 500.0 + 10.0 * i as f64, 2)))
        .collect();
    check("many.xml", commonroad("0.1", "", &many), "10000 objects, above the limit of 500");
    // 400 recorded vehicles off the road (the probe: over 60 s with 10,000, now above the
    // object limit): linear, capped at 200.
    let off: Vec<Obstacle> = std::iter::once(ego())
        .chain((0..400).map(|i| Obstacle::car(2 + i, 0.0, 500.0 + 10.0 * i as f64, 40)))
        .collect();
    let file = write(&dir, "off.xml", commonroad("0.1", "", &off));
    let started = Instant::now();
    let stderr = expect_exit(&dir, &["validate", &file], 2);
    assert!(stderr.contains("... and 200 more problems"), "{stderr}");
    eprintln!("400 off-road vehicles reported in {:?}", started.elapsed());
}
