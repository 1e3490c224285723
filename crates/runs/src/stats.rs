//! Statistics over runs.

/// Mean and sample standard deviation ([`enac::mean_std`]); none of nothing.
pub fn mean_std(values: &[f64]) -> Option<(f64, f64)> {
    (!values.is_empty()).then(|| enac::mean_std(values))
}
