//! What a step works with: the immutable model and terrain, borrowed for the step (the
//! schemes, the contact laws and the event location are its methods, one file each).

use crate::{Model, Terrain};

/// The immutable parts a step works with.
#[derive(Clone, Copy)]
pub(super) struct Scene<'a> {
    pub(super) model: &'a Model,
    pub(super) terrain: &'a Terrain,
}
