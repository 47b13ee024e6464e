pub use aloa_core::*;
