//! Gaussian-process regression for the Bayesian-optimisation learner ([`crate::Bayes`]): a
//! thin seam over egobox-gp's Kriging — a constant mean, a Matérn 5/2 correlation with one
//! length scale per input, the hyperparameters by maximum likelihood (egobox-gp's multistart
//! reduces its starts in a fixed order, so a fit is the same bits whatever the threads) — on
//! inputs in the unit cube.

use egobox_gp::correlation_models::Matern52Corr;
use egobox_gp::mean_models::ConstantMean;
use egobox_gp::{GaussianProcess, ThetaTuning};
use linfa::prelude::{Dataset, Fit};
use ndarray::{Array1, Array2};

/// A fitted process.
pub(crate) struct Gp {
    model: GaussianProcess<f64, ConstantMean, Matern52Corr>,
    nugget: f64,
}

/// Rows as an `n × d` matrix.
fn matrix(rows: &[Vec<f64>]) -> Array2<f64> {
    let d = rows.first().map_or(0, Vec::len);
    Array2::from_shape_fn((rows.len(), d), |(i, j)| rows[i][j])
}

impl Gp {
    /// The process through the values `y` at the points `x` (rows in `[0, 1]^d`), with the
    /// nugget `nugget` (the noise's share of the variance) and the correlation's
    /// hyperparameters `theta` kept (none: fitted by maximum likelihood). `None` where the
    /// fit fails (too few points, a singular matrix).
    pub(crate) fn fit(
        x: &[Vec<f64>],
        y: &[f64],
        nugget: f64,
        theta: Option<&[f64]>,
    ) -> Option<Self> {
        if x.len() < 2 {
            return None;
        }
        let mut params = GaussianProcess::<f64, ConstantMean, Matern52Corr>::params(
            ConstantMean::default(),
            Matern52Corr::default(),
        )
        .nugget(nugget);
        if let Some(t) = theta {
            params = params.theta_tuning(ThetaTuning::Fixed(Array1::from_vec(t.to_vec())));
        }
        let data = Dataset::new(matrix(x), Array1::from_vec(y.to_vec()));
        params.fit(&data).ok().map(|model| Self { model, nugget })
    }

    /// The correlation's hyperparameters.
    pub(crate) fn theta(&self) -> Vec<f64> {
        self.model.theta().to_vec()
    }

    /// The observations' noise as a standard deviation: the nugget's share of the process's
    /// variance.
    pub(crate) fn noise_std(&self) -> f64 {
        (self.nugget * self.model.variance()).sqrt()
    }

    /// The posterior mean and standard deviation at each point.
    pub(crate) fn predict(&self, x: &[Vec<f64>]) -> Vec<(f64, f64)> {
        match self.model.predict_valvar(&matrix(x)) {
            Ok((mean, var)) => mean
                .iter()
                .zip(var.iter())
                .map(|(&m, &v)| (m, v.max(0.0).sqrt()))
                .collect(),
            Err(_) => vec![(f64::NAN, f64::INFINITY); x.len()],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_process_interpolates_and_is_uncertain_away_from_its_points() {
        let x: Vec<Vec<f64>> = (0..8).map(|i| vec![i as f64 / 7.0]).collect();
        let y: Vec<f64> = x.iter().map(|p| (6.0 * p[0]).sin()).collect();
        let gp = Gp::fit(&x, &y, 1e-8, None).unwrap();
        let at_points = gp.predict(&x);
        for ((m, s), v) in at_points.iter().zip(&y) {
            assert!((m - v).abs() < 1e-3 && *s < 1e-2, "{m} {s} vs {v}");
        }
        let (m, s) = gp.predict(&[vec![0.5 / 7.0]])[0];
        assert!((m - (6.0 * 0.5 / 7.0f64).sin()).abs() < 0.05, "{m}");
        assert!(s > at_points[0].1);
        // the same hyperparameters kept give the same process
        let again = Gp::fit(&x, &y, 1e-8, Some(&gp.theta())).unwrap();
        assert_eq!(again.predict(&[vec![0.3]]), gp.predict(&[vec![0.3]]));
    }
}
