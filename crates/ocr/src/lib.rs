//! Handwriting recognition as imitation: Taskar's OCR letters (loader with line-level errors)
//! and the sequence-labelling environment of the paper, where the policy reads a word left to
//! right and sees the letter it predicted last.

pub mod data;
pub mod env;

pub use data::{load, Letters, OcrDataError, Word};
pub use env::{OcrEnv, OcrState, TrueLabel};
