//! eNAC converges to the Riccati gain of the scalar discounted LQR and stays there (the
//! learner's validation on a problem with a known optimum).

#[test]
fn converges_to_the_riccati_gain_and_stays() {
    let r = enac::lqr::learn(40, 42);
    assert!((r.riccati_gain + 0.899).abs() < 0.001, "{}", r.riccati_gain);
    // within 1% over the last 10 updates (and so at the end)
    for p in &r.history[r.history.len() - 10..] {
        assert!(
            ((p.gain - r.riccati_gain) / r.riccati_gain).abs() < 0.01,
            "{:?}",
            r.history
        );
    }
    // and it learned: the start gain −0.5 is 44% off
    assert!(r.history.len() == 40 && r.episodes >= 4000);
}
