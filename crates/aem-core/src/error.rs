//! Errors of aem-core: every user-facing failure is a value, never a panic.

use thiserror::Error;

/// Result alias of aem-core.
pub type Result<T> = std::result::Result<T, Error>;

/// What went wrong, with enough context to fix it.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum Error {
    /// A room file or room description is invalid.
    #[error("{source_name}: {field}{message}")]
    Room {
        /// The file path, `bundled:N` or another name of where the room came from.
        source_name: String,
        /// The offending entry (e.g. `walls[3].to: `), empty for file-level problems.
        field: String,
        /// What was expected.
        message: String,
    },
    /// A genome, population or action list is invalid.
    #[error("{0}")]
    Genome(String),
    /// A rollout or evaluation argument is invalid: steps, threads, a pose (`sense`, a
    /// rollout's `start`), an option name (fitness rule, noise model, baseline), the model.
    #[error("{0}")]
    Argument(String),
    /// The caller asked a running evaluation to stop (e.g. Ctrl-C).
    #[error("evaluation cancelled")]
    Cancelled,
}

impl Error {
    /// A room error for `source_name`; `field` may be empty.
    pub fn room(source_name: &str, field: &str, message: impl Into<String>) -> Self {
        let field = if field.is_empty() {
            String::new()
        } else {
            format!("{field}: ")
        };
        Error::Room {
            source_name: source_name.to_owned(),
            field,
            message: message.into(),
        }
    }

    /// A genome / population / action list error.
    pub fn genome(message: impl Into<String>) -> Self {
        Error::Genome(message.into())
    }

    /// An argument error.
    pub fn argument(message: impl Into<String>) -> Self {
        Error::Argument(message.into())
    }
}
