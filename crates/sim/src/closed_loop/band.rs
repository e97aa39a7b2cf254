//! The ego's swept path as a band along its route: which shapes are in it, how far ahead,
//! and the offset within the lane that keeps it clear of shapes beside it.

use crate::road::{Path, Projection};
use egolab_geom::Vec2;

/// A band along a path: `half_width` either side of the offset `centre`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Band {
    /// Offset of its middle from the path, metres (left positive).
    pub centre: f64,
    /// Metres.
    pub half_width: f64,
}

/// `shape`'s boundary as points at most 0.25 m apart, projected on `path`: a shape that
/// spans a band without a vertex in it is still seen in it.
pub fn project_boundary(path: &Path, shape: &[Vec2]) -> Vec<Projection> {
    let mut out = Vec::new();
    for (idx, &a) in shape.iter().enumerate() {
        let b = shape[(idx + 1) % shape.len()];
        let pieces = ((b - a).length() / 0.25).ceil().max(1.0) as usize;
        out.extend((0..pieces).map(|k| path.project(a + (b - a) * (k as f64 / pieces as f64))));
    }
    out
}

/// The nearest part of a shape (its `boundary` projected on the path) in `band`, between
/// `from` and `from + lookahead` along the path: its arc length.
pub fn first_in_band(
    boundary: &[Projection],
    from: f64,
    lookahead: f64,
    band: Band,
) -> Option<f64> {
    boundary
        .iter()
        .filter(|p| {
            (p.offset - band.centre).abs() <= band.half_width
                && p.s >= from
                && p.s <= from + lookahead
        })
        .map(|p| p.s)
        .min_by(f64::total_cmp)
}

/// The offset within `room` (either side of the path) nearest the path that keeps a band of
/// `half_width` clear of every shape (each its boundary projected on the path) beside the
/// path between `from` and `to` along it; `None` when no offset does (a shape across the
/// lane: brake instead).
pub(crate) fn clear_offset(
    boundaries: &[Vec<Projection>],
    (from, to): (f64, f64),
    room: f64,
    half_width: f64,
) -> Option<f64> {
    // 5 cm beyond the band, so that the band itself is then free of the shape.
    let clear = half_width + 0.05;
    let (mut lo, mut hi) = (-room, room);
    for boundary in boundaries {
        let near: Vec<f64> =
            boundary.iter().filter(|p| p.s >= from && p.s <= to).map(|p| p.offset).collect();
        let Some(min) = near.iter().copied().min_by(f64::total_cmp) else { continue };
        let max = near.iter().copied().max_by(f64::total_cmp).expect("not empty");
        if max < -room - half_width || min > room + half_width {
            continue;
        }
        if min + max < 0.0 {
            lo = lo.max(max + clear);
        } else {
            hi = hi.min(min - clear);
        }
    }
    (lo <= hi).then(|| 0.0_f64.clamp(lo, hi))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::road::RoadMap;

    const BAND: Band = Band { centre: 0.0, half_width: 1.0 };

    /// One straight lane `a` along +x from the origin, 100 m long, 3.5 m wide.
    fn straight_lane() -> RoadMap {
        let text = "[road]\nlanes = [{ id = \"a\", start = { x = 0, y = 0 }, width = 3.5, segments = [{ line = 100 }] }]\n[ego]\nvehicle = { type = \"sedan\" }\ndrive = { route = [\"a\"], speed = 1 }\n";
        let source = egolab_scenario::Source::new("t.toml", text);
        let file = egolab_scenario::ScenarioFile::from_source(source).unwrap();
        RoadMap::new(&file.resolve(egolab_scenario::Draw::Lower).unwrap().road)
    }

    #[test]
    fn a_shape_is_in_the_band_where_any_part_of_it_is() {
        let map = straight_lane();
        let path = map.lane("a").unwrap();
        let square = |x: f64, y: f64| {
            vec![
                Vec2::new(x, y),
                Vec2::new(x + 2.0, y),
                Vec2::new(x + 2.0, y + 2.0),
                Vec2::new(x, y + 2.0),
            ]
        };
        // A 2 m square from x = 20 whose near edge is 0.5 m left of the line: in a 1 m band.
        assert_eq!(
            first_in_band(&project_boundary(path, &square(20.0, 0.5)), 0.0, 60.0, BAND),
            Some(20.0)
        );
        // Its near edge 1.5 m left: out.
        assert_eq!(
            first_in_band(&project_boundary(path, &square(20.0, 1.5)), 0.0, 60.0, BAND),
            None
        );
        // Behind the front, or beyond the lookahead: out.
        assert_eq!(
            first_in_band(&project_boundary(path, &square(20.0, 0.5)), 25.0, 60.0, BAND),
            None
        );
        assert_eq!(
            first_in_band(&project_boundary(path, &square(20.0, 0.5)), 0.0, 10.0, BAND),
            None
        );
        // A long thin shape across the band, no vertex in it: found on its edge at x = 30.
        let across = vec![
            Vec2::new(30.0, -5.0),
            Vec2::new(30.2, -5.0),
            Vec2::new(30.2, 5.0),
            Vec2::new(30.0, 5.0),
        ];
        assert_eq!(first_in_band(&project_boundary(path, &across), 0.0, 60.0, BAND), Some(30.0));
    }

    #[test]
    fn the_planner_nudges_to_the_offset_nearest_the_centre_that_clears_every_shape() {
        let map = straight_lane();
        let path = map.lane("a").unwrap();
        let rect = |y0: f64, y1: f64| {
            vec![Vec2::new(20.0, y0), Vec2::new(25.0, y0), Vec2::new(25.0, y1), Vec2::new(20.0, y1)]
        };
        // A shape on the right reaching to y = -0.6, a band of half-width 1: the ego must be at
        // least at -0.6 + 1 + 0.05 = 0.45, within a room of 0.8.
        let right = rect(-3.0, -0.6);
        let offset =
            clear_offset(&[project_boundary(path, &right)], (0.0, 60.0), 0.8, 1.0).unwrap();
        assert!((offset - 0.45).abs() < 1e-9, "{offset}");
        // With a shape on the left from y = 1.3 too: at most 1.3 - 1.05 = 0.25: no offset fits.
        let left = rect(1.3, 3.0);
        assert_eq!(
            clear_offset(
                &[project_boundary(path, &right), project_boundary(path, &left)],
                (0.0, 60.0),
                0.8,
                1.0
            ),
            None
        );
        // A shape far to the side, or out of reach along the path, leaves the centre.
        let far = rect(-5.0, -3.0);
        assert_eq!(clear_offset(&[project_boundary(path, &far)], (0.0, 60.0), 0.8, 1.0), Some(0.0));
        assert_eq!(
            clear_offset(&[project_boundary(path, &right)], (30.0, 60.0), 0.8, 1.0),
            Some(0.0)
        );
        // No room to nudge: none.
        assert_eq!(clear_offset(&[project_boundary(path, &right)], (0.0, 60.0), 0.0, 1.0), None);
    }
}
