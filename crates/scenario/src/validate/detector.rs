//! A detector preset's checks.

use super::Check;
use crate::error::FieldProblem;
use crate::perception::DetectorParams;

/// Every problem in a detector preset (paths inside the preset file).
pub(crate) fn detector(params: &DetectorParams) -> Vec<FieldProblem> {
    let mut check = Check::default();
    check.positive("scale", params.scale);
    check.non_negative("range_growth", params.range_growth);
    if params.points_full < 1.0 {
        check.fail("points_full", format!("must be at least 1, found {}", params.points_full));
    }
    let b = params.bbox;
    for (field, value) in [
        ("box.range_sd", b.range_sd),
        ("box.across_sd", b.across_sd),
        ("box.angular_sd", b.angular_sd),
        ("box.heading_sd", b.heading_sd),
        ("box.heading_tail_sd", b.heading_tail_sd),
        ("miss.points_half", params.miss.points_half),
        ("box.length_sd", b.length_sd),
        ("box.width_sd", b.width_sd),
        ("false_positives.per_frame", params.false_positives.per_frame),
        ("score.noise_sd", params.score.noise_sd),
        ("score.error_weight", params.score.error_weight),
        ("starpoly.visible_sd", params.starpoly.visible_sd),
        ("starpoly.occluded_sd", params.starpoly.occluded_sd),
    ] {
        check.non_negative(field, value);
    }
    for (field, value) in [
        ("miss.base", params.miss.base),
        ("miss.per_m", params.miss.per_m),
        ("miss.occluded", params.miss.occluded),
        ("box.heading_tail", b.heading_tail),
        ("box.flip", b.flip),
        ("box.quarter_turn", b.quarter_turn),
        ("box.truncation", b.truncation),
        ("track.share", params.track.share),
        ("false_positives.split", params.false_positives.split),
        ("false_positives.ghost", params.false_positives.ghost),
    ] {
        if !(0.0..=1.0).contains(&value) {
            check.fail(field, format!("must be in [0, 1], found {value}"));
        }
    }
    for (field, value) in [
        ("score.base", params.score.base),
        ("score.false_positive_max", params.score.false_positive_max),
    ] {
        if !(0.05..=1.0).contains(&value) {
            check.fail(field, format!("must be in [0.05, 1], found {value}"));
        }
    }
    check.positive("box.square_aspect", b.square_aspect);
    check.positive("track.tau", params.track.tau);
    check.positive("false_positives.split_length", params.false_positives.split_length);
    if params.starpoly.correlation < 1.0 {
        check.fail(
            "starpoly.correlation",
            format!("must be at least 1 direction, found {}", params.starpoly.correlation),
        );
    }
    check.problems
}
