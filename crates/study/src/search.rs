//! The calibration's parameter search (issue 18: "the search itself is part of the
//! repository"), `egolab calibrate --search N`: a seeded local random search over named
//! preset fields, scored on the fitted statistics alone (Table 2's box and StarPoly cells of
//! `pvrcnn-like` and `gt-box`, and the orderings StarPoly < box), never on a held-out one,
//! plus a quadratic prior that holds each field near the value it starts from ([`prior`]). It
//! reports the best point and the way there; applying it to the shipped presets is a separate,
//! reviewed step, followed by `--fit-scales` and `egolab calibrate`, whose held-out checks
//! then say what the fit did not see.

use crate::calibration::{Cells, bucket_name, cells, plain_study};
use crate::correlation::{Configuration, shape_name};
use crate::error::RunError;
use crate::paper::TABLE2;
use egolab_scenario::{DetectorParams, Draw, Preset, ScenarioFile, ShapeKind, draw};
use std::fmt::Write;

/// A field the search may move: a preset's number within bounds.
#[derive(Clone, Copy, Debug)]
pub struct Knob {
    /// The preset.
    pub preset: &'static str,
    /// The field's dotted path in it.
    pub field: &'static str,
    /// Its value in a preset's parameters.
    pub get: fn(&DetectorParams) -> f64,
    /// The lowest value tried.
    pub min: f64,
    /// The highest value tried.
    pub max: f64,
}

const fn knob(
    preset: &'static str,
    field: &'static str,
    get: fn(&DetectorParams) -> f64,
    (min, max): (f64, f64),
) -> Knob {
    Knob { preset, field, get, min, max }
}

/// The fields the search moves: the shared error model's (`pvrcnn-like`'s) growth with range,
/// centre and size errors and StarPoly noise, and the StarPoly noise of `gt-box` (whose box is
/// the annotation and has no error to fit). The scene's sensor and labelling are not moved:
/// they are physical models with their own sources (`docs/perception-models.md`).
pub const KNOBS: [Knob; 13] = [
    knob("pvrcnn-like", "range_growth", |p| p.range_growth, (0.0, 0.08)),
    knob("pvrcnn-like", "box.range_sd", |p| p.bbox.range_sd, (0.0, 0.15)),
    knob("pvrcnn-like", "box.across_sd", |p| p.bbox.across_sd, (0.0, 0.1)),
    knob("pvrcnn-like", "box.heading_sd", |p| p.bbox.heading_sd, (0.0, 0.05)),
    knob("pvrcnn-like", "box.length_bias", |p| p.bbox.length_bias, (-0.1, 0.2)),
    knob("pvrcnn-like", "box.width_bias", |p| p.bbox.width_bias, (-0.1, 0.2)),
    knob("pvrcnn-like", "starpoly.visible_sd", |p| p.starpoly.visible_sd, (0.0, 0.08)),
    knob("pvrcnn-like", "starpoly.occluded_sd", |p| p.starpoly.occluded_sd, (0.0, 0.3)),
    knob("pvrcnn-like", "starpoly.bias", |p| p.starpoly.bias, (-0.05, 0.1)),
    knob("gt-box", "range_growth", |p| p.range_growth, (0.0, 0.08)),
    knob("gt-box", "starpoly.visible_sd", |p| p.starpoly.visible_sd, (0.0, 0.08)),
    knob("gt-box", "starpoly.occluded_sd", |p| p.starpoly.occluded_sd, (0.0, 0.3)),
    knob("gt-box", "starpoly.bias", |p| p.starpoly.bias, (-0.05, 0.1)),
];

/// A cell counts as missed by its distance from the paper's value beyond this share of it
/// (inside the calibration's 25%, so the search aims a little tighter than the checks).
const SLACK: f64 = 0.18;

