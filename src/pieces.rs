//! The pieces a parallel pass is cut into. Rayon's adaptive split cuts a pass on two threads
//! into quarters that are not cut again unless the other thread steals them, so the thread that
//! finishes first may wait for up to a quarter of the pass. The step's passes cap their pieces
//! at [`PIECE`] items (particles or rows): the first thread done takes over the pieces the other
//! has not begun. Only who computes a piece changes, never what it computes: the bits are the
//! same for any piece size and thread count.

/// The most particles or rows a piece of a parallel pass holds.
pub const PIECE: usize = 4096;

/// The most chunks of `chunk` items a piece holds (at least one).
pub const fn chunks(chunk: usize) -> usize {
    if chunk >= PIECE { 1 } else { PIECE / chunk }
}
