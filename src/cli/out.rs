//! Standard output for the commands' reports: a write that fails says it was standard output
//! that failed (a full disk behind `> file`, a closed pipe), keeping the error's kind so that a
//! reader closing the pipe early still ends the command quietly.

use std::io::{self, Write};

/// The locked standard output, its errors named.
pub(super) struct Stdout(io::StdoutLock<'static>);

/// Standard output, locked for the caller.
pub(super) fn stdout() -> Stdout {
    Stdout(io::stdout().lock())
}

/// `x` in short form: to three decimals, trailing zeros dropped (20, 0.614), for seconds and
/// rates in messages.
pub(super) fn short(x: f64) -> String {
    let s = format!("{x:.3}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// `result` as one line of JSON: its serialisation, keys in alphabetical order at every level
/// (as every `--json` of the tool writes them, whatever the order of the type's fields).
pub(super) fn json_line(
    out: &mut impl Write,
    result: &impl serde::Serialize,
) -> Result<(), Box<dyn std::error::Error>> {
    writeln!(out, "{}", serde_json::to_value(result)?)?;
    Ok(())
}

fn named(e: io::Error) -> io::Error {
    io::Error::new(e.kind(), format!("cannot write to standard output: {e}"))
}

impl Write for Stdout {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.0.write(buf).map_err(named)
    }

    fn flush(&mut self) -> io::Result<()> {
        self.0.flush().map_err(named)
    }
}
