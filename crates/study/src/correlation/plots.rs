//! The report's figures, drawn with plotters into PNG (through `image`) and SVG, with an
//! embedded DejaVu Sans so that no system font is needed and the pixels are the same on every
//! machine.

use super::breakdown::NEAR_M;
use super::report::ReportError;
use super::tables::Tables;
use super::{BETAS, DELTAS, Histogram, PRESETS, SHAPES, Study, shape_name};
use egolab_scenario::BUCKETS;
use egolab_scenario::ShapeKind;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::sync::Once;

/// One figure in both formats.
pub struct Figure {
    /// The file stem.
    pub name: &'static str,
    /// What it shows (the report's caption and the image's alt text).
    pub caption: String,
    /// PNG bytes.
    pub png: Vec<u8>,
    /// SVG text.
    pub svg: String,
}

const FONT: &str = "sans-serif";
const COLOURS: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
];

/// A drawing error of plotters, whose type depends on the backend, as its message.
type Drawn<T> = std::result::Result<T, String>;

fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The bytes are a valid TrueType font shipped by the dejavu crate.
        let _ = plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular());
    });
}

/// A line: its legend label, colour index and points.
struct Line {
    label: String,
    colour: usize,
    points: Vec<(f64, f64)>,
}

/// One panel: title, axis labels, ranges, lines.
struct Panel {
    title: String,
    x_label: &'static str,
    y_label: &'static str,
    x: (f64, f64),
    y: (f64, f64),
    lines: Vec<Line>,
    /// Bars (x from, x to, height) drawn under the lines.
    bars: Vec<(f64, f64, f64)>,
}

fn draw_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, panel: &Panel) -> Drawn<()>
where
    DB::ErrorType: 'static,
{
    let e = |err: DrawingAreaErrorKind<DB::ErrorType>| err.to_string();
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.title, (FONT, 20))
        .margin(12)
        .x_label_area_size(42)
        .y_label_area_size(56)
        .build_cartesian_2d(panel.x.0..panel.x.1, panel.y.0..panel.y.1)
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc(panel.x_label)
        .y_desc(panel.y_label)
        .label_style((FONT, 14))
        .axis_desc_style((FONT, 15))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(e)?;
    if !panel.bars.is_empty() {
        chart
            .draw_series(panel.bars.iter().map(|&(x0, x1, h)| {
                Rectangle::new([(x0, 0.0), (x1, h)], COLOURS[0].mix(0.5).filled())
            }))
            .map_err(e)?;
    }
    for line in &panel.lines {
        let colour = COLOURS[line.colour % COLOURS.len()];
        let style = ShapeStyle { color: colour.to_rgba(), filled: false, stroke_width: 2 };
        chart
            .draw_series(LineSeries::new(line.points.iter().copied(), style))
            .map_err(e)?
            .label(&line.label)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], style));
        chart
            .draw_series(line.points.iter().map(|&p| Circle::new(p, 3, colour.filled())))
            .map_err(e)?;
    }
    if panel.lines.iter().any(|l| !l.label.is_empty()) {
        chart
            .configure_series_labels()
            .label_font((FONT, 13))
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(180, 180, 180))
            .position(legend_corner(panel))
            .draw()
            .map_err(e)?;
    }
    Ok(())
}

/// The corner of the panel whose third (in x and in y) holds the fewest points, where the
/// legend hides the least.
fn legend_corner(panel: &Panel) -> SeriesLabelPosition {
    let (x0, x1, y0, y1) = (panel.x.0, panel.x.1, panel.y.0, panel.y.1);
    let count = |right: bool, top: bool| {
        panel
            .lines
            .iter()
            .flat_map(|l| &l.points)
            .filter(|(x, y)| {
                let (u, v) = ((x - x0) / (x1 - x0), (y - y0) / (y1 - y0));
                (if right { u > 0.6 } else { u < 0.4 }) && (if top { v > 0.55 } else { v < 0.45 })
            })
            .count()
    };
    [
        (SeriesLabelPosition::UpperRight, count(true, true)),
        (SeriesLabelPosition::LowerRight, count(true, false)),
        (SeriesLabelPosition::UpperLeft, count(false, true)),
        (SeriesLabelPosition::LowerLeft, count(false, false)),
    ]
    .into_iter()
    .min_by_key(|(_, n)| *n)
    .map_or(SeriesLabelPosition::UpperRight, |(corner, _)| corner)
}

