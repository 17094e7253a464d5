//! Case description: the TOML schema, loading with `--set` overrides, validation, presets and
//! the particle builder.

mod builder;
mod load;
pub mod presets;
mod schema;
mod validate;

#[cfg(test)]
pub(crate) use builder::for_each_point;
pub use builder::{Built, build};
pub use load::{apply_set, load_file, load_preset, resolve};
pub use presets::{PRESETS, preset};
pub use schema::*;
pub use validate::validate;
