//! Integration tests: one binary, one module per pipeline stage.
mod util;
mod modal;
mod rotation;
mod road;
mod frequency;
mod contact;
mod mcap;
mod fe;
mod fe_patch;
