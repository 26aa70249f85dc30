//! Integration tests: one binary, one module per pipeline stage.
mod util;
mod modal;
mod rotation;
mod road;
mod frequency;
mod contact;
mod contact_beyond;
mod mcap;
mod fe;
mod robustness;
mod residual;
mod fe_patch;
mod road_formats;
mod exchange;
mod sweep;
mod docs;
