//! The step's systems and the default plugins, over the engine's stages in
//! [`crate::engine`]: [`step`] the systems, [`plugins`] where they go in the ladder.

pub mod plugins;
pub mod step;
