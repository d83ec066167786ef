//! Output files, below the front ends (the CLI and the window both write
//! them): atomic files renamed into place when complete, the registry of
//! unfinished temporary files that an interrupt removes, PNG encoding.

pub mod atomic;
#[cfg(feature = "gui")]
pub mod png;
pub mod temp;
#[cfg(feature = "gui")]
pub mod video;

pub use atomic::{AtomicFile, temp_name};
#[cfg(feature = "gui")]
pub use png::encode_png;
