//! The `gaitlab` command line. See `gaitlab --help`.

use std::process::ExitCode;

use clap::Parser;

fn main() -> ExitCode {
    let cli = gaitlab::cli::Cli::parse();
    match gaitlab::cli::run(cli) {
        Ok(output) => {
            print!("{output}");
            ExitCode::SUCCESS
        }
        Err(err) => {
            eprintln!("error: {err:#}");
            ExitCode::from(2)
        }
    }
}
