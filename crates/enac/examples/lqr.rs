//! eNAC on the scalar discounted LQR (x' = x + u, r = −(0.9 x² + 0.1 u²), γ = 0.9, horizon
//! 50, x0 = 10): prints the Riccati gain, the learned gain and the learning curve, with the
//! trust-region step and its safeguard (30 updates of 10 episodes), or with `--thesis` the
//! thesis's step (40 updates of 100 episodes).
//! `cargo run --release --example lqr -- --json` prints one JSON object.

use enac::lqr::{LqrStep, learn};

fn main() {
    let json = std::env::args().any(|a| a == "--json");
    let r = if std::env::args().any(|a| a == "--thesis") {
        learn(LqrStep::Thesis, 40, 42)
    } else {
        learn(LqrStep::TrustRegion, 30, 42)
    };
    if json {
        println!(
            "{}",
            serde_json::to_string_pretty(&r).expect("serializable")
        );
    } else {
        println!("Riccati gain  {:.5}", r.riccati_gain);
        println!(
            "learned gain  {:.5} ({:+.2}%) after {} episodes",
            r.learned_gain,
            100.0 * (r.learned_gain / r.riccati_gain - 1.0),
            r.episodes
        );
        for p in &r.history {
            println!("  {:>6} episodes  gain {:.5}", p.episodes, p.gain);
        }
    }
}
