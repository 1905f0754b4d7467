//! compliance-display: simulate and show a haptic compliance display.

mod app;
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
        Some(cli::Command::Gui { frames, screenshot, scenario, size }) => {
            app::run(app::GuiOptions { frames, screenshot, scenario, size })
        }
        None => app::run(app::GuiOptions::default()),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
