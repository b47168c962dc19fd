//! # accalign-cli
//!
//! The `accalign` command-line tool as a library: MCAP input (ROS 2 CDR and JSON decoders,
//! channel-role detection, a time-ordered stream of frame-typed samples), the replay engine
//! and its estimator, the simulator, calibration from static poses, the error budgets, and
//! everything the tool writes. [`replay`] and [`simulate`] are the library API (the Python
//! package calls them); [`commands`] only maps the command line's flags onto them. The binary
//! (`src/main.rs`) only parses the command line, calls [`run`] and maps the error to an exit
//! code.
//!
//! | module | content |
//! | --- | --- |
//! | [`error`] | [`Error`] with the exit-code class of conventions §6 |
//! | [`msg`] | sans-io decoders/encoders and the ENU/FLU → NED/FRD boundary |
//! | [`schemas`] | the project's embedded JSON Schemas |
//! | [`input`] | opening an MCAP, role detection, the ordered message stream and its counters |
//! | [`statics`] | static-interval detector with noise-adapted thresholds |
//! | [`gravity_check`] | static |f| against WGS-84 normal gravity |
//! | [`cli`] | clap argument structs |
//! | [`commands`] | one module per subcommand |
//! | [`progress`] | progress bar on stderr |
//! | [`output`] | atomic files, output MCAP channels and copies, the MCAP writer thread |
//! | [`replay`] | the replay engine: navigation at IMU stamps, compensation, estimation, output |
//! | [`campaign`] | many logs: plan, parallel replays, per-log records, the table and the fusion |
//! | [`interrupt`] | Ctrl-C handling (exit 130, no partial output) |
//! | [`simulate`] | scenario files, trajectory on WGS-84, sensor models, simulated MCAP + truth JSON |
//! | [`readers`] | PSINS and CSV IMU text files |
//! | [`calibration`] | static poses, leveling, two-position calibration, the calibration file |
//! | [`units`] | quantities with unit suffixes on the command line |
//! | [`fuzzing`] | entry points on arbitrary bytes for the fuzzers and the property harness |

#![forbid(unsafe_code)]
#![deny(missing_docs)]

pub mod calibration;
pub mod campaign;
pub mod cli;
pub mod commands;
pub mod error;
pub mod fuzzing;
pub mod gravity;
pub mod gravity_check;
pub mod input;
pub mod interrupt;
pub mod msg;
pub mod output;
pub mod progress;
pub mod readers;
pub mod replay;
pub mod schemas;
pub mod simulate;
pub mod statics;
pub mod units;

pub use error::{Error, ExitClass, Result};

/// Runs one parsed command line.
pub fn run(cli: cli::Cli) -> Result<()> {
    let ctx = commands::Context {
        progress: !cli.no_progress,
    };
    match cli.command {
        cli::Command::Inspect(args) => commands::inspect::run(&ctx, &args),
        cli::Command::Replay(args) => commands::replay::run(&ctx, &args),
        cli::Command::Simulate(args) => commands::simulate::run(&ctx, &args),
        cli::Command::Calibrate(args) => commands::calibrate::run(&ctx, &args),
        cli::Command::Apply(args) => commands::apply::run(&ctx, &args),
        cli::Command::Budget(args) => commands::budget::run(&ctx, &args),
        cli::Command::Convert(args) => commands::convert::run(&ctx, &args),
        cli::Command::Gravity(args) => commands::gravity::run(&ctx, &args),
    }
}