/// The weight of the prior: a knob moved across its whole range costs this much, a tenth of
/// the way 1/100 of it. Table 2's cells cannot tell random error from fixed error (both raise
/// mSDE alike), so a fit on them alone trades one for the other freely: unpenalised, it drove
/// `box.range_sd` to 0 once the new components were on. The prior holds each knob near its
/// a priori value (the presets as read) unless the cells need it moved: a penalised fit, whose
/// prior is named and whose weight is this one number, chosen before the fit so that a tenth
/// of a range costs about what one cell 1% outside the slack does.
const PRIOR_WEIGHT: f64 = 1.0;

/// The prior's cost of `point` against `start` in `bounds`: [`PRIOR_WEIGHT`] times the sum of
/// each knob's squared move as a share of its range.
pub fn prior(point: &[f64], start: &[f64], bounds: &[(f64, f64)]) -> f64 {
    let moved = point.iter().zip(start).zip(bounds);
    PRIOR_WEIGHT * moved.map(|((x, x0), (lo, hi))| ((x - x0) / (hi - lo)).powi(2)).sum::<f64>()
}

/// The fitted rows of [`TABLE2`]: every one but the CVC ones, which are held out.
fn fitted_rows() -> Vec<usize> {
    (0..TABLE2.len()).filter(|&k| TABLE2[k].shape != ShapeKind::Cvc).collect()
}

/// The search's loss of one point from its fitted rows' cells (in [`fitted_rows`]'s order):
/// each cell's relative distance from the paper beyond [`SLACK`], plus, per bucket, how far
/// `pvrcnn-like`'s StarPoly fails to stay below its box (relative to the box). A missing cell
/// costs 1.
pub fn loss(cells: &[Cells]) -> f64 {
    let rows = fitted_rows();
    let mut loss = 0.0;
    for (cells, &k) in cells.iter().zip(&rows) {
        for ((ours, _), paper) in cells.iter().zip(TABLE2[k].msde) {
            loss += ours.map_or(1.0, |v| ((v - paper).abs() / paper - SLACK).max(0.0));
        }
    }
    let row = |preset: &str, shape: ShapeKind| {
        rows.iter().position(|&k| TABLE2[k].preset == preset && TABLE2[k].shape == shape)
    };
    if let (Some(star), Some(bbox)) =
        (row("pvrcnn-like", ShapeKind::StarpolyOracle), row("pvrcnn-like", ShapeKind::Box))
    {
        for ((s, _), (b, _)) in cells[star].iter().zip(&cells[bbox]) {
            if let (Some(s), Some(b)) = (s, b) {
                loss += ((s - b) / b).max(0.0);
            }
        }
    }
    loss
}

/// A seeded local random search from `start` within `bounds`: each step moves one to three
/// coordinates by a normal of a tenth of their range (clamped), and keeps the point when its
/// loss is lower. Returns the loss of every step's candidate and the best point.
pub fn minimise(
    start: &[f64],
    bounds: &[(f64, f64)],
    iterations: u64,
    seed: u64,
    mut loss: impl FnMut(&[f64]) -> Result<f64, RunError>,
) -> Result<(Vec<f64>, f64, Vec<f64>), RunError> {
    let mut rng = draw::stream(seed, 0, "calibration-search");
    let mut best = start.to_vec();
    let mut best_loss = loss(&best)?;
    let mut trail = Vec::with_capacity(iterations as usize);
    for _ in 0..iterations {
        let mut candidate = best.clone();
        let moves = 1 + (draw::unit(&mut rng) * 3.0) as usize;
        for _ in 0..moves {
            let k = ((draw::unit(&mut rng) * bounds.len() as f64) as usize).min(bounds.len() - 1);
            let (lo, hi) = bounds[k];
            let step = draw::standard_normal(&mut rng) * 0.1 * (hi - lo);
            candidate[k] = (candidate[k] + step).clamp(lo, hi);
        }
        let l = loss(&candidate)?;
        trail.push(l);
        if l < best_loss {
            (best, best_loss) = (candidate, l);
        }
    }
    Ok((best, best_loss, trail))
}

