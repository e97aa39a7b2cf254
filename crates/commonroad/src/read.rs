//! The reader: a real XML parser (roxmltree) and a walk over the elements egolab uses.

use crate::{
    Adjacent, CommonRoad, CommonRoadError, Goal, GoalArea, Lanelet, Obstacle, PlanningProblem,
    Rectangle, State, Version,
};
use egolab_geom::Vec2;
use roxmltree::{Document, Node};
use std::path::Path;

/// Read the CommonRoad file at `path`.
pub fn read(path: &Path) -> Result<CommonRoad, CommonRoadError> {
    let file = path.display().to_string();
    let text = egolab_scenario::read_text(path).map_err(|err| match err {
        egolab_scenario::TextError::Io { source, .. } => {
            CommonRoadError::Io { file: file.clone(), source }
        }
        egolab_scenario::TextError::NotUtf8 { location, offset, byte } => {
            CommonRoadError::Invalid {
                file: file.clone(),
                line: location.line as u32,
                column: location.column as u32,
                element: "xml".to_owned(),
                message: format!(
                    "not UTF-8 text: byte 0x{byte:02x} at offset {offset} (egolab reads UTF-8 \
                     CommonRoad files)"
                ),
            }
        }
    })?;
    parse(&file, &text)
}

/// Parse `text` (the file `file`, named in errors) as a CommonRoad scenario.
pub fn parse(file: &str, text: &str) -> Result<CommonRoad, CommonRoadError> {
    let doc = Document::parse(text).map_err(|err| {
        let pos = err.pos();
        CommonRoadError::Invalid {
            file: file.to_owned(),
            line: pos.row,
            column: pos.col,
            element: "xml".to_owned(),
            message: format!("invalid XML: {err}"),
        }
    })?;
    Reader { file, doc: &doc }.scenario()
}

/// CommonRoad's obstacle types (the XML schema's `obstacleType`, 2018b and 2020a; as
/// commonroad-io's `ObstacleType`).
const OBSTACLE_TYPES: [&str; 16] = [
    "unknown",
    "car",
    "truck",
    "bus",
    "bicycle",
    "pedestrian",
    "priorityVehicle",
    "parkedVehicle",
    "constructionZone",
    "train",
    "roadBoundary",
    "motorcycle",
    "taxi",
    "building",
    "pillar",
    "median",
];

struct Reader<'a, 'd> {
    file: &'a str,
    doc: &'a Document<'d>,
}

impl<'a, 'd> Reader<'a, 'd> {
    fn error(&self, node: Node<'_, '_>, message: impl Into<String>) -> CommonRoadError {
        let pos = self.doc.text_pos_at(node.range().start);
        CommonRoadError::Invalid {
            file: self.file.to_owned(),
            line: pos.row,
            column: pos.col,
            element: node.tag_name().name().to_owned(),
            message: message.into(),
        }
    }

