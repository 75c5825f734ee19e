//! Writing a subcommand's output to stdout in one piece.

use std::io::{ErrorKind, Write};

/// Write `text` to stdout. A reader that has gone away (`reorient … | head`) is not an
/// error: the output was simply not wanted any more.
pub fn emit(text: &str) -> anyhow::Result<()> {
    let mut stdout = std::io::stdout().lock();
    match stdout
        .write_all(text.as_bytes())
        .and_then(|()| stdout.flush())
    {
        Err(e) if e.kind() != ErrorKind::BrokenPipe => {
            Err(anyhow::anyhow!("could not write to stdout: {e}"))
        }
        _ => Ok(()),
    }
}

/// Write one JSON document and a newline to stdout.
pub fn emit_json<T: serde::Serialize>(value: &T, pretty: bool) -> anyhow::Result<()> {
    let mut text = if pretty {
        serde_json::to_string_pretty(value)?
    } else {
        serde_json::to_string(value)?
    };
    text.push('\n');
    emit(&text)
}

/// Write formatted text to stdout, for the subcommands that print as they go. A closed
/// stdout (`reorient locus … | head -1`) ends the program quietly with status 0: `println!`
/// panics there ("failed printing to stdout: Broken pipe", exit 101). Any other write
/// error ends it with status 2 and the reason.
pub fn print_fmt(args: std::fmt::Arguments<'_>) {
    let mut stdout = std::io::stdout().lock();
    if let Err(e) = stdout.write_fmt(args) {
        if e.kind() == ErrorKind::BrokenPipe {
            std::process::exit(0);
        }
        eprintln!("error: could not write to stdout: {e}");
        std::process::exit(i32::from(super::EXIT_BAD_INPUT));
    }
}

/// `print!` that ends quietly on a closed stdout ([`print_fmt`]).
macro_rules! out {
    ($($arg:tt)*) => {
        $crate::cli::output::print_fmt(format_args!($($arg)*))
    };
}

/// `println!` that ends quietly on a closed stdout ([`print_fmt`]).
macro_rules! outln {
    () => {
        $crate::cli::output::print_fmt(format_args!("\n"))
    };
    ($($arg:tt)*) => {{
        $crate::cli::output::print_fmt(format_args!($($arg)*));
        $crate::cli::output::print_fmt(format_args!("\n"));
    }};
}

pub(crate) use {out, outln};
