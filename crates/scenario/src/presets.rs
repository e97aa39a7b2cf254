//! The detector presets shipped with egolab, compiled in, so that a scenario written anywhere
//! can name them (`perception.model.detector.preset = "pvrcnn-like"`). A file
//! `detectors/NAME.toml` beside the scenario still overrides a built-in one of the same name
//! (`crate::read_preset`), and a name ending in `.toml` is always a path.

/// `(name, the preset file's text)`, the files of `scenarios/detectors/`.
pub const BUILT_IN: [(&str, &str); 5] = [
    ("gt-box", include_str!("../../../scenarios/detectors/gt-box.toml")),
    ("mvf-5frame-like", include_str!("../../../scenarios/detectors/mvf-5frame-like.toml")),
    ("mvf-like", include_str!("../../../scenarios/detectors/mvf-like.toml")),
    ("pointpillars-like", include_str!("../../../scenarios/detectors/pointpillars-like.toml")),
    ("pvrcnn-like", include_str!("../../../scenarios/detectors/pvrcnn-like.toml")),
];

/// The built-in preset `name`'s text.
pub fn built_in(name: &str) -> Option<&'static str> {
    BUILT_IN.iter().find(|(n, _)| *n == name).map(|(_, text)| *text)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The compiled-in list is the shipped folder: a preset added there and not here (or the
    /// reverse) fails.
    #[test]
    fn every_shipped_preset_is_built_in_and_only_those() {
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios/detectors");
        let mut shipped: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|x| x == "toml"))
            .map(|p| p.file_stem().unwrap().to_string_lossy().into_owned())
            .collect();
        shipped.sort();
        let built: Vec<&str> = BUILT_IN.iter().map(|(n, _)| *n).collect();
        assert_eq!(shipped, built);
        for (name, text) in BUILT_IN {
            assert_eq!(std::fs::read_to_string(format!("{dir}/{name}.toml")).unwrap(), text);
        }
    }

    /// The detector presets share one error model and differ only by `scale` (and their
    /// description): a preset whose numbers drift from `pvrcnn-like`'s writes a finding in.
    #[test]
    fn every_detector_preset_is_the_shared_model_with_its_own_scale() {
        let params = |name: &str| {
            let mut p = crate::Preset::built_in(name).unwrap().params(crate::Draw::Lower).unwrap();
            let scale = p.scale;
            (p.scale, p.description) = (1.0, None);
            (p, scale)
        };
        let (shared, shared_scale) = params("pvrcnn-like");
        assert_eq!(shared_scale, 1.0);
        // Each scale is the one `egolab calibrate --fit-scales` reported, as the committed
        // report's row of the preset gives it (four decimals).
        let report = concat!(env!("CARGO_MANIFEST_DIR"), "/../../reports/preset-scales.md");
        let report = std::fs::read_to_string(report).unwrap();
        for name in ["mvf-5frame-like", "mvf-like", "pointpillars-like"] {
            let (model, scale) = params(name);
            assert_eq!(model, shared, "{name}");
            let row = report.lines().find(|l| l.contains(&format!("| {name} |"))).unwrap();
            let cells: Vec<&str> = row.split('|').map(str::trim).collect();
            assert_eq!(cells[5], format!("{scale:.4}"), "{name}: {row}");
        }
    }
}
