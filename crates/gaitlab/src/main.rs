//! The `gaitlab` command line. See `gaitlab --help`.

use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = match gaitlab::cli::try_parse_from(std::env::args_os()) {
        Ok(cli) => cli,
        Err(e) => e.exit(),
    };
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
