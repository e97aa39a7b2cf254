//! `numpy.interp`, whose handling of repeated sample points the devkits' curves rely on: a
//! precision-recall curve repeats a recall at every false positive.

/// `numpy.interp(x, xp, fp, left, right)` for `xp` non-decreasing: below `xp[0]`, `left`
/// (default `fp[0]`); above the last, `right` (default the last `fp`); else, with `j` the
/// last index where `xp[j] <= x`, `fp[j]` when `xp[j] == x` (so a repeated sample point gives
/// the last of its values) or `j` is the last index, and the straight line from `j` to
/// `j + 1` between.
pub fn interp(
    x: &[f64],
    xp: &[f64],
    fp: &[f64],
    left: Option<f64>,
    right: Option<f64>,
) -> Vec<f64> {
    assert!(!xp.is_empty() && xp.len() == fp.len(), "interp needs matching, non-empty samples");
    let n = xp.len();
    let (left, right) = (left.unwrap_or(fp[0]), right.unwrap_or(fp[n - 1]));
    x.iter()
        .map(|&x| {
            if x < xp[0] {
                return left;
            }
            if x > xp[n - 1] {
                return right;
            }
            let j = xp.partition_point(|v| *v <= x) - 1;
            if j == n - 1 || xp[j] == x {
                fp[j]
            } else {
                let slope = (fp[j + 1] - fp[j]) / (xp[j + 1] - xp[j]);
                slope * (x - xp[j]) + fp[j]
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::interp;

    /// Values from numpy 2.3.5: `np.interp([0, 0.25, 0.5, 0.75, 1, 1.5], [0, 0.5, 0.5, 1],
    /// [1, 0.8, 0.6, 0.2], right=0)` is `[1, 0.9, 0.6, 0.4, 0.2, 0]`: at the repeated 0.5 the
    /// last value, 0.6, and the line from it to 0.2 after.
    #[test]
    fn repeated_points_take_the_last_value() {
        let got = interp(
            &[0.0, 0.25, 0.5, 0.75, 1.0, 1.5],
            &[0.0, 0.5, 0.5, 1.0],
            &[1.0, 0.8, 0.6, 0.2],
            None,
            Some(0.0),
        );
        let want = [1.0, 0.9, 0.6, 0.4, 0.2, 0.0];
        for (g, w) in got.iter().zip(want) {
            assert!((g - w).abs() < 1e-15, "{got:?}");
        }
        // Below the first point, `left` (default the first value).
        assert_eq!(interp(&[-1.0], &[0.0, 1.0], &[3.0, 4.0], None, None), [3.0]);
        assert_eq!(interp(&[2.0], &[0.0, 1.0], &[3.0, 4.0], None, None), [4.0]);
    }
}
