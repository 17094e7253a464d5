//! Water-wave theory and wave initial conditions: the solitary wave (first and third order), the
//! Goring piston trajectory that generates it (method.md section 7, Eq. 12-18).

mod expected;
mod goring;
mod initial;
mod solitary;

pub use expected::ExpectedWave;
pub use goring::GoringPiston;
pub use initial::apply_solitary;
pub use solitary::{SolitaryWave, Theory};
