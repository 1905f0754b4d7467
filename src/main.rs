//! compliance-display: simulate and show a haptic compliance display.

mod app;
mod cli;
mod commands;
mod output;
mod serve;

use std::process::ExitCode;

use clap::Parser;
use commands::{experiment, family, identify, record, render, soak, stability, stability_axes};

fn main() -> ExitCode {
    env_logger::Builder::from_env(env_logger::Env::default().default_filter_or("warn")).init();
    output::stdio::guard();
    let cli = cli::Cli::parse();
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| dispatch(cli))) {
        Ok(code) => code,
        Err(payload) => output::stdio::outcome(payload),
    }
}

/// Runs the one command `cli` names; its exit status.
fn dispatch(cli: cli::Cli) -> ExitCode {
    let result = match cli.command {
        Some(cli::Command::Experiment {
            scenario,
            out,
            identified,
        }) => experiment::run(&scenario, &out, identified),
        Some(cli::Command::Render {
            scenario,
            replay,
            time,
            size,
            out,
            view,
        }) => render::run(
            scenario.as_deref(),
            replay.as_deref(),
            time,
            size,
            &out,
            &commands::view::ViewArgs::from_cli(&view),
        ),
        Some(cli::Command::Family {
            file,
            identified,
            faults,
        }) => family::run(&file, identified, faults),
        Some(cli::Command::Identify {
            scenario,
            family,
            sensor_study,
            bits,
        }) => {
            if sensor_study {
                identify::run_sensor_study(&bits)
            } else {
                identify::run(&scenario, family)
            }
        }
        Some(cli::Command::Stability {
            scenario,
            out,
            coupling_n_per_mm,
            axes,
        }) => {
            if axes {
                stability_axes::run(&scenario, &out, coupling_n_per_mm)
            } else {
                stability::run(&scenario, &out, coupling_n_per_mm)
            }
        }
        Some(cli::Command::Serve {
            scenario,
            port,
            host,
            size,
            max_clients,
            fps,
        }) => serve::run(&serve::ServeArgs {
            scenario,
            host,
            port,
            size_px: size,
            max_clients,
            fps,
        }),
        Some(cli::Command::Soak { hours, seed }) => soak::run(hours, seed),
        Some(cli::Command::Record {
            scenario,
            replay,
            out,
            fps,
            size,
            duration,
            frames,
            view,
        }) => record::run(&record::RecordArgs {
            scenario,
            replay,
            out,
            fps,
            size,
            duration_s: duration,
            frames_dir: frames,
            view: commands::view::ViewArgs::from_cli(&view),
        }),
        Some(cli::Command::Gui {
            frames,
            screenshot,
            scenario,
            size,
            record,
            replay,
            compare,
            no_restore,
        }) => {
            let opts = app::GuiOptions {
                frames,
                screenshot,
                scenario,
                size,
                record,
                replay,
                compare,
                no_restore,
            };
            app::options::check(&opts).and_then(|()| app::run(opts))
        }
        None => app::run(app::GuiOptions::default()),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            output::stdio::error_line(&format!("{e:#}"));
            if e.downcast_ref::<experiment::InvalidRun>().is_some() {
                ExitCode::from(experiment::EXIT_INVALID_RUN)
            } else if e.downcast_ref::<experiment::AxisNotRendered>().is_some() {
                ExitCode::from(experiment::EXIT_AXIS_NOT_RENDERED)
            } else {
                ExitCode::FAILURE
            }
        }
    }
}
