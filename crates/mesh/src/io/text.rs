//! Line-oriented scanning shared by the text formats (OFF, OBJ).

use crate::error::{Location, MeshError, MeshErrorKind, Result};

/// The lines of a text file, numbered from 1, with `#` comments cut off.
pub(super) struct Lines<'a> {
    inner: std::iter::Enumerate<std::str::Lines<'a>>,
    /// Number of the line last returned.
    pub(super) line: usize,
}

impl<'a> Lines<'a> {
    pub(super) fn new(bytes: &'a [u8]) -> Result<Self> {
        let text = std::str::from_utf8(bytes).map_err(|e| {
            let line = 1 + bytes[..e.valid_up_to()]
                .iter()
                .filter(|&&b| b == b'\n')
                .count();
            syntax(line, "the file is not valid UTF-8 text (a binary file?)")
        })?;
        Ok(Lines {
            inner: text.lines().enumerate(),
            line: 0,
        })
    }

    /// The next line that has content after removing comments and blanks.
    pub(super) fn next_content(&mut self) -> Option<&'a str> {
        for (i, l) in self.inner.by_ref() {
            let l = match l.find('#') {
                Some(k) => &l[..k],
                None => l,
            };
            let l = l.trim();
            if !l.is_empty() {
                self.line = i + 1;
                return Some(l);
            }
        }
        None
    }
}

pub(super) fn syntax(line: usize, message: impl Into<String>) -> MeshError {
    MeshError::new(MeshErrorKind::Syntax {
        location: Some(Location::Line(line)),
        message: message.into(),
    })
}

pub(super) fn parse_f64(tok: &str, line: usize) -> Result<f64> {
    tok.parse::<f64>()
        .map_err(|_| syntax(line, format!("expected a number, found {tok:?}")))
}

pub(super) fn parse_i64(tok: &str, line: usize) -> Result<i64> {
    tok.parse::<i64>()
        .map_err(|_| syntax(line, format!("expected an integer, found {tok:?}")))
}

/// Writes `x` so that it reads back exactly.
pub(super) fn push_f64(out: &mut String, x: f64) {
    use std::fmt::Write;
    let _ = write!(out, "{x:?}");
}
