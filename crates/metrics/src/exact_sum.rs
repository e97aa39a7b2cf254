//! Exact floating-point summation, so that accumulators merge to the bit.
//!
//! Source: J. R. Shewchuk, "Adaptive Precision Floating-Point Arithmetic" (1997), the
//! non-overlapping partials of Python's `math.fsum`.

/// A sum of `f64`s held exactly as non-overlapping partials: the rounded result does not
/// depend on the order of additions, so two halves merged equal the whole, bit for bit.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ExactSum {
    partials: Vec<f64>,
}

impl ExactSum {
    /// Adds `x` exactly (finite `x` only).
    pub fn add(&mut self, mut x: f64) {
        let mut kept = 0;
        for i in 0..self.partials.len() {
            let mut y = self.partials[i];
            if x.abs() < y.abs() {
                std::mem::swap(&mut x, &mut y);
            }
            let hi = x + y;
            let lo = y - (hi - x);
            if lo != 0.0 {
                self.partials[kept] = lo;
                kept += 1;
            }
            x = hi;
        }
        self.partials.truncate(kept);
        self.partials.push(x);
    }

    /// Adds everything `other` holds.
    pub fn merge(&mut self, other: &ExactSum) {
        for &p in &other.partials {
            self.add(p);
        }
    }

    /// The exact sum, correctly rounded to the nearest `f64` (as `math.fsum`).
    pub fn value(&self) -> f64 {
        let p = &self.partials;
        let Some(mut i) = p.len().checked_sub(1) else { return 0.0 };
        let mut hi = p[i];
        let mut lo = 0.0;
        while i > 0 {
            i -= 1;
            let x = hi;
            let y = p[i];
            hi = x + y;
            let yr = hi - x;
            lo = y - yr;
            if lo != 0.0 {
                break;
            }
        }
        // Round half-even across the remaining partials, as fsum does.
        if i > 0 && ((lo < 0.0 && p[i - 1] < 0.0) || (lo > 0.0 && p[i - 1] > 0.0)) {
            let y = lo * 2.0;
            let x = hi + y;
            if y == x - hi {
                hi = x;
            }
        }
        hi
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sum_is_exact_where_naive_summation_is_not() {
        // 1e16 + 1 + 1 naively is 1e16 (each 1 is lost); exactly it is 1e16 + 2.
        let mut s = ExactSum::default();
        for x in [1e16, 1.0, 1.0] {
            s.add(x);
        }
        assert_eq!(s.value(), 1e16 + 2.0);
        let mut t = ExactSum::default();
        for x in [0.1; 10] {
            t.add(x);
        }
        // math.fsum([0.1] * 10) == 1.0, while the running sum gives 0.9999999999999999.
        assert_eq!(t.value(), 1.0);
    }

    #[test]
    fn halves_merge_to_the_whole() {
        let xs: Vec<f64> = (1..200).map(|i| 1.0 / (i as f64).powi(3)).collect();
        let mut whole = ExactSum::default();
        xs.iter().for_each(|&x| whole.add(x));
        let (mut a, mut b) = (ExactSum::default(), ExactSum::default());
        xs[..77].iter().for_each(|&x| a.add(x));
        xs[77..].iter().for_each(|&x| b.add(x));
        a.merge(&b);
        assert_eq!(a.value().to_bits(), whole.value().to_bits());
    }
}
