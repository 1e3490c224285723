//! `gaitlab gait`: the Switching Max-Plus-linear schedule of a gait (Section 2-2-2,
//! runs::schedule).

use clap::Args;
use runs::schedule::{GaitRequest, report, text};

/// Arguments of `gaitlab gait`.
#[derive(Debug, Args)]
pub struct GaitArgs {
    /// A named gait (tripod, tetrapod, ripple, wave, pronk) or leg sets in the thesis's
    /// notation, legs from 1: "{1,4,5}<{2,3,6}".
    #[arg(long, default_value = "tripod")]
    pub gait: String,
    /// Number of legs of the gait, 1..=100 (named gaits are for six). The schedule is for any
    /// legged robot; the simulator, and so `simulate` and `experiment`, is the hexapod's.
    #[arg(long, default_value_t = 6)]
    pub legs: usize,
    /// Flight time tau_f (s), Table 5-1.
    #[arg(long, default_value_t = 0.6)]
    pub flight_time: f64,
    /// Double stance time tau_Delta (s), Table 5-1.
    #[arg(long, default_value_t = 0.2)]
    pub double_stance: f64,
    /// Number of event cycles k = 0..N-1 to list, 1..=10000.
    #[arg(long, default_value_t = 3)]
    pub cycles: usize,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Runs `gaitlab gait`.
pub fn run(args: &GaitArgs) -> anyhow::Result<String> {
    let (model, r) = report(&GaitRequest {
        gait: args.gait.clone(),
        legs: args.legs,
        flight_time: args.flight_time,
        double_stance: args.double_stance,
        cycles: args.cycles,
    })?;
    if args.json {
        return Ok(serde_json::to_string_pretty(&r)? + "\n");
    }
    text(&model, &r)
}
