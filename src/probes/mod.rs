//! Probes: what is measured during a run and how it is conditioned and shown (signal filters,
//! progress on a terminal, the drop test's per-drop measurements).

pub mod contacts;
pub mod drops;
pub mod filter;
pub mod lateral;
pub mod progress;
pub mod pulse;

pub use filter::{Butterworth, ButterworthStream, FilterError};
pub use progress::{DropProgress, ProgressTarget};