fn render(
    name: &'static str,
    caption: String,
    grid: (usize, usize),
    panels: &[Panel],
) -> Result<Figure, ReportError> {
    register_font();
    let drawing = |message: String| ReportError::Draw { figure: name, message };
    let size = (grid.1 as u32 * 480, grid.0 as u32 * 360);
    let mut pixels = vec![0u8; (size.0 * size.1 * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut pixels, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| drawing(e.to_string()))?;
        for (area, panel) in root.split_evenly(grid).iter().zip(panels) {
            draw_panel(area, panel).map_err(drawing)?;
        }
        root.present().map_err(|e| drawing(e.to_string()))?;
    }
    let mut png = Vec::new();
    image::ImageEncoder::write_image(
        image::codecs::png::PngEncoder::new(&mut png),
        &pixels,
        size.0,
        size.1,
        image::ExtendedColorType::Rgb8,
    )
    .map_err(|source| ReportError::Png { figure: name, source })?;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| drawing(e.to_string()))?;
        for (area, panel) in root.split_evenly(grid).iter().zip(panels) {
            draw_panel(area, panel).map_err(drawing)?;
        }
        root.present().map_err(|e| drawing(e.to_string()))?;
    }
    Ok(Figure { name, caption, png, svg })
}

/// A y range that holds `values` with a margin, from 0 when all are non-negative and
/// `floor_zero`.
fn y_range(values: impl Iterator<Item = f64>, floor_zero: bool) -> (f64, f64) {
    let (lo, hi) =
        values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| (lo.min(v), hi.max(v)));
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let lo = if floor_zero && lo >= 0.0 { 0.0 } else { lo };
    let pad = ((hi - lo) * 0.1).max(1e-3);
    (if floor_zero && lo == 0.0 { 0.0 } else { lo - pad }, hi + pad)
}

fn lines_range(lines: &[Line], floor_zero: bool) -> (f64, f64) {
    y_range(lines.iter().flat_map(|l| l.points.iter().map(|p| p.1)), floor_zero)
}

fn points(values: impl Iterator<Item = (f64, Option<f64>)>) -> Vec<(f64, f64)> {
    values.filter_map(|(x, y)| y.map(|y| (x, y))).collect()
}

/// Every figure of the report.
pub fn figures(study: &Study, tables: &Tables) -> Result<Vec<Figure>, ReportError> {
    let t_max = tables.curve.last().map_or(1.0, |p| p.t_s.max(1.0));
    let mut out = vec![fig3(study, tables, t_max)?, fig6(study, tables)?];
    out.extend(fig7(study, tables, t_max)?);
    out.extend(fig4(study, tables, t_max)?);
    out.extend(sweeps(study, tables)?);
    out.push(histogram(study)?);
    Ok(out)
}

/// The box representations' configurations, one per preset of [`PRESETS`] that has one: (its
/// index, the preset).
fn boxes_by_preset(study: &Study) -> Vec<(usize, &'static str)> {
    PRESETS
        .iter()
        .filter_map(|p| {
            study
                .configurations
                .iter()
                .position(|c| c.preset == *p && c.shape == ShapeKind::Box)
                .map(|i| (i, *p))
        })
        .collect()
}

/// Fig. 3: CDA, mIoU and mSDE@t of the primary configuration over t.
fn fig3(study: &Study, tables: &Tables, t_max: f64) -> Result<Figure, ReportError> {
    let primary = study.configurations[0].name();
    let cda = vec![Line {
        label: "CDA".into(),
        colour: 0,
        points: points(tables.curve.iter().map(|p| (p.t_s, p.sums.cda()))),
    }];
    let mut miou = vec![Line {
        label: "IoU vs true outline".into(),
        colour: 1,
        points: points(tables.curve.iter().map(|p| (p.t_s, p.sums.miou()))),
    }];
    if tables.curve.iter().any(|p| p.box_sums.is_some()) {
        miou.push(Line {
            label: "box IoU".into(),
            colour: 4,
            points: points(tables.curve.iter().map(|p| (p.t_s, p.box_sums.and_then(|s| s.miou())))),
        });
    }
    let msde = vec![Line {
        label: "mSDE@t".into(),
        colour: 2,
        points: points(tables.curve.iter().map(|p| (p.t_s, p.sums.msde()))),
    }];
    let panel = |title: &str, y_label, lines: Vec<Line>, floor| Panel {
        title: title.to_owned(),
        x_label: "t (s)",
        y_label,
        x: (0.0, t_max),
        y: lines_range(&lines, floor),
        lines,
        bars: vec![],
    };
    render(
        "fig3",
        format!(
            "Fig. 3 ({primary}): CDA(t), mIoU(t) and mSDE@t over the TP, FP and FN collision cases at each time t ahead."
        ),
        (1, 3),
        &[
            panel("Collision detection accuracy", "CDA", cda, true),
            panel("Mean IoU of the cases", "mIoU", miou, false),
            panel("Mean SDE@t of the cases", "mSDE@t (m)", msde, true),
        ],
    )
}

