//! The numbers the exact geometry computes with.
//!
//! The orientation predicates are exact only while no product of coordinate differences
//! overflows or underflows (Shewchuk 1997, section 2), and areas stay finite only while
//! squares of coordinates do. Rather than an arbitrary-precision fallback, the domain is
//! limited, generously for driving data: every coordinate, size and angle is 0 or of a
//! magnitude from [`MIN_MAGNITUDE`] to [`MAX_MAGNITUDE`]. Within it differences of distinct
//! numbers stay above 2^-450 and their products above 2^-900, far from the subnormals, and
//! squares far below overflow. Constructors refuse anything else, so everything built is
//! inside it.

/// The largest magnitude, metres (or radians): a million kilometres.
pub const MAX_MAGNITUDE: f64 = 1e9;
/// The smallest magnitude other than 0 (rounding noise such as 6e-17 is well above it).
pub const MIN_MAGNITUDE: f64 = 1e-100;

/// Whether `x` is 0 or of a magnitude from [`MIN_MAGNITUDE`] to [`MAX_MAGNITUDE`].
pub fn in_range(x: f64) -> bool {
    x == 0.0 || (MIN_MAGNITUDE..=MAX_MAGNITUDE).contains(&x.abs())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_range_holds_zero_rounding_noise_and_road_sizes_but_not_the_extremes() {
        for x in [0.0, -0.0, 6.1e-17, -4.6, 1e7, 1e9, 1e-100] {
            assert!(in_range(x), "{x}");
        }
        for x in [1e308, -1e10, 1e-310, 5e-324, f64::NAN, f64::INFINITY] {
            assert!(!in_range(x), "{x}");
        }
    }
}
