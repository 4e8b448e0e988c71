//! One module per subcommand.

pub mod bench;
pub mod chain;
pub mod frames;
pub mod ocr;
pub mod theory;
