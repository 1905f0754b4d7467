//! What limits the family's errors when the controller is given the true
//! cylinder as its model (a reference no controller has): runs fig7's motion
//! on every `plant_family` plant with the position and pressure A/D at 12
//! (the device), 14 and 16 bits, with and without the `l_r'` feed-forward,
//! and prints the force-estimate and realised-stiffness RMS errors. Nothing
//! is chosen from it; it shows how much of the goal is the sensors'.
//!
//! `cargo run --release -p compliance-sim --example sensor_floor -- [bits=12,14,16]`

use compliance_sim::control::controller::REFERENCE_VELOCITY_FILTER_S;
use compliance_sim::study::experiment::run;
use compliance_sim::study::plant_family::plant_family;

fn main() {
    let mut bits = vec![12u32, 14, 16];
    for arg in std::env::args().skip(1) {
        match arg.split_once('=') {
            Some(("bits", v)) => {
                let parsed: Result<Vec<u32>, _> = v.split(',').map(str::parse).collect();
                match parsed {
                    Ok(b) if b.iter().all(|&b| (1..=24).contains(&b)) => bits = b,
                    _ => {
                        eprintln!("bits: comma-separated 1..24, got {v}");
                        std::process::exit(2);
                    }
                }
            }
            _ => {
                eprintln!("expected bits=..., got {arg}");
                std::process::exit(2);
            }
        }
    }
    let family = match plant_family() {
        Ok(f) => f,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(1);
        }
    };
    print!("| plant |");
    for b in &bits {
        print!(" {b} bits: force N, stiffness % (Eq. 5 / feed-forward) |");
    }
    println!();
    println!("|{}", " --- |".repeat(bits.len() + 1));
    let mut invalid = 0;
    for v in &family {
        print!("| {} |", v.name);
        for &b in &bits {
            let mut cells = Vec::new();
            for ff in [0.0, REFERENCE_VELOCITY_FILTER_S] {
                let mut s = v.scenario.clone();
                s.nominal = s.plant;
                s.sensors.adc_bits = b;
                s.sensors.position_bits = b;
                s.sensors.pressure_bits = b;
                s.control.reference_velocity_filter_s = ff;
                let r = run(&s);
                if !r.problems.is_empty() {
                    invalid += 1;
                    eprintln!("{} at {b} bits, ff {ff}: {:?}", v.name, r.problems);
                }
                cells.push((
                    r.metrics.force_rms_error_n,
                    100.0 * r.metrics.stiffness_rms_rel_error,
                ));
            }
            print!(
                " {:.3} / {:.3}, {:.2} / {:.2} |",
                cells[0].0, cells[1].0, cells[0].1, cells[1].1
            );
        }
        println!();
    }
    if invalid > 0 {
        eprintln!("{invalid} runs not valid");
        std::process::exit(3);
    }
}
