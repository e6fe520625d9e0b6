//! Errors of reading input files: each names the file and, where it can, the line,
//! field or object.

use std::path::PathBuf;

#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    #[error("{}: cannot read: {source}", path.display())]
    Read { path: PathBuf, source: std::io::Error },
    #[error("{}: {message}", path.display())]
    Invalid { path: PathBuf, message: String },
    #[error("{}: line {line}: {message}", path.display())]
    Line { path: PathBuf, line: u64, message: String },
}

impl LoadError {
    pub fn invalid(path: impl Into<PathBuf>, message: impl Into<String>) -> Self {
        Self::Invalid { path: path.into(), message: message.into() }
    }
    pub fn line(path: impl Into<PathBuf>, line: u64, message: impl Into<String>) -> Self {
        Self::Line { path: path.into(), line, message: message.into() }
    }
    pub fn read(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Self::Read { path: path.into(), source }
    }
}

/// Reads a whole file, naming it on failure.
/// Files larger than `FileLimits::max_file_bytes` (default) are refused before reading.
pub(crate) fn read_bytes(path: &std::path::Path) -> Result<Vec<u8>, LoadError> {
    let max = crate::map::FileLimits::default().max_file_bytes;
    let len = std::fs::metadata(path).map_err(|e| LoadError::read(path, e))?.len();
    if len > max {
        return Err(LoadError::invalid(path, format!("{len} bytes is more than the limit of {max}")));
    }
    std::fs::read(path).map_err(|e| LoadError::read(path, e))
}

/// A file's contents as UTF-8 text; errors name the file.
pub(crate) fn read_text(path: &std::path::Path) -> Result<String, LoadError> {
    String::from_utf8(read_bytes(path)?).map_err(|_| LoadError::invalid(path, "not UTF-8 text"))
}
