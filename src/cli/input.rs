//! Files the commands read: regular files only, whose lines are of bounded length. A device or
//! a FIFO could stream for ever (`/dev/zero` is one endless line) or block at open (a FIFO
//! without a writer); a file with no line breaks (10 GiB of NUL bytes) would be held whole in
//! memory as one CSV record.

use std::io::{self, Read};
use std::path::Path;

/// Longest line a trace or dataset may have, bytes: a row of every column is under 1 kB.
pub(super) const MAX_LINE_BYTES: u64 = 1 << 20;

/// `path` opened for reading, if it is a regular file; `what` names what it should be.
pub(super) fn open_regular(path: &Path, what: &str) -> Result<LineLimit<std::fs::File>, String> {
    let shown = path.display();
    let meta = std::fs::metadata(path).map_err(|e| format!("cannot read {shown}: {e}"))?;
    if meta.is_dir() {
        return Err(format!("{shown}: is a folder, not {what}"));
    }
    if !meta.is_file() {
        return Err(format!("{shown}: not a regular file (a device or a pipe); give {what} file"));
    }
    let file = std::fs::File::open(path).map_err(|e| format!("cannot read {shown}: {e}"))?;
    Ok(LineLimit { inner: file, run: 0, line: 1 })
}

/// A reader that fails on a line longer than [`MAX_LINE_BYTES`].
pub(super) struct LineLimit<R> {
    inner: R,
    /// Bytes since the last line break.
    run: u64,
    /// 1-based line being read.
    line: u64,
}

impl<R: Read> Read for LineLimit<R> {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        let n = self.inner.read(buf)?;
        for part in buf[..n].split_inclusive(|&b| b == b'\n') {
            self.run += part.len() as u64;
            if self.run > MAX_LINE_BYTES {
                return Err(io::Error::new(
                    io::ErrorKind::InvalidData,
                    format!(
                        "line {} is longer than {} MiB: not a CSV of rows (a binary file, or no line breaks)",
                        self.line,
                        MAX_LINE_BYTES >> 20
                    ),
                ));
            }
            if part.ends_with(b"\n") {
                (self.run, self.line) = (0, self.line + 1);
            }
        }
        Ok(n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_line_over_the_limit_fails_and_short_lines_pass() {
        let ok = b"a,b\n".repeat(1 << 19);
        let mut r = LineLimit { inner: &ok[..], run: 0, line: 1 };
        assert_eq!(io::copy(&mut r, &mut io::sink()).unwrap(), ok.len() as u64);
        let long = [b"a,b\n".as_slice(), &vec![0u8; (MAX_LINE_BYTES + 1) as usize]].concat();
        let mut r = LineLimit { inner: &long[..], run: 0, line: 1 };
        let e = io::copy(&mut r, &mut io::sink()).unwrap_err();
        assert!(e.to_string().starts_with("line 2 is longer than 1 MiB"), "{e}");
    }
}