    fn child<'n>(&self, node: Node<'n, 'd>, name: &str) -> Result<Node<'n, 'd>, CommonRoadError> {
        node.children()
            .find(|c| c.has_tag_name(name))
            .ok_or_else(|| self.error(node, format!("missing <{name}>")))
    }

    fn attribute<T: std::str::FromStr>(
        &self,
        node: Node<'_, '_>,
        name: &str,
    ) -> Result<T, CommonRoadError> {
        let value = node
            .attribute(name)
            .ok_or_else(|| self.error(node, format!("missing attribute {name}")))?;
        value
            .trim()
            .parse()
            .map_err(|_| self.error(node, format!("attribute {name}: cannot read {value:?}")))
    }

    fn number(&self, node: Node<'_, '_>) -> Result<f64, CommonRoadError> {
        let text = node.text().unwrap_or("").trim();
        text.parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| self.error(node, format!("expected a finite number, found {text:?}")))
    }

    fn exact(&self, node: Node<'_, '_>, name: &str) -> Result<f64, CommonRoadError> {
        let value = self.child(node, name)?;
        let exact = value.children().find(|c| c.has_tag_name("exact")).ok_or_else(|| {
            self.error(value, "expected an <exact> value (intervals are not read)")
        })?;
        self.number(exact)
    }

    /// An obstacle's `<type>`, one of CommonRoad's obstacle types.
    fn obstacle_type(&self, node: Node<'_, '_>) -> Result<String, CommonRoadError> {
        let kind = node.text().unwrap_or("").trim();
        if OBSTACLE_TYPES.contains(&kind) {
            Ok(kind.to_owned())
        } else {
            Err(self.error(
                node,
                format!(
                    "unknown obstacle type {kind:?}: expected one of {}",
                    OBSTACLE_TYPES.join(", ")
                ),
            ))
        }
    }

    fn point(&self, node: Node<'_, '_>) -> Result<Vec2, CommonRoadError> {
        Ok(Vec2::new(self.number(self.child(node, "x")?)?, self.number(self.child(node, "y")?)?))
    }

    fn scenario(&self) -> Result<CommonRoad, CommonRoadError> {
        let root = self.doc.root_element();
        if !root.has_tag_name("commonRoad") {
            return Err(self.error(root, "expected the root element <commonRoad>"));
        }
        let version = match root.attribute("commonRoadVersion") {
            Some("2020a") => Version::V2020a,
            Some("2018b") => Version::V2018b,
            Some(other) => {
                return Err(self.error(
                    root,
                    format!("commonRoadVersion: expected 2020a or 2018b, found {other:?}"),
                ));
            }
            None => return Err(self.error(root, "missing attribute commonRoadVersion")),
        };
        let time_step_size: f64 = self.attribute(root, "timeStepSize")?;
        if !(time_step_size > 0.0 && time_step_size.is_finite()) {
            return Err(
                self.error(root, format!("timeStepSize must be positive, found {time_step_size}"))
            );
        }
        let mut out = CommonRoad {
            version,
            benchmark_id: root.attribute("benchmarkID").unwrap_or_default().to_owned(),
            time_step_size,
            lanelets: Vec::new(),
            dynamic_obstacles: Vec::new(),
            static_obstacles: Vec::new(),
            planning_problems: Vec::new(),
        };
        for node in root.children().filter(Node::is_element) {
            match node.tag_name().name() {
                "lanelet" => out.lanelets.push(self.lanelet(node)?),
                "dynamicObstacle" => out.dynamic_obstacles.push(self.obstacle(node)?),
                "staticObstacle" => out.static_obstacles.push(self.obstacle(node)?),
                "obstacle" => {
                    let role = self.child(node, "role")?;
                    match role.text().unwrap_or("").trim() {
                        "dynamic" => out.dynamic_obstacles.push(self.obstacle(node)?),
                        "static" => out.static_obstacles.push(self.obstacle(node)?),
                        other => {
                            return Err(self.error(
                                role,
                                format!("expected dynamic or static, found {other:?}"),
                            ));
                        }
                    }
                }
                "planningProblem" => out.planning_problems.push(PlanningProblem {
                    id: self.attribute(node, "id")?,
                    initial_state: self.state(self.child(node, "initialState")?)?,
                    goals: node
                        .children()
                        .filter(|c| c.has_tag_name("goalState"))
                        .map(|g| self.goal(g))
                        .collect::<Result<_, _>>()?,
                }),
                _ => {}
            }
        }
        Ok(out)
    }

    fn bound(&self, node: Node<'_, '_>) -> Result<Vec<Vec2>, CommonRoadError> {
        let points: Vec<Vec2> = node
            .children()
            .filter(|c| c.has_tag_name("point"))
            .map(|p| self.point(p))
            .collect::<Result<_, _>>()?;
        if points.len() < 2 {
            return Err(self
                .error(node, format!("a bound needs at least 2 points, found {}", points.len())));
        }
        Ok(points)
    }

    fn lanelet(&self, node: Node<'_, '_>) -> Result<Lanelet, CommonRoadError> {
        let refs = |name: &str| -> Result<Vec<i64>, CommonRoadError> {
            node.children()
                .filter(|c| c.has_tag_name(name))
                .map(|c| self.attribute(c, "ref"))
                .collect()
        };
        let adjacent = |name: &str| -> Result<Option<Adjacent>, CommonRoadError> {
            node.children()
                .find(|c| c.has_tag_name(name))
                .map(|c| {
                    Ok(Adjacent {
                        lanelet: self.attribute(c, "ref")?,
                        same_direction: match c.attribute("drivingDir") {
                            Some("same") => true,
                            Some("opposite") => false,
                            other => {
                                return Err(self.error(
                                    c,
                                    format!(
                                        "drivingDir: expected same or opposite, found {other:?}"
                                    ),
                                ));
                            }
                        },
                    })
                })
                .transpose()
        };
        Ok(Lanelet {
            id: self.attribute(node, "id")?,
            left_bound: self.bound(self.child(node, "leftBound")?)?,
            right_bound: self.bound(self.child(node, "rightBound")?)?,
            predecessors: refs("predecessor")?,
            successors: refs("successor")?,
            adjacent_left: adjacent("adjacentLeft")?,
            adjacent_right: adjacent("adjacentRight")?,
        })
    }

    fn obstacle(&self, node: Node<'_, '_>) -> Result<Obstacle, CommonRoadError> {
        let shape = self.child(node, "shape")?;
        let rectangle =
            shape.children().find(|c| c.has_tag_name("rectangle")).ok_or_else(|| {
                self.error(shape, "expected a <rectangle> (other shapes are not read)")
            })?;
        let trajectory = match node.children().find(|c| c.has_tag_name("trajectory")) {
            Some(t) => t
                .children()
                .filter(|c| c.has_tag_name("state"))
                .map(|s| self.state(s))
                .collect::<Result<_, _>>()?,
            None => Vec::new(),
        };
        Ok(Obstacle {
            id: self.attribute(node, "id")?,
            kind: self.obstacle_type(self.child(node, "type")?)?,
            length: self.number(self.child(rectangle, "length")?)?,
            width: self.number(self.child(rectangle, "width")?)?,
            initial_state: self.state(self.child(node, "initialState")?)?,
            trajectory,
        })
    }

    /// `<name>` of `node` as an interval: `<intervalStart>`/`<intervalEnd>`, or an `<exact>`
    /// value as a point interval; `None` when absent.
    fn interval(
        &self,
        node: Node<'_, '_>,
        name: &str,
    ) -> Result<Option<[f64; 2]>, CommonRoadError> {
        let Some(value) = node.children().find(|c| c.has_tag_name(name)) else {
            return Ok(None);
        };
        if let Some(exact) = value.children().find(|c| c.has_tag_name("exact")) {
            let v = self.number(exact)?;
            return Ok(Some([v, v]));
        }
        let start = self.number(self.child(value, "intervalStart")?)?;
        let end = self.number(self.child(value, "intervalEnd")?)?;
        if start > end {
            return Err(self.error(value, format!("interval start {start} after its end {end}")));
        }
        Ok(Some([start, end]))
    }

    fn goal(&self, node: Node<'_, '_>) -> Result<Goal, CommonRoadError> {
        let time = match self.interval(node, "time")? {
            Some([a, b]) if a.fract() == 0.0 && b.fract() == 0.0 => Some([a as i64, b as i64]),
            Some(_) => {
                return Err(self.error(self.child(node, "time")?, "expected whole time steps"));
            }
            None => None,
        };
        let area = match node.children().find(|c| c.has_tag_name("position")) {
            None => None,
            Some(position) => {
                let lanelets: Vec<i64> = position
                    .children()
                    .filter(|c| c.has_tag_name("lanelet"))
                    .map(|l| self.attribute(l, "ref"))
                    .collect::<Result<_, _>>()?;
                let rectangles: Vec<Rectangle> = position
                    .children()
                    .filter(|c| c.has_tag_name("rectangle"))
                    .map(|r| {
                        Ok(Rectangle {
                            centre: self.point(self.child(r, "center")?)?,
                            length: self.number(self.child(r, "length")?)?,
                            width: self.number(self.child(r, "width")?)?,
                            orientation: match r.children().find(|c| c.has_tag_name("orientation"))
                            {
                                Some(o) => self.number(o)?,
                                None => 0.0,
                            },
                        })
                    })
                    .collect::<Result<_, _>>()?;
                Some(match (lanelets.is_empty(), rectangles.is_empty()) {
                    (false, true) => GoalArea::Lanelets(lanelets),
                    (true, false) => GoalArea::Rectangles(rectangles),
                    _ => {
                        return Err(self.error(
                            position,
                            "expected <rectangle>s or <lanelet>s (other shapes are not read)",
                        ));
                    }
                })
            }
        };
        Ok(Goal {
            time,
            area,
            velocity: self.interval(node, "velocity")?,
            orientation: self.interval(node, "orientation")?,
        })
    }

    fn state(&self, node: Node<'_, '_>) -> Result<State, CommonRoadError> {
        let position = self.child(node, "position")?;
        let point = self.child(position, "point")?;
        let time = self.exact(node, "time")?;
        if time.fract() != 0.0 {
            return Err(self.error(
                self.child(node, "time")?,
                format!("expected a whole time step, found {time}"),
            ));
        }
        let velocity = match node.children().find(|c| c.has_tag_name("velocity")) {
            Some(_) => Some(self.exact(node, "velocity")?),
            None => None,
        };
        // The state's other values (acceleration, yaw rate, slip angle, ...) are not used, but
        // a file whose numbers do not read is broken, and is refused as commonroad-io would.
        for value in node.children().filter(|c| {
            c.is_element()
                && !["position", "time", "velocity", "orientation"].contains(&c.tag_name().name())
        }) {
            for number in value.descendants().filter(|d| {
                ["exact", "intervalStart", "intervalEnd"].contains(&d.tag_name().name())
            }) {
                self.number(number)?;
            }
        }
        Ok(State {
            time_step: time as i64,
            position: self.point(point)?,
            orientation: self.exact(node, "orientation")?,
            velocity,
        })
    }
}
