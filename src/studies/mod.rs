//! Studies: each folder runs its cases, measures them and writes its report
//! over the shared writer in [`crate::report`].

pub mod classical_jump;
pub mod depth;
pub mod hydraulic_jump;
pub mod jobs;
pub mod peers;
pub mod series;
pub mod spread;
pub mod validation;
pub mod variant_table;

use crate::config::ConfigError;
use crate::report::ReportError;
use crate::run::RunError;
use thiserror::Error;

/// Why a study could not run or write its report.
#[derive(Debug, Error)]
pub enum StudyError {
    #[error("{0}")]
    Config(#[from] ConfigError),
    #[error("{0}")]
    Run(#[from] RunError),
    #[error("{0}")]
    Report(#[from] ReportError),
    #[error("--shard expects i/n with 1 <= i <= n, got `{0}`")]
    Shard(String),
    #[error("{file}: {message}")]
    Scene { file: String, message: String },
    #[error("{path}: {message}")]
    Io { path: String, message: String },
    #[error("{path}: cannot keep the finished run: {message}")]
    Cache { path: String, message: String },
    #[error("cannot start the worker threads: {0}")]
    Thread(String),
    /// A study asked for something it cannot give (an unknown report
    /// section, a section without the sections it reads).
    #[error("{0}")]
    Selection(String),
}

impl StudyError {
    pub fn io(path: &std::path::Path, e: impl std::fmt::Display) -> Self {
        StudyError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        }
    }
}
