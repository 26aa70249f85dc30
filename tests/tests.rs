//! Integration tests: one binary, one module per pipeline stage.
mod util;

mod frequency;
