//! The case-level physics tests (the cases of the specification, numbered as there: still water
//! and its sloshing mode, the dam break, solitary waves, the plate in 2D and in 3D; then flows
//! beyond them, `violent_flows`) in one test binary, so that the test harness runs them side by side: as many at once as the machine has
//! cores (in name order, so the long still-water run starts first), each on a one-thread pool
//! of its own (`common::on_one_thread`). (A one-thread *global* pool made it slower: the
//! side-by-side tests then queued on its single worker.) Results do not depend on the thread
//! count (`tests/determinism.rs`).

#[path = "../common/mod.rs"]
mod common;

mod case1_sloshing;
mod case1_still_water;
mod case2_dam_break;
mod case3_solitary_wave;
mod case4_solitary_plate;
mod case5_solitary_plate_3d;
mod violent_flows;
