//! The `cinder` binary: the command line ([`cli`]) over the library, with the parts only the
//! command line uses: benchmarks, reports, plots, sweeps, hyper-parameter studies and rendered
//! episodes.

mod bench;
mod cli;
mod eval;
mod plot;
mod progress;
mod render;
mod report;
mod signals;
mod statistics;
mod sweep;
mod tune;

use std::io::IsTerminal;
use std::process::ExitCode;

use clap::{CommandFactory, Parser};

/// mimalloc rather than glibc's malloc: the learner's many short-lived tensors made
/// allocation a quarter of a PPO update's time (docs/benchmarks.md). A library user
/// chooses their own allocator the same way.
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn main() -> ExitCode {
    // Output piped into `head` or `grep -q` ends quietly when the reader closes the pipe, as
    // other command-line tools do, rather than with a panic at the next print.
    // SAFETY: SIG_DFL is always a valid disposition, set before any other thread starts.
    #[cfg(unix)]
    let _ = unsafe {
        nix::sys::signal::signal(
            nix::sys::signal::Signal::SIGPIPE,
            nix::sys::signal::SigHandler::SigDfl,
        )
    };
    tracing_subscriber::fmt()
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_default_env()
                .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("info")),
        )
        .with_writer(std::io::stderr)
        .with_ansi(std::io::stderr().is_terminal())
        .with_target(false)
        .init();
    let cli = match cli::Cli::try_parse() {
        Ok(cli) => cli,
        // --help and --version print as clap lays them out; a usage error is one line.
        Err(e) if !e.use_stderr() => e.exit(),
        Err(e) => {
            let help = format!("{} --help", subcommand_path(std::env::args().skip(1)));
            eprintln!("cinder: {}", one_line_usage_error(&e.render().to_string(), &help));
            return ExitCode::from(2);
        }
    };
    match cli::run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("cinder: {message}");
            ExitCode::FAILURE
        }
    }
}

/// `cinder` and the subcommands named in `args` (`cinder bench learner`), for the pointer to
/// the right `--help`.
fn subcommand_path(args: impl Iterator<Item = String>) -> String {
    let mut command = cli::Cli::command();
    let mut path = vec!["cinder".to_string()];
    for arg in args {
        let Some(sub) = command.find_subcommand(&arg).cloned() else {
            continue;
        };
        path.push(arg);
        command = sub;
    }
    path.join(" ")
}

/// Clap's usage error folded into one line with all its content: the message, the items
/// listed under it (e.g. the missing arguments) and its tips ("a similar argument exists"),
/// ending with a pointer to `help`.
fn one_line_usage_error(text: &str, help: &str) -> String {
    let mut message = String::new();
    let mut items = Vec::new();
    let mut tips = Vec::new();
    let mut in_usage = false;
    for line in text.lines().map(str::trim).filter(|l| !l.is_empty()) {
        if let Some(m) = line.strip_prefix("error: ") {
            message = m.trim_end_matches(':').to_string();
        } else if let Some(tip) = line.strip_prefix("tip: ") {
            tips.push(tip.to_string());
        } else if line.starts_with("Usage: ") || line.starts_with("For more information") {
            in_usage = true;
        } else if !in_usage && !message.is_empty() {
            items.push(line.to_string());
        }
    }
    if !items.is_empty() {
        message = format!("{message}: {}", items.join(", "));
    }
    for tip in tips {
        message = format!("{message}; {tip}");
    }
    format!("{message} (see `{help}`)")
}

#[cfg(test)]
mod tests {
    use super::one_line_usage_error;

    #[test]
    fn clap_errors_keep_their_content_on_one_line() {
        let missing = "error: the following required arguments were not provided:\n  \
            --group <LABEL=FOLDER>\n  --out <FILE>\n\nUsage: cinder plot --group \
            <LABEL=FOLDER> --out <FILE>\n\nFor more information, try '--help'.\n";
        assert_eq!(
            one_line_usage_error(missing, "cinder plot --help"),
            "the following required arguments were not provided: --group <LABEL=FOLDER>, \
             --out <FILE> (see `cinder plot --help`)"
        );
    }
}
