//! decel-core: the numerical core of decel.
//!
//! A six-degree-of-freedom forebody joined by a quasilinear elastic tether to a
//! five-degree-of-freedom decelerator (the system of the NASA Marshall report; see
//! `docs/model.md`). The crate is pure: no printing, no files, no global state.
//!
//! The flow follows MuJoCo's split: a [`case::Case`] (what the user wrote, validated) is
//! compiled once into an immutable [`model::Model`] (SI, derived constants
//! precomputed); a run advances a flat state vector ([`state`]) with the pure
//! derivative of [`dynamics`], integrated by [`integrate`], and records a
//! [`simulate::History`].

pub mod aero;
pub mod atmosphere;
pub mod case;
pub mod dynamics;
pub mod error;
pub mod frames;
pub mod inflation;
pub mod integrate;
pub mod math;
pub mod mode;
pub mod model;
pub mod simulate;
pub mod stability;
pub mod state;
pub mod table;
pub mod tether;
pub mod units;
mod validate;
