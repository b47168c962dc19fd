//! The `accalign` binary: parse, run, map the error to an exit code (conventions §6).

use std::io::Write;
use std::process::ExitCode;

use clap::Parser;
use clap::error::ErrorKind;

use accalign_cli::cli::Cli;

fn print_error(message: &str) {
    // A closed stderr must not turn into a panic.
    let _ = writeln!(std::io::stderr().lock(), "error: {message}");
}

/// The first paragraph of clap's rendered error, on one line, without its `error: ` prefix.
fn first_paragraph(rendered: &str) -> String {
    let lines: Vec<&str> = rendered
        .lines()
        .map(str::trim)
        .take_while(|l| !l.is_empty())
        .collect();
    lines.join(" ").trim_start_matches("error: ").to_owned()
}

/// clap's own outcomes: help and version succeed, anything else is one `error:` line, exit 2.
fn clap_exit(e: &clap::Error) -> ExitCode {
    match e.kind() {
        ErrorKind::DisplayHelp | ErrorKind::DisplayVersion => {
            let _ = e.print();
            ExitCode::SUCCESS
        }
        ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => {
            print_error("no command given (try 'accalign --help')");
            ExitCode::from(2)
        }
        _ => {
            print_error(&format!(
                "{} (try '--help')",
                first_paragraph(&e.render().to_string())
            ));
            ExitCode::from(2)
        }
    }
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => return clap_exit(&e),
    };
    match accalign_cli::run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            print_error(e.message());
            ExitCode::from(e.exit_code())
        }
    }
}
