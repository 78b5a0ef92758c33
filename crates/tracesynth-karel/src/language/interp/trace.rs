//! Traces: what a run reports after each change of state ([`Observer`]), the observer that
//! records nothing ([`NoTrace`]) and the one that records the thesis' trace within a bound of
//! bytes ([`Recorder`]).

use crate::language::world::World;
use std::ops::ControlFlow;

/// The default bound of a recorded trace, in bytes of snapshots ([`snapshot_bytes`]): 64 MiB,
/// some 310,000 snapshots of an 8x8 world, 510 of the largest (255x255), and thousands of
/// times the longest trace of the shipped datasets.
pub const MAX_TRACE_BYTES: usize = 64 << 20;

/// What one snapshot of `world` counts against a trace bound: the world value itself and one
/// byte per cell for its walls and one for its markers, which is what a clone allocates.
pub fn snapshot_bytes(world: &World) -> usize {
    std::mem::size_of::<World>() + 2 * world.rows() * world.cols()
}
/// Receives the world after every action that changed it.
pub trait Observer {
    /// Called after an action changed `world`; [`ControlFlow::Break`] ends the run with
    /// [`Outcome::TraceLimit`](crate::Outcome::TraceLimit).
    fn changed(&mut self, world: &World) -> ControlFlow<()>;
}

/// The observer that records nothing; runs with it allocate nothing.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoTrace;

impl Observer for NoTrace {
    #[inline(always)]
    fn changed(&mut self, _: &World) -> ControlFlow<()> {
        ControlFlow::Continue(())
    }
}

/// The observer that records every snapshot, up to a number of them fixed when it is made;
/// the change that finds it full stops the run.
#[derive(Clone, Debug)]
pub struct Recorder {
    snapshots: Vec<World>,
    capacity: usize,
}

impl Recorder {
    /// A recorder of at most `max_bytes` of snapshots ([`snapshot_bytes`]) of worlds the size
    /// of `world` (a run never changes the size).
    pub fn new(world: &World, max_bytes: usize) -> Recorder {
        Recorder {
            snapshots: Vec::new(),
            capacity: max_bytes / snapshot_bytes(world),
        }
    }

    /// The snapshots recorded, in order.
    pub fn into_snapshots(self) -> Vec<World> {
        self.snapshots
    }
}

impl Observer for Recorder {
    fn changed(&mut self, world: &World) -> ControlFlow<()> {
        let len = self.snapshots.len();
        if len == self.capacity {
            return ControlFlow::Break(());
        }
        if len == self.snapshots.capacity() {
            // Doubling, but never past the capacity, so the buffer stays within the bound.
            self.snapshots
                .reserve_exact(len.clamp(1, self.capacity - len));
        }
        self.snapshots.push(world.clone());
        ControlFlow::Continue(())
    }
}
