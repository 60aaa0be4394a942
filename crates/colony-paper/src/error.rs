use std::path::{Path, PathBuf};

pub type Result<T> = std::result::Result<T, PaperError>;

#[derive(Debug, thiserror::Error)]
pub enum PaperError {
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{path}: {msg}")]
    Parse { path: PathBuf, msg: String },
    #[error("unknown figure `{0}`; `colony paper list` shows the figures")]
    UnknownFigure(String),
    #[error("figure {0} is not yet implemented")]
    NotImplemented(String),
    #[error("{dir}: {msg}")]
    Dir { dir: PathBuf, msg: String },
    #[error("figure {fig}: {msg}")]
    Figure { fig: String, msg: String },
    #[error(transparent)]
    Sweep(#[from] colony_sweep::SweepError),
    #[error(transparent)]
    Plot(#[from] colony_plot::PlotError),
    #[error(transparent)]
    Theory(#[from] colony_theory::TheoryError),
    #[error(transparent)]
    Core(#[from] colony_core::ColonyError),
}

impl PaperError {
    pub fn io(path: &Path, source: std::io::Error) -> Self {
        PaperError::Io {
            path: path.to_path_buf(),
            source,
        }
    }
    pub fn parse(path: &Path, msg: impl ToString) -> Self {
        PaperError::Parse {
            path: path.to_path_buf(),
            msg: msg.to_string(),
        }
    }
    pub fn dir(dir: &Path, msg: impl Into<String>) -> Self {
        PaperError::Dir {
            dir: dir.to_path_buf(),
            msg: msg.into(),
        }
    }
    pub fn fig(fig: &str, msg: impl Into<String>) -> Self {
        PaperError::Figure {
            fig: fig.to_string(),
            msg: msg.into(),
        }
    }
}
