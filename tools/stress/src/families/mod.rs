//! One module per public API family: `generate` draws a case's input, `execute` runs it.

pub mod controllers;
pub mod faults;
pub mod fracal;
pub mod robodyn;
pub mod scenarios;
