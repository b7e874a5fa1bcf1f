//! `swarf`: orthogonal metal cutting with SPH.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use swarf::case::Case;
use swarf::cutting::{RunError, run};

#[derive(Parser)]
#[command(name = "swarf", version, about = "Orthogonal metal cutting with smoothed particle hydrodynamics")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a case (the built-in default without CASE).
    Run {
        /// A case file (TOML).
        case: Option<PathBuf>,
        /// Output directory.
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// Change a field: KEY=VALUE, e.g. contact.friction=0.5 (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        sets: Vec<String>,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
    },
    /// List the shipped cases, or print one to start from.
    Cases {
        /// "default" or a shipped case name.
        name: Option<String>,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Cases { name } => cases(name.as_deref()),
        Command::Run { case, out, sets, threads } => {
            if let Some(n) = threads {
                if n == 0 || rayon::ThreadPoolBuilder::new().num_threads(n).build_global().is_err() {
                    eprintln!("error: --threads {n}: must be a whole number ≥ 1");
                    return ExitCode::from(2);
                }
            }
            let loaded = match &case {
                Some(path) => Case::load(path, &sets),
                None => Case::parse("<built-in default>", &Case::builtin_default().to_toml(), &sets),
            };
            let case = match loaded {
                Ok(c) => c,
                Err(e) => {
                    eprintln!("error: {e}");
                    return ExitCode::from(2);
                }
            };
            let bar = ProgressBar::new(1000);
            bar.set_style(
                ProgressStyle::with_template("{bar:30} {percent:>3}% {msg} [{elapsed_precise}, {eta} left]")
                    .expect("a valid template"),
            );
            let vc = case.tool.speed;
            let n = (case.workpiece.length / case.dx()).round() as usize + 1;
            let particles = n * case.workpiece.particles_over_height;
            let started = std::time::Instant::now();
            let result = run(&case, &out, |solid, fraction| {
                bar.set_position((fraction * 1000.0) as u64);
                let rate = solid.step as f64 * particles as f64 / started.elapsed().as_secs_f64();
                bar.set_message(format!(
                    "step {} t {:.3e} s cut {:.4} mm {:.2e} particle-steps/s",
                    solid.step,
                    solid.time,
                    solid.time * vc * 1e3,
                    rate
                ));
            });
            bar.finish_and_clear();
            match result {
                Ok(s) => {
                    println!(
                        "Fc {:.1} N/mm, Ft {:.1} N/mm (steady {:.3}–{:.3} mm); Tmax {:.0} K; audit imbalance {:.2e}; {} steps in {:.1} s",
                        s.fc_mean_n_per_mm,
                        s.ft_mean_n_per_mm,
                        s.steady_window_mm[0],
                        s.steady_window_mm[1],
                        s.max_temperature_k,
                        s.energy_imbalance_rel,
                        s.steps,
                        s.wall_seconds
                    );
                    println!(
                        "rake face: chip {:.0} K, tool {:.0} K; chip thickness {:.3} mm; deepest penetration {:.3} Δx",
                        s.rake_face_temperature_chip_k,
                        s.rake_face_temperature_tool_k,
                        s.chip_thickness_mm,
                        s.max_tool_penetration_over_dx
                    );
                    println!("outputs in {}", out.display());
                    ExitCode::SUCCESS
                }
                Err(RunError::Solver(e, _)) => {
                    eprintln!("error: {e}\nthe outputs written so far are in {}", out.display());
                    ExitCode::from(3)
                }
                Err(e) => {
                    eprintln!("error: {e}");
                    ExitCode::from(1)
                }
            }
        }
    }
}

fn cases(name: Option<&str>) -> ExitCode {
    match name {
        None => {
            println!(
                "default        the built-in default: ti6al4v-318, coarse (11 particles over the height, 0.3 mm of cut)"
            );
            println!("ti6al4v-318    the main case of cases.md (41 particles over the height, 2 mm of cut)");
            ExitCode::SUCCESS
        }
        Some("default") => {
            print!("{}", Case::builtin_default().to_toml());
            ExitCode::SUCCESS
        }
        Some("ti6al4v-318") => {
            print!("{}", Case::ti6al4v_318(41).to_toml());
            ExitCode::SUCCESS
        }
        Some(other) => {
            eprintln!("error: no shipped case '{other}'; `swarf cases` lists them");
            ExitCode::from(2)
        }
    }
}
