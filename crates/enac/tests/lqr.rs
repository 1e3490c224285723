//! eNAC converges to the Riccati gain of the scalar discounted LQR and stays there (the
//! learner's validation on a problem with a known optimum), with the thesis's step and with
//! the trust region and its safeguard.

use enac::lqr::{LqrResult, LqrStep, learn};

/// Within 1% of the Riccati gain from the first update after `episodes` on.
fn within_one_percent_for_good(r: &LqrResult, episodes: usize) {
    assert!((r.riccati_gain + 0.899).abs() < 0.001, "{}", r.riccati_gain);
    for p in r.history.iter().filter(|p| p.episodes >= episodes) {
        assert!(
            ((p.gain - r.riccati_gain) / r.riccati_gain).abs() < 0.01,
            "{:?}",
            r.history
        );
    }
    // and it learned: the start gain −0.5 is 44% off
    assert!(r.history.last().unwrap().episodes >= episodes);
}

#[test]
fn the_thesis_step_converges_to_the_riccati_gain_and_stays() {
    let r = learn(LqrStep::Thesis, 40, 42);
    within_one_percent_for_good(&r, 3001);
    assert!(r.history.len() == 40 && r.episodes >= 4000);
}

#[test]
fn the_trust_region_gets_there_within_300_episodes_and_stays() {
    for seed in [42, 7, 2024] {
        let r = learn(LqrStep::TrustRegion, 60, seed);
        within_one_percent_for_good(&r, 300);
    }
}