/// Fig. 6: SDE-AP and IoU-AP by distance bucket of each preset's boxes.
fn fig6(study: &Study, tables: &Tables) -> Result<Figure, ReportError> {
    let mids: Vec<f64> = BUCKETS.iter().map(|[lo, hi]| (lo + hi) / 2.0).collect();
    let ap_lines = |f: &dyn Fn(&egolab_metrics::BucketAp) -> Option<f64>| -> Vec<Line> {
        boxes_by_preset(study)
            .into_iter()
            .enumerate()
            .map(|(k, (i, p))| Line {
                label: p.to_owned(),
                colour: k,
                points: points(
                    tables.reports[i].buckets.iter().zip(&mids).map(|(b, m)| (*m, f(b))),
                ),
            })
            .collect()
    };
    let bucket_panel = |title: &str, y_label, lines: Vec<Line>| Panel {
        title: title.to_owned(),
        x_label: "distance bucket centre (m)",
        y_label,
        x: (0.0, 40.0),
        y: (0.0, 1.05),
        lines,
        bars: vec![],
    };
    render(
        "fig6_ap_by_distance",
        "Fig. 6: SDE-AP and IoU-AP of each detector's boxes by distance bucket ([0, 5), [5, 10), [10, 20), [20, 40) m, plotted at their centres).".into(),
        (1, 2),
        &[
            bucket_panel("SDE-AP by distance", "SDE-AP", ap_lines(&|b| b.sde_ap)),
            bucket_panel("IoU-AP by distance", "IoU-AP", ap_lines(&|b| b.iou_ap)),
        ],
    )
}

/// Fig. 7-8: SDE-APD@t of each representation, a panel per preset (none without one).
fn fig7(study: &Study, tables: &Tables, t_max: f64) -> Result<Option<Figure>, ReportError> {
    let panels = shape_panels(study, "SDE-APD@t", t_max, &|i| tables.sde_apd_by_t(i));
    if panels.is_empty() {
        return Ok(None);
    }
    render(
        "fig7_sde_apd_by_t",
        "Fig. 7-8: SDE-APD@t of box, CVC and StarPoly (learned and oracle) for each detector preset.".into(),
        grid(panels.len()),
        &panels,
    )
    .map(Some)
}

/// Fig. 4: mSDE@t of the objects within [`NEAR_M`] of the ego at t = 0, a panel per preset
/// (none without one), up to the curves' horizon.
fn fig4(study: &Study, tables: &Tables, t_max: f64) -> Result<Option<Figure>, ReportError> {
    let near = |i: usize| -> Vec<(f64, Option<f64>)> {
        study.results[i]
            .near
            .iter()
            .filter(|(t, _)| tables.horizon.is_none_or(|h| t.seconds() <= h))
            .map(|(t, &(sum, n))| (t.seconds(), (n > 0).then(|| sum / n as f64)))
            .collect()
    };
    let panels = shape_panels(study, "mSDE@t (m)", t_max, &near);
    if panels.is_empty() {
        return Ok(None);
    }
    render(
        "fig4_near_msde_by_t",
        format!("Fig. 4: mSDE@t of box, CVC and StarPoly (learned and oracle) over the objects within {NEAR_M} m of the ego at t = 0, for each detector preset."),
        grid(panels.len()),
        &panels,
    )
    .map(Some)
}

/// Rows and columns for `n` panels, at most three a row.
fn grid(n: usize) -> (usize, usize) {
    let cols = n.min(3);
    (n.div_ceil(cols), cols)
}