/// What the search found.
#[derive(Clone, Debug, PartialEq)]
pub struct Search {
    /// The search's seed.
    pub seed: u64,
    /// The starting point (the presets as read) and its loss.
    pub start: (Vec<f64>, f64),
    /// The best point and its loss.
    pub best: (Vec<f64>, f64),
    /// Every candidate's loss, in order.
    pub trail: Vec<f64>,
    /// The fitted cells at the best point.
    pub cells: Vec<Cells>,
}

/// The presets the fitted rows name, with `point`'s values of [`KNOBS`] set.
fn presets_at(file: &ScenarioFile, point: &[f64]) -> Result<ScenarioFile, RunError> {
    let mut file = file.clone();
    for preset in ["pvrcnn-like", "gt-box"] {
        let mut p: Preset = file.read_preset(preset)?;
        for (knob, value) in KNOBS.iter().zip(point) {
            if knob.preset == preset {
                p = p.with_number(knob.field, *value);
            }
        }
        p.params(Draw::Lower)?;
        file = file.with_preset(preset, p);
    }
    Ok(file)
}

/// The fitted rows' cells of `file` at its own seed.
fn fitted_cells(file: &ScenarioFile, episodes: Option<u64>) -> Result<Vec<Cells>, RunError> {
    let configurations: Vec<Configuration> = fitted_rows()
        .iter()
        .map(|&k| Configuration { preset: TABLE2[k].preset.to_owned(), shape: TABLE2[k].shape })
        .collect();
    let study = plain_study(file, &configurations, episodes, None)?;
    Ok(study.results.iter().map(cells).collect())
}

/// Search [`KNOBS`] for `iterations` steps from the presets `file` reads, scoring each point
/// by [`loss`] at the file's seed.
pub fn search(
    file: &ScenarioFile,
    episodes: Option<u64>,
    iterations: u64,
    seed: u64,
) -> Result<Search, RunError> {
    let start: Vec<f64> = KNOBS
        .iter()
        .map(|knob| Ok((knob.get)(&file.read_preset(knob.preset)?.params(Draw::Lower)?)))
        .collect::<Result<_, RunError>>()?;
    let bounds: Vec<(f64, f64)> = KNOBS.iter().map(|k| (k.min, k.max)).collect();
    let evaluate = |point: &[f64]| -> Result<f64, RunError> {
        let cells = fitted_cells(&presets_at(file, point)?, episodes)?;
        Ok(loss(&cells) + prior(point, &start, &bounds))
    };
    let start_loss = evaluate(&start)?;
    let (best, best_loss, trail) = minimise(&start, &bounds, iterations, seed, evaluate)?;
    let cells = fitted_cells(&presets_at(file, &best)?, episodes)?;
    Ok(Search { seed, start: (start, start_loss), best: (best, best_loss), trail, cells })
}

