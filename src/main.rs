//! compliance-display: simulate and show a haptic compliance display.

mod cli;
mod csv_out;
mod experiment_cmd;
mod output;
mod plot;

use std::process::ExitCode;

use clap::Parser;

fn main() -> ExitCode {
    env_logger::Builder::from_env(env_logger::Env::default().default_filter_or("warn")).init();
    let cli = cli::Cli::parse();
    let result = match cli.command {
        Some(cli::Command::Experiment { scenario, out }) => experiment_cmd::run(&scenario, &out),
        None => Err(anyhow::anyhow!("the desktop app is not built yet; try `compliance-display experiment fig7`")),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