/// A panel per preset of [`PRESETS`] with a line per representation (box, CVC, StarPoly) the
/// study has, each `series` of its configuration's index over t.
fn shape_panels(
    study: &Study,
    y_label: &'static str,
    t_max: f64,
    series: &dyn Fn(usize) -> Vec<(f64, Option<f64>)>,
) -> Vec<Panel> {
    let mut panels = Vec::new();
    for preset in PRESETS {
        let lines: Vec<Line> = SHAPES
            .iter()
            .enumerate()
            .filter_map(|(k, shape)| {
                study
                    .configurations
                    .iter()
                    .position(|c| c.preset == preset && c.shape == *shape)
                    .map(|i| Line {
                        label: shape_name(*shape).to_owned(),
                        colour: k,
                        points: points(series(i).into_iter()),
                    })
            })
            .collect();
        if lines.is_empty() {
            continue;
        }
        panels.push(Panel {
            title: preset.to_owned(),
            x_label: "t (s)",
            y_label,
            x: (0.0, t_max),
            y: lines_range(&lines, false),
            lines,
            bars: vec![],
        });
    }
    panels
}

/// The supplement's sweeps: SDE-APD of each preset's boxes by delta and by beta (none without
/// a box representation).
fn sweeps(study: &Study, tables: &Tables) -> Result<Option<Figure>, ReportError> {
    let sweep_lines = |which: usize, xs: &[f64]| -> Vec<Line> {
        boxes_by_preset(study)
            .into_iter()
            .enumerate()
            .filter_map(|(k, (i, p))| {
                tables.sweeps[i].as_ref().map(|swept| Line {
                    label: p.to_owned(),
                    colour: k,
                    points: points(
                        xs.iter()
                            .zip(if which == 0 { &swept.delta } else { &swept.beta })
                            .map(|(x, r)| (*x, r.sde_apd)),
                    ),
                })
            })
            .collect()
    };
    let (dl, bl) = (sweep_lines(0, &DELTAS), sweep_lines(1, &BETAS));
    if dl.is_empty() {
        return Ok(None);
    }
    render(
            "fig_sweeps",
            "Supplement: SDE-APD of each detector's boxes against the SDE threshold delta (beta = 3) and the distance exponent beta (delta = 0.2 m); beta = 0 is SDE-AP.".into(),
            (1, 2),
            &[
                Panel { title: "SDE-APD by delta".into(), x_label: "delta (m)", y_label: "SDE-APD", x: (0.05, 0.35), y: lines_range(&dl, false), lines: dl, bars: vec![] },
                Panel { title: "SDE-APD by beta".into(), x_label: "beta", y_label: "SDE-APD", x: (-0.2, 3.2), y: lines_range(&bl, false), lines: bl, bars: vec![] },
            ],
        )
    .map(Some)
}

/// The signed SDE_lat and SDE_lon histogram of the primary configuration at t = 0.
fn histogram(study: &Study) -> Result<Figure, ReportError> {
    let primary = study.configurations[0].name();
    let edges = Histogram::edges();
    let h = &study.results[0].histogram;
    let total: u64 = h.lat.iter().sum::<u64>().max(1);
    let bars = |counts: &[u64]| -> Vec<(f64, f64, f64)> {
        counts
            .iter()
            .enumerate()
            .map(|(i, n)| (edges[i], edges[i + 1], *n as f64 / total as f64))
            .collect()
    };
    let (lat, lon) = (bars(&h.lat), bars(&h.lon));
    let top = lat.iter().chain(&lon).map(|b| b.2).fold(0.0, f64::max) * 1.1 + 1e-3;
    let x = (edges[0], *edges.last().expect("edges"));
    render(
        "fig_sde_histogram",
        format!(
            "Signed SDE_lat and SDE_lon at t = 0 ({primary}), share of pairs per {} m bin; positive: the prediction protrudes towards the ego's line; the end bins hold everything beyond.",
            Histogram::WIDTH
        ),
        (1, 2),
        &[
            Panel {
                title: "Signed SDE_lat".into(),
                x_label: "SDE_lat (m)",
                y_label: "share of pairs",
                x,
                y: (0.0, top),
                lines: vec![],
                bars: lat,
            },
            Panel {
                title: "Signed SDE_lon".into(),
                x_label: "SDE_lon (m)",
                y_label: "share of pairs",
                x,
                y: (0.0, top),
                lines: vec![],
                bars: lon,
            },
        ],
    )
}