impl Search {
    /// The report, Markdown.
    pub fn render(&self, scenario: &str, episodes: u64) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "# Calibration of the perception models: the parameter search\n");
        let _ = writeln!(
            s,
            "`egolab calibrate {scenario} --search {} --search-seed {}` ({episodes} episodes, the file's seed). Loss: each fitted Table 2 cell's relative distance from the paper beyond {:.0}%, plus StarPoly above box, plus the prior ({PRIOR_WEIGHT} x the sum of each field's squared move as a share of its range). Start {:.4}, best {:.4}.\n",
            self.trail.len(),
            self.seed,
            100.0 * SLACK,
            self.start.1,
            self.best.1
        );
        let _ = writeln!(s, "| preset | field | range | start | best |");
        let _ = writeln!(s, "|---|---|---|---:|---:|");
        for (k, knob) in KNOBS.iter().enumerate() {
            let _ = writeln!(
                s,
                "| {} | {} | [{}, {}] | {:.4} | {:.4} |",
                knob.preset, knob.field, knob.min, knob.max, self.start.0[k], self.best.0[k]
            );
        }
        let _ = writeln!(s, "\nFitted cells at the best point (ours / paper):\n");
        let _ = writeln!(s, "| representation | [0, 5) m | [5, 10) m | [10, 20) m | [20, 40) m |");
        let _ = writeln!(s, "|---|---:|---:|---:|---:|");
        for (cells, &k) in self.cells.iter().zip(&fitted_rows()) {
            let row = &TABLE2[k];
            let text: Vec<String> = (0..4)
                .map(|b| match cells[b].0 {
                    Some(v) => format!("{v:.3} / {:.3}", row.msde[b]),
                    None => format!("none / {:.3} ({})", row.msde[b], bucket_name(b)),
                })
                .collect();
            let _ =
                writeln!(s, "| {} {} | {} |", row.preset, shape_name(row.shape), text.join(" | "));
        }
        let trail: Vec<String> = self.trail.iter().map(|l| format!("{l:.4}")).collect();
        let _ = writeln!(s, "\nEach candidate's loss, in order: {}.", trail.join(", "));
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_search_descends_stays_in_bounds_and_repeats_itself() {
        // A quadratic bowl at (0.3, -0.2) inside [0, 1] x [-1, 1], from (0.9, 0.9): 300 steps
        // must more than halve the loss, never leave the box, and give the same trail again.
        let bowl = |p: &[f64]| Ok((p[0] - 0.3).powi(2) + (p[1] + 0.2).powi(2));
        let bounds = [(0.0, 1.0), (-1.0, 1.0)];
        let run = || minimise(&[0.9, 0.9], &bounds, 300, 7, bowl).unwrap();
        let (best, best_loss, trail) = run();
        let start_loss = 0.6f64.powi(2) + 1.1f64.powi(2);
        assert!(best_loss < start_loss / 10.0, "{best_loss}");
        assert!(best.iter().zip(&bounds).all(|(v, (lo, hi))| lo <= v && v <= hi));
        assert_eq!(trail.len(), 300);
        assert_eq!(run().2, trail);
    }

    #[test]
    fn the_loss_is_zero_on_the_papers_cells_and_counts_each_miss() {
        // The paper's own fitted cells cost nothing; one cell 30% high costs 0.30 - 0.18.
        let paper: Vec<Cells> =
            fitted_rows().iter().map(|&k| TABLE2[k].msde.map(|v| (Some(v), 10))).collect();
        assert_eq!(loss(&paper), 0.0);
        let mut high = paper.clone();
        high[0][1].0 = Some(TABLE2[fitted_rows()[0]].msde[1] * 1.3);
        assert!((loss(&high) - 0.12).abs() < 1e-12, "{}", loss(&high));
    }

    #[test]
    fn the_prior_costs_the_squared_share_of_each_range_moved() {
        // Moving the first of two knobs by half its range [0, 2] (by 1) and the second by a
        // tenth of its range [-1, 1] (by 0.2) costs 0.5^2 + 0.1^2 = 0.26; standing still, 0.
        let bounds = [(0.0, 2.0), (-1.0, 1.0)];
        let start = [0.5, 0.0];
        assert_eq!(prior(&start, &start, &bounds), 0.0);
        let cost = prior(&[1.5, -0.2], &start, &bounds);
        assert!((cost - PRIOR_WEIGHT * 0.26).abs() < 1e-12, "{cost}");
    }

    #[test]
    fn every_knob_is_read_and_lies_in_its_bounds_at_the_shipped_presets() {
        for knob in KNOBS {
            let p = Preset::built_in(knob.preset).unwrap().params(Draw::Lower).unwrap();
            let v = (knob.get)(&p);
            assert!(knob.min <= v && v <= knob.max, "{}.{} = {v}", knob.preset, knob.field);
        }
    }
}
