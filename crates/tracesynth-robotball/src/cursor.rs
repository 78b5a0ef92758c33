//! A grid program as a policy: a cursor that yields the program's primitives one at a time,
//! reading each condition from the state the caller reports when the cursor reaches it.
//!
//! The caller executes each primitive however it likes (on the grid, or as a controller in
//! the continuous world) and passes the state it reached to the next call. With the grid's
//! own [`Primitive::apply`] the cursor runs exactly as [`execute`](crate::execute): the same
//! primitives, the same `WHILE` cap and the same primitive budget (a property test checks
//! this on random programs).
//!
//! ```
//! use tracesynth_robotball::{cursor::{GridCursor, Next}, GridDomain, GridState, Primitive};
//! let domain = GridDomain::new();
//! let fetch = domain.parse_tree("(WHILE(notAtRight, moveRight); grab)").unwrap();
//! let mut state = GridState { robot: (1, 0), ball: (3, 0), holds: false, size: 4 };
//! let mut cursor = GridCursor::new(&domain, &fetch);
//! let mut done = Vec::new();
//! while let Next::Primitive(p) = cursor.next(&state) {
//!     state = p.apply(state);
//!     done.push(p);
//! }
//! assert_eq!(done, [Primitive::MoveRight, Primitive::MoveRight, Primitive::Grab]);
//! assert_eq!(cursor.next(&state), Next::Finished);
//! ```

use crate::{
    Arena, GridDomain, GridState, Kind, Primitive, PRIMITIVES_PER_CELL, WHILE_CAP_PER_SIDE,
};
use tracesynth_grammar::Program;

/// What a program does next.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Next {
    /// Execute this primitive, then call again with the state it reached.
    Primitive(Primitive),
    /// The program ended.
    Finished,
    /// A `WHILE` ran past its cap or the run past its primitive budget.
    Failed,
}

#[derive(Clone, Copy, Debug)]
enum Frame {
    Node(u32),
    Loop { node: u32, iterations: usize },
}

/// The cursor: the compiled program and an explicit stack of what is left to run.
#[derive(Clone, Debug)]
pub struct GridCursor {
    domain: GridDomain,
    arena: Arena,
    root: u32,
    stack: Vec<Frame>,
    executed: usize,
    end: Option<Next>,
}

impl GridCursor {
    /// A cursor at the start of `program`.
    pub fn new(domain: &GridDomain, program: &Program) -> GridCursor {
        let mut arena = Arena::default();
        let root =
            tracesynth_engine::compile(domain, &mut arena, program).expect("grid programs compile");
        GridCursor {
            domain: domain.clone(),
            arena,
            root,
            stack: vec![Frame::Node(root)],
            executed: 0,
            end: None,
        }
    }

    /// Back to the start of the program.
    pub fn restart(&mut self) {
        self.stack.clear();
        self.stack.push(Frame::Node(self.root));
        self.executed = 0;
        self.end = None;
    }

    /// The next primitive from `state`, or how the program ended (then every later call
    /// returns the same).
    pub fn next(&mut self, state: &GridState) -> Next {
        if let Some(end) = self.end {
            return end;
        }
        let next = self.advance(state);
        if next != Next::Primitive(Primitive::Grab) && !matches!(next, Next::Primitive(_)) {
            self.end = Some(next);
        }
        next
    }

    fn advance(&mut self, state: &GridState) -> Next {
        let cells = usize::from(state.size) * usize::from(state.size);
        while let Some(frame) = self.stack.pop() {
            match frame {
                Frame::Node(node) => {
                    let n = self.arena.nodes[node as usize];
                    match self.domain.kind(n.rule) {
                        Kind::Pass => self.stack.push(Frame::Node(n.kids[0])),
                        Kind::Seq => {
                            self.stack.push(Frame::Node(n.kids[1]));
                            self.stack.push(Frame::Node(n.kids[0]));
                        }
                        Kind::Prim(p) => {
                            if self.executed == PRIMITIVES_PER_CELL * cells {
                                return Next::Failed;
                            }
                            self.executed += 1;
                            return Next::Primitive(p);
                        }
                        Kind::If => {
                            let then = self.domain.test(&self.arena, n.kids[0], state);
                            self.stack
                                .push(Frame::Node(if then { n.kids[1] } else { n.kids[2] }));
                        }
                        Kind::While => self.stack.push(Frame::Loop {
                            node,
                            iterations: 0,
                        }),
                        Kind::Cond(_) => {}
                    }
                }
                Frame::Loop { node, iterations } => {
                    let n = self.arena.nodes[node as usize];
                    if !self.domain.test(&self.arena, n.kids[0], state) {
                        continue;
                    }
                    if iterations == WHILE_CAP_PER_SIDE * usize::from(state.size) {
                        return Next::Failed;
                    }
                    self.stack.push(Frame::Loop {
                        node,
                        iterations: iterations + 1,
                    });
                    self.stack.push(Frame::Node(n.kids[1]));
                }
            }
        }
        Next::Finished
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::execute;
    use proptest::prelude::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;
    use tracesynth_engine::Domain;

    fn drive(domain: &GridDomain, program: &Program, start: GridState) -> (Vec<GridState>, bool) {
        let mut cursor = GridCursor::new(domain, program);
        let mut state = start;
        let mut trace = vec![start];
        loop {
            match cursor.next(&state) {
                Next::Primitive(p) => {
                    let next = p.apply(state);
                    if next != state {
                        trace.push(next);
                    }
                    state = next;
                }
                Next::Finished => return (trace, true),
                Next::Failed => return (trace, false),
            }
        }
    }

    proptest! {
        #[test]
        fn the_cursor_runs_as_the_interpreter(seed in any::<u64>(), x in 0u8..5, y in 0u8..5, bx in 0u8..5, by in 0u8..5) {
            let d = GridDomain::new();
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let program = d.grammar().random_program(&mut rng, 7).unwrap();
            let start = GridState { robot: (x, y), ball: (bx, by), holds: false, size: 5 };
            let run = execute(&d, &program, &start);
            prop_assert_eq!(drive(&d, &program, start), (run.trace, run.finished), "{}", d.print(&program));
        }
    }

    #[test]
    fn an_ended_cursor_stays_ended_and_restarts() {
        let d = GridDomain::new();
        let p = d.parse_tree("WHILE(atTop, moveLeft)").unwrap();
        let top = GridState {
            robot: (0, 0),
            ball: (1, 1),
            holds: false,
            size: 3,
        };
        let mut c = GridCursor::new(&d, &p);
        for _ in 0..WHILE_CAP_PER_SIDE * 3 {
            assert_eq!(c.next(&top), Next::Primitive(Primitive::MoveLeft));
        }
        assert_eq!(
            c.next(&top),
            Next::Failed,
            "the loop never leaves the top row"
        );
        assert_eq!(c.next(&top), Next::Failed);
        c.restart();
        let below = GridState {
            robot: (0, 1),
            ..top
        };
        assert_eq!(c.next(&below), Next::Finished);
    }
}
