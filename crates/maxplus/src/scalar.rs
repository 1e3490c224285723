//! The max-plus scalar (Eq. 2-39, 2-40).

use std::fmt;

/// An element of `R_max = R ∪ {ε}`: a finite `f64` or `ε = -∞`.
///
/// NaN and `+∞` are not elements; constructors that accept arbitrary `f64` check this.
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd)]
pub struct MaxPlus(f64);

impl MaxPlus {
    /// The neutral element of `⊕`: `ε = -∞`.
    pub const EPSILON: Self = Self(f64::NEG_INFINITY);
    /// The neutral element of `⊗`: `e = 0`.
    pub const E: Self = Self(0.0);

    /// A finite element or `ε` (for `-∞`). Panics on NaN or `+∞`; use [`MaxPlus::try_new`]
    /// for untrusted input.
    pub fn new(value: f64) -> Self {
        Self::try_new(value).unwrap_or_else(|| panic!("{value} is not an element of R_max"))
    }

    /// `Some` for a finite value or `-∞`, `None` for NaN and `+∞`.
    pub fn try_new(value: f64) -> Option<Self> {
        (!value.is_nan() && value != f64::INFINITY).then_some(Self(value))
    }

    /// `Some(x)` for a finite element, `None` for `ε` (the JSON `null` of the command line).
    pub fn from_option(value: Option<f64>) -> Option<Self> {
        match value {
            Some(v) if v.is_finite() => Some(Self(v)),
            Some(_) => None,
            None => Some(Self::EPSILON),
        }
    }

    /// The value as `f64` (`-∞` for `ε`).
    pub fn value(self) -> f64 {
        self.0
    }

    /// `None` for `ε`, `Some(value)` otherwise.
    pub fn to_option(self) -> Option<f64> {
        self.is_finite().then_some(self.0)
    }

    /// Whether this is `ε`.
    pub fn is_epsilon(self) -> bool {
        self.0 == f64::NEG_INFINITY
    }

    /// Whether this is a finite element.
    pub fn is_finite(self) -> bool {
        !self.is_epsilon()
    }

    /// `a ⊕ b = max(a, b)` (Eq. 2-39).
    pub fn oplus(self, other: Self) -> Self {
        Self(self.0.max(other.0))
    }

    /// `a ⊗ b = a + b`, with `ε` absorbing (Eq. 2-39).
    pub fn otimes(self, other: Self) -> Self {
        if self.is_epsilon() || other.is_epsilon() {
            Self::EPSILON
        } else {
            Self(self.0 + other.0)
        }
    }

    /// `a^{⊗k} = k·a` (with `a^{⊗0} = e`).
    pub fn pow(self, k: u32) -> Self {
        if k == 0 {
            Self::E
        } else if self.is_epsilon() {
            Self::EPSILON
        } else {
            Self(self.0 * f64::from(k))
        }
    }
}

impl fmt::Display for MaxPlus {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.is_epsilon() {
            f.write_str("ε")
        } else if let Some(p) = f.precision() {
            write!(f, "{:.*}", p, self.0)
        } else {
            write!(f, "{}", self.0)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn neutral_elements() {
        let a = MaxPlus::new(3.5);
        assert_eq!(a.oplus(MaxPlus::EPSILON), a);
        assert_eq!(a.otimes(MaxPlus::E), a);
        assert_eq!(a.otimes(MaxPlus::EPSILON), MaxPlus::EPSILON);
        assert_eq!(MaxPlus::EPSILON.otimes(MaxPlus::EPSILON), MaxPlus::EPSILON);
    }

    #[test]
    fn operations() {
        assert_eq!(
            MaxPlus::new(2.0).oplus(MaxPlus::new(5.0)),
            MaxPlus::new(5.0)
        );
        assert_eq!(
            MaxPlus::new(2.0).otimes(MaxPlus::new(5.0)),
            MaxPlus::new(7.0)
        );
        assert_eq!(MaxPlus::new(2.0).pow(3), MaxPlus::new(6.0));
        assert_eq!(MaxPlus::EPSILON.pow(0), MaxPlus::E);
    }

    #[test]
    fn rejects_non_elements() {
        assert!(MaxPlus::try_new(f64::NAN).is_none());
        assert!(MaxPlus::try_new(f64::INFINITY).is_none());
        assert_eq!(MaxPlus::from_option(None), Some(MaxPlus::EPSILON));
        assert_eq!(MaxPlus::from_option(Some(f64::NAN)), None);
    }

    #[test]
    fn display() {
        assert_eq!(MaxPlus::EPSILON.to_string(), "ε");
        assert_eq!(format!("{:.2}", MaxPlus::new(1.0)), "1.00");
    }
}
