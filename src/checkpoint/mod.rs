//! Checkpoints of a running case (`checkpoints/` in the run folder): versioned, checksummed,
//! the last two kept; `mps run --restart DIR` continues from the newest intact one and produces
//! the same outputs, to the last bit, as the uninterrupted run.

mod codec;
mod file;
mod state;

pub use codec::{DecodeError, Decoder, Encoder};
pub use file::{FORMAT_VERSION, KEEP, folder, list, load_latest, none_found, seal, store, unseal};
pub use state::{Checkpoint, RunProgress, SavedSim, decode, encode, peek};
