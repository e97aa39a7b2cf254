//! A companion settings file (`--with settings.toml`): the scenario fields it sets over the
//! defaults, and its choice of ego.

use crate::CommonRoadError;
use crate::ego::Ego;
use egolab_scenario::{Problem, Source};
use toml::{Table, Value};

/// A companion settings file, read: the scenario fields it sets and its choice of ego.
#[derive(Clone, Debug, Default)]
pub struct Settings {
    table: Table,
    ego: Option<Ego>,
}

/// Scenario fields a settings file may set (`road` and `objects` come from the CommonRoad
/// file).
const SETTABLE: [&str; 13] = [
    "name",
    "description",
    "seed",
    "episodes",
    "mode",
    "closed_loop_safe",
    "timing",
    "perception",
    "lidar",
    "ground_truth",
    "ego",
    "traffic",
    "expect",
];

impl Settings {
    /// Parse `text` (the file `file`) as settings; problems are located as the scenario
    /// reader locates its own (`Source`).
    pub fn parse(file: &str, text: &str) -> Result<Settings, CommonRoadError> {
        let source = Source::new(file, text);
        let invalid = |problem: Problem| {
            let (line, column) = problem.location.map_or((1, 1), |l| (l.line, l.column));
            CommonRoadError::Settings {
                file: file.to_owned(),
                line: line as u32,
                column: column as u32,
                field: problem.field,
                message: problem.message,
            }
        };
        let at = |field: &str, message: String| invalid(source.problem_at(field, message));
        let mut table: Table = toml::from_str(text).map_err(|err| {
            let location = err.span().map(|span| source.location(span.start));
            invalid(Problem {
                location,
                field: "settings".into(),
                message: err.message().trim_end().to_owned(),
            })
        })?;
        let mut ego = None;
        if let Some(value) = table.remove("commonroad") {
            let Value::Table(mut cr) = value else {
                return Err(at("commonroad", "must be a table: [commonroad]".into()));
            };
            if let Some(choice) = cr.remove("ego") {
                ego = Some(match choice {
                    Value::String(s) if s == "auto" => Ego::Auto,
                    Value::String(s) if s == "every" => Ego::Every,
                    Value::String(s) if s == "planning-problem" => Ego::PlanningProblem,
                    Value::Integer(id) => Ego::Obstacle(id),
                    other => {
                        return Err(at(
                            "commonroad.ego",
                            format!(
                                "expected \"auto\", \"every\", \"planning-problem\" or an \
                                 obstacle id, found {other}"
                            ),
                        ));
                    }
                });
            }
            // The recorded road users replay their recordings, or react (closed loop): the
            // scenario's `traffic.kind`, "scripted" or "reactive".
            if let Some(traffic) = cr.remove("traffic") {
                let kind = match &traffic {
                    Value::String(s) if s == "replay" => "scripted",
                    Value::String(s) if s == "reactive" => "reactive",
                    other => {
                        return Err(at(
                            "commonroad.traffic",
                            format!("expected \"replay\" or \"reactive\", found {other}"),
                        ));
                    }
                };
                let mut set = Table::new();
                set.insert("kind".into(), Value::String(kind.into()));
                let mut over = Table::new();
                over.insert("traffic".into(), Value::Table(set));
                merge(&mut table, over);
            }
            if let Some(key) = cr.keys().next() {
                let field = format!("commonroad.{key}");
                return Err(at(
                    &field,
                    "unknown field: [commonroad] has `ego` and `traffic` only".into(),
                ));
            }
        }
        for key in table.keys() {
            if !SETTABLE.contains(&key.as_str()) {
                let why = if key == "road" || key == "objects" {
                    format!("`{key}` comes from the CommonRoad file")
                } else {
                    format!("unknown field: a settings file sets {}", SETTABLE.join(", "))
                };
                return Err(at(key, why));
            }
        }
        Ok(Settings { table, ego })
    }

    /// The ego the settings choose, if they do.
    pub fn ego(&self) -> Option<Ego> {
        self.ego
    }
}

impl Settings {
    /// The scenario fields the file sets, merged over `defaults`.
    pub(crate) fn apply(&self, defaults: &mut Table) {
        merge(defaults, self.table.clone());
    }
}

/// Settings over defaults: tables merge key by key, anything else replaces.
fn merge(into: &mut Table, over: Table) {
    for (key, value) in over {
        match (into.get_mut(&key), value) {
            (Some(Value::Table(a)), Value::Table(b)) => merge(a, b),
            (_, value) => {
                into.insert(key, value);
            }
        }
    }
}
