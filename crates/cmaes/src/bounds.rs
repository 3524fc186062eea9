//! Box bounds by a smooth, periodic genotype-to-phenotype map: the search runs unbounded and
//! every candidate handed out lies inside the box.
//!
//! The map is the linear-quadratic transformation of the reference CMA-ES implementation
//! (pycma's `BoundTransform`): the identity well inside `[lower, upper]`, a quadratic of width
//! `a` on each side that reaches the bound with zero slope, then mirrored periodically. The
//! boundary-layer width is `a = min((upper - lower) / 2, (1 + |bound|) / 20)`.

/// Lower and upper bound per coordinate. Either side may be infinite (unbounded on that side).
#[derive(Debug, Clone, PartialEq)]
pub struct Bounds {
    /// Lower bound per coordinate (`f64::NEG_INFINITY` for none).
    pub lower: Vec<f64>,
    /// Upper bound per coordinate (`f64::INFINITY` for none).
    pub upper: Vec<f64>,
}

impl Bounds {
    /// The same interval on every one of `dim` coordinates.
    pub fn uniform(dim: usize, lower: f64, upper: f64) -> Self {
        Self {
            lower: vec![lower; dim],
            upper: vec![upper; dim],
        }
    }
}

/// The precomputed map of one coordinate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct CoordinateMap {
    lower: f64,
    upper: f64,
    a_lower: f64,
    a_upper: f64,
}

impl CoordinateMap {
    pub(crate) fn new(lower: f64, upper: f64) -> Self {
        let half_width = if lower.is_finite() && upper.is_finite() {
            (upper - lower) / 2.0
        } else {
            f64::INFINITY
        };
        let a_lower = half_width.min((1.0 + lower.abs()) / 20.0);
        let a_upper = half_width.min((1.0 + upper.abs()) / 20.0);
        Self {
            lower,
            upper,
            a_lower,
            a_upper,
        }
    }

    /// Maps a genotype coordinate into `[lower, upper]`.
    pub(crate) fn apply(&self, x: f64) -> f64 {
        let lo = self.lower - self.a_lower;
        let hi = self.upper + self.a_upper;
        let x = match (self.lower.is_finite(), self.upper.is_finite()) {
            (false, false) => return x,
            (true, true) => {
                let period = 2.0 * (hi - lo);
                let mut y = (x - lo).rem_euclid(period);
                if y > hi - lo {
                    y = period - y;
                }
                lo + y
            }
            (true, false) => {
                if x < lo {
                    2.0 * lo - x
                } else {
                    x
                }
            }
            (false, true) => {
                if x > hi {
                    2.0 * hi - x
                } else {
                    x
                }
            }
        };
        let y = if self.lower.is_finite() && x < self.lower + self.a_lower {
            self.lower + (x - lo).powi(2) / (4.0 * self.a_lower)
        } else if self.upper.is_finite() && x > self.upper - self.a_upper {
            self.upper - (x - hi).powi(2) / (4.0 * self.a_upper)
        } else {
            x
        };
        // Rounding can leave y an ulp outside; the box is a promise.
        y.clamp(self.lower, self.upper)
    }

    /// A genotype that maps to `y` (clamped into the box first): the identity inside, the
    /// quadratic's inverse in the boundary layers.
    pub(crate) fn invert(&self, y: f64) -> f64 {
        let y = y.clamp(self.lower, self.upper);
        if self.lower.is_finite() && y < self.lower + self.a_lower {
            self.lower - self.a_lower + 2.0 * (self.a_lower * (y - self.lower)).sqrt()
        } else if self.upper.is_finite() && y > self.upper - self.a_upper {
            self.upper + self.a_upper - 2.0 * (self.a_upper * (self.upper - y)).sqrt()
        } else {
            y
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn identity_inside_and_continuous_at_the_joins() {
        let m = CoordinateMap::new(-1.0, 2.0);
        assert_eq!(m.apply(0.5), 0.5);
        let a_lower = 0.1; // (1 + 1) / 20
        let a_upper = 0.15; // (1 + 2) / 20
        for join in [-1.0 + a_lower, -1.0 - a_lower, 2.0 - a_upper, 2.0 + a_upper] {
            let below = m.apply(join - 1e-9);
            let above = m.apply(join + 1e-9);
            assert!(
                (below - above).abs() < 1e-8,
                "jump at {join}: {below} vs {above}"
            );
        }
        assert!((m.apply(-1.1) - (-1.0)).abs() < 1e-15);
        assert!((m.apply(2.15) - 2.0).abs() < 1e-15);
    }

    #[test]
    fn periodic_and_always_inside() {
        let m = CoordinateMap::new(0.0, 1.0);
        let period = 2.0 * (1.0 + 0.05 + 0.1);
        for k in -2000..2000 {
            let x = f64::from(k) * 0.0137;
            let y = m.apply(x);
            assert!((0.0..=1.0).contains(&y), "{x} -> {y}");
            assert!((m.apply(x + period) - y).abs() < 1e-9);
        }
    }

    #[test]
    fn invert_is_a_right_inverse() {
        let m = CoordinateMap::new(-0.5, 0.25);
        for k in 0..=1000 {
            let y = -0.5 + 0.75 * f64::from(k) / 1000.0;
            assert!((m.apply(m.invert(y)) - y).abs() < 1e-12, "{y}");
        }
        assert_eq!(m.invert(5.0), m.invert(0.25));
    }

    #[test]
    fn one_sided_bounds_hold() {
        let lower_only = CoordinateMap::new(3.0, f64::INFINITY);
        let upper_only = CoordinateMap::new(f64::NEG_INFINITY, -3.0);
        for k in -1000..1000 {
            let x = f64::from(k) * 0.05;
            assert!(lower_only.apply(x) >= 3.0);
            assert!(upper_only.apply(x) <= -3.0);
        }
        assert_eq!(lower_only.apply(100.0), 100.0);
        assert_eq!(upper_only.apply(-100.0), -100.0);
    }
}
