//! The error of this crate, with the file and, where known, the line and column it is about.

use std::ops::Range;

use thiserror::Error;

/// A position in a scenario file, 1-based (columns count characters, not bytes).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Location {
    /// Line, from 1.
    pub line: usize,
    /// Column, from 1, in characters.
    pub column: usize,
}

impl Location {
    /// The location of byte `offset` of `text` (clamped to the text).
    pub fn of_offset(text: &str, offset: usize) -> Self {
        let bytes = text.as_bytes();
        let offset = offset.min(bytes.len());
        let before = &bytes[..offset];
        let line_start = before
            .iter()
            .rposition(|&b| b == b'\n')
            .map_or(0, |i| i + 1);
        let line = before.iter().filter(|&&b| b == b'\n').count() + 1;
        // Lossy decoding keeps this total even for an offset inside a multi-byte character.
        let column = String::from_utf8_lossy(&before[line_start..])
            .chars()
            .count()
            + 1;
        Self { line, column }
    }
}

/// Why a scenario could not be read, parsed or validated, or an override was refused.
///
/// `Display` is `"{file}:{line}:{column}: {message}"` when the location is known and
/// `"{file}: {message}"` otherwise, on one line, so that a command line can print it as it is.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum ScenarioError {
    /// The file could not be read.
    #[error("{file}: cannot read the file: {source}")]
    Io {
        /// The file, as given.
        file: String,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// A problem at a known place of the file: TOML syntax, an unknown key, a wrong type, or a
    /// value or scene that fails validation.
    #[error("{file}:{}:{}: {message}", location.line, location.column)]
    Located {
        /// The file (the `origin` given to the loader).
        file: String,
        /// Where in the file.
        location: Location,
        /// What is wrong, on one line.
        message: String,
    },
    /// A problem of the whole scene, with no single place in the file (for example no agents).
    #[error("{file}: {message}")]
    Scene {
        /// The file (the `origin` given to the loader).
        file: String,
        /// What is wrong, on one line.
        message: String,
    },
    /// An override applied after loading was refused (for example `max_steps` 0).
    #[error("{setting}: {message}")]
    Override {
        /// The setting overridden.
        setting: &'static str,
        /// What is wrong.
        message: String,
    },
}

impl ScenarioError {
    /// The location in the file, when known.
    pub fn location(&self) -> Option<Location> {
        match self {
            Self::Located { location, .. } => Some(*location),
            _ => None,
        }
    }
}

/// The text being loaded and its name, to turn byte spans into located errors.
pub(crate) struct Source<'a> {
    pub(crate) text: &'a str,
    pub(crate) origin: &'a str,
}

impl Source<'_> {
    /// An error at the start of `span`.
    pub(crate) fn at(&self, span: Range<usize>, message: impl Into<String>) -> ScenarioError {
        ScenarioError::Located {
            file: self.origin.to_owned(),
            location: Location::of_offset(self.text, span.start),
            message: message.into(),
        }
    }

    /// An error of the whole scene.
    pub(crate) fn scene(&self, message: impl Into<String>) -> ScenarioError {
        ScenarioError::Scene {
            file: self.origin.to_owned(),
            message: message.into(),
        }
    }

    /// An error from the TOML parser or from serde (syntax, unknown key, wrong type), reduced to
    /// the first line of its message.
    pub(crate) fn toml(&self, error: &toml::de::Error) -> ScenarioError {
        let mut message = error
            .message()
            .lines()
            .next()
            .unwrap_or("")
            .trim()
            .to_owned();
        match error.span() {
            // A missing top-level key is reported at the empty span 0..0: no place in the file.
            Some(span) if span.is_empty() && span.start == 0 => self.scene(message),
            Some(span) => {
                if message == "duplicate key" {
                    if let Some(key) = self.text.get(span.clone()) {
                        message = format!("duplicate key `{key}`");
                    }
                }
                self.at(span, message)
            }
            None => self.scene(message),
        }
    }
}
