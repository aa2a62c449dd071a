//! `impact`: the program around the engine: the session a script drives, the script commands
//! that reach the engine, HDF5 results, and the subcommands of the CLI as library functions.

pub mod app;
pub mod commands;
pub mod compare;
pub mod discrepancy;
pub mod output;
pub mod plot;
pub mod probes;
pub mod session;
pub mod zones;
